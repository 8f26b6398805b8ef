"""The stages of a subballast sample's preparation in the split box, run in turn (the paper's
§3.4 steps 2 and 4; the method of compaction is this package's; subballast's doc gives each
stage's reasons):

  place             sizes drawn to the gradation, grains placed at random at `start_scale`
  grow              frictionless and soft, grown to full size under the compaction stress
  compact           still frictionless and soft, until the plate stops
  remove_guards     with a grid: its guard walls out, compacted again
  restore_stiffness the finer grains' masses scaled (when the preset says so), the contact
                    stiffness brought back by doublings under the compaction stress
  release_grid      with a grid: its spheres dynamic, their mass capped at the grains' step
  friction_on       Table 3's friction on every contact, until the plate stops
  relax             cycled under the compaction stress until the unbalanced force and the
                    boundary stresses settle

Each stage is a function of the Preparation it works on that returns its report (a
dataclass of stage_reports); preparation.build_sample runs them, and
build_sample(box, preset, stop_after=stages.grow) stops after the stage named (tests, cost
estimates).
"""
import time
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from ..scene import materials
from ..scene.levers import rescale_stiffness, scale_contact_stiffness, scale_small_grain_masses, set_grain_friction
from ..scene.materials import G
from ..geometry.packing import draw_sample, grain_shapes, place
from .stage_reports import (CompactionReport, FrictionReport, GrowthReport, GuardsReport, PlaceReport, RelaxReport,
                            ReleaseReport, RestoreReport)
from .subballast import (TARGET_UNIT_WEIGHT_KN_M3, Sample, SamplePreset, check_calm, contact_stiffness_factor,
                         create_clumps, kinetic_energy, unbalanced_force_ratio, unit_weight)


@dataclass
class Preparation:
    """What the stages share: the box and preset, the grains, the plate's servo, the clock."""
    box: object
    preset: SamplePreset
    seed: int
    progress: bool = True
    library: object = None
    grid: object = None          # a grids.Installation in the box, or None
    t0: float = field(default_factory=time.time)
    rng: object = None
    shapes: list = None
    grains: list = None
    placements: list = None
    material: int = -1
    sample: Optional[Sample] = None
    servo: object = None

    @property
    def clump_ids(self):
        return self.sample.clump_ids

    def say(self, text):
        if self.progress:
            print(f"  {text}  {time.time() - self.t0:6.0f} s", flush=True)

    def plate_area(self):
        g = self.box.geometry
        return g.length_m * g.width_m

    def until_plate_stops(self, stage, max_steps):
        """Run in blocks of 1000 steps until the plate moves less than settle_drift x H in one,
        or for max_steps; True if it stopped."""
        from yade import O
        z_last, start = self.box.plate_bottom_z(), O.iter
        while O.iter - start < max_steps:
            O.run(1000, True)
            z = self.box.plate_bottom_z()
            self.say(f"{stage}: step {O.iter}  plate {z * 1e3:.2f} mm  stress {self.servo.measuredStress / 1e3:.2f} kPa")
            if abs(z - z_last) < self.preset.settle_drift * self.box.geometry.height_m:
                return True
            z_last = z
        return False


def place_grains(run: Preparation) -> PlaceReport:
    """Sizes drawn so that the sample's mass follows the gradation, each grain one of the
    shapes at random; placed at random orientations and non-overlapping positions at
    `start_scale`, clear of a grid's guarded slab; frictionless grain material."""
    from yade import O
    p, g = run.preset, run.box.geometry
    run.rng = np.random.default_rng(run.seed)
    run.shapes = grain_shapes(p.spheres_per_clump, run.library)
    slab = None if run.grid is None else run.grid.slab_m
    height = g.height_m - (0.0 if slab is None else slab[1] - slab[0])
    run.grains = draw_sample(p, g.length_m * g.width_m * height, run.shapes, run.rng)
    from . import shearbox as sb
    sb.check_walls_hold(run.box, max(gr.size_m * max(run.shapes[gr.shape].radii) for gr in run.grains))
    run.material = O.materials.append(materials.make_material(p.params.replace(friction=0.0), label="grains"))
    run.placements = place(run.grains, run.shapes, (0, 0, 0), (g.length_m, g.width_m, g.height_m), p.start_scale,
                           run.rng, slab=slab, progress=run.progress)
    cids, members = create_clumps(run.grains, run.shapes, run.placements, p.start_scale, O.materials[run.material],
                                  p.params)
    n_spheres = sum(len(m) for m in members)
    run.sample = Sample(p.name, run.seed, cids, [gr.size_m for gr in run.grains],
                        [run.shapes[gr.shape].name for gr in run.grains], n_spheres)
    r = PlaceReport(p.name, run.seed, len(cids), n_spheres, p.spheres_per_clump or "all", time.time() - run.t0)
    if run.progress:
        print(f"sample '{p.name}' seed {run.seed}: {len(cids)} clumps, {n_spheres} spheres placed "
              f"in {r.place_seconds:.1f} s", flush=True)
    return r


def grow(run: Preparation) -> GrowthReport:
    """Frictionless, with the contact stiffness x prep_stiffness_factor, the grains grown back
    to full size over growth_steps under gravity; the plate held just above the cloud until
    the grains load it to the compaction stress (growth_plate "lid"), then servo-controlled.
    A grid is held still (not dynamic) from here to its release."""
    from yade import O, utils
    from ..scene import bonds
    from . import shearbox as sb
    p, box = run.preset, run.box
    plate = O.bodies[box.plate]
    # the plate starts just above the highest grain: at its speed cap it would otherwise strike the
    # loose cloud like a hammer after a long free approach
    highest = max(c[2] + run.shapes[gr.shape].bounding_radius * gr.size_m * p.start_scale
                  for gr, (c, _) in zip(run.grains, run.placements))
    plate.state.pos = (plate.state.pos[0], plate.state.pos[1], highest + plate.shape.extents[2] + 1e-4)
    servo = run.servo = sb.normal_stress_servo(box, p.compaction_stress_Pa, max_velocity_m_s=p.plate_velocity_m_s)
    # "lid": the plate stays where it is until the growing grains load it to the compaction
    # stress, then the servo takes over
    servo.dead = p.growth_plate == "lid"
    plate_area = run.plate_area()
    O.engines = sb.engines(box, servo, damping=p.damping, gravity=(0, 0, -G))
    scale_contact_stiffness(p.prep_stiffness_factor)
    O.dt = 1e-7
    O.step()
    scale = [p.start_scale]
    held = [0]
    done = [0]  # growth steps taken
    collider = bonds.labelled("collider")
    cids = run.clump_ids

    def grow_step():
        if scale[0] >= 1.0:
            return
        if servo.dead and O.forces.f(box.plate, True)[2] / plate_area >= servo.targetStress:   # grains push it up
            servo.dead = False
        if not servo.dead and servo.measuredStress > 5 * servo.targetStress:  # let the plate make room first
            held[0] += 1
            return
        done[0] += p.growth_interval
        t = min(1.0, done[0] / p.growth_steps)
        target = 1.0 - (1.0 - p.start_scale) * (1.0 - t) ** 2  # fast while loose, slowing to 0 at the end
        f = target / scale[0]
        if f > 1:
            utils.growParticles(f, updateMass=True, dynamicOnly=True)
            scale[0] = target if t < 1 else 1.0
            # the collider reruns only when bodies have moved by its Verlet distance; grown
            # bodies must have their bounds refreshed now or new contacts are missed
            collider()

    def quench():
        for i in cids:
            st = O.bodies[i].state
            st.vel = st.angVel = (0, 0, 0)

    if run.grid is not None:
        # held still until Table 3's stiffness is back: growParticles grows every dynamic body,
        # and the soft stages' time step is far above the bonded sheet's critical one
        for i in run.grid.grid.ids:
            O.bodies[i].dynamic = False
    bonds.insert_before_integrator(bonds.pyrunner(grow_step, p.growth_interval, label="growth"))
    if p.quench_interval:
        bonds.insert_before_integrator(bonds.pyrunner(quench, p.quench_interval, label="quench"))
    t1 = time.time()
    it0 = O.iter
    block = 0
    while scale[0] < 1.0 - 1e-12:
        O.run(100, True)   # short blocks: stop as soon as the grains are full size
        block += 1
        if block % 10 == 0:
            stress = O.forces.f(box.plate, True)[2] / plate_area if servo.dead else servo.measuredStress
            run.say(f"growth: step {O.iter}  scale {scale[0]:.3f}  plate {box.plate_bottom_z() * 1e3:.1f} mm "
                    f"({'held' if servo.dead else 'servo'})  stress {stress / 1e3:.2f} kPa  dt {O.dt:.2e} s")
    bonds.remove_labelled("growth", "quench")
    released = not servo.dead
    servo.dead = False
    check_calm(cids, "growth")
    return GrowthReport(released, O.iter - it0, time.time() - t1, held[0])


def compact(run: Preparation) -> CompactionReport:
    """Frictionless (frictionless grains reach their densest random state) and soft, at the
    compaction stress, until the plate stops or for compaction_max_steps."""
    from yade import O
    t1, it0 = time.time(), O.iter
    settled = run.until_plate_stops("compaction", run.preset.compaction_max_steps)
    gamma, n, _ = unit_weight(run.box, run.clump_ids)
    return CompactionReport(O.iter - it0, time.time() - t1, settled, gamma, n)


def remove_guards(run: Preparation) -> Optional[GuardsReport]:
    """A grid's guard walls out while the contacts are still soft: the upper layer settles onto
    the (still held) grid in a few hundred steps rather than many thousands. None without a
    guarded grid."""
    from yade import O
    if run.grid is None or not run.grid.guards:
        return None
    t1, it0 = time.time(), O.iter
    run.grid.remove_guards()
    settled = run.until_plate_stops("guards removed", run.preset.guard_settle_max_steps)
    gamma, n, _ = unit_weight(run.box, run.clump_ids)
    return GuardsReport(O.iter - it0, time.time() - t1, settled, gamma, n)


def restore_stiffness(run: Preparation) -> RestoreReport:
    """The finer grains' masses scaled first when the preset does (weight kept true); then
    Table 3's stiffness (x stiffness_factor, or the stiffness number's at the compaction
    stress) back, doubling every restore_steps under the compaction stress (a sudden x1000
    would turn the soft overlaps into a blast)."""
    from yade import O
    from ..scene import bonds
    p, box, servo = run.preset, run.box, run.servo
    t1, it0 = time.time(), O.iter
    mass = {}
    if p.small_grain_mass_scaling:
        mass = scale_small_grain_masses(run.clump_ids, run.sample.sizes_m, p.curve.size_at(50) / 1000,
                                        gravity=bonds.labelled("newton").gravity)
    show = (lambda f: run.say(f"stiffness x{f:.4g}: step {O.iter}  plate {box.plate_bottom_z() * 1e3:.2f} mm  "
                              f"stress {servo.measuredStress / 1e3:.2f} kPa  dt {O.dt:.2e} s")) if run.progress else None
    factor = rescale_stiffness(p.prep_stiffness_factor, contact_stiffness_factor(p, p.compaction_stress_Pa),
                               p.restore_steps, show)
    check_calm(run.clump_ids, "stiffness restored")
    return RestoreReport(O.iter - it0, time.time() - t1, p.small_grain_mass_scaling, mass, factor)


def release_grid(run: Preparation, mass_scale=None) -> Optional["ReleaseReport"]:
    """Let the grid, held still through the soft stages, move: its spheres become dynamic (at
    rest, the secured ones held horizontally) with their mass and inertia x `mass_scale`
    (default the preset's grid_mass_scale; None: (dt_grains / dt_grid)^2, at least 1, the
    factor that brings the bonded sheet's critical step up to the grains'), their weight kept
    true (grids.scale_grid_mass); the time step is capped at the sheet's critical one. None
    without a grid."""
    from yade import O
    from ..scene import bonds
    from . import grids
    if run.grid is None:
        return None
    inst = run.grid
    mass_scale = run.preset.grid_mass_scale if mass_scale is None else mass_scale
    t1, it0 = time.time(), O.iter
    ts = bonds.engines_of("GlobalStiffnessTimeStepper")
    dt_grains = grids.grains_timestep(inst.grid.ids) if ts else O.dt
    for i in inst.grid.ids:
        O.bodies[i].dynamic = True
        O.bodies[i].state.vel = O.bodies[i].state.angVel = (0, 0, 0)
    for i in inst.secured:
        O.bodies[i].state.blockedDOFs = grids.SECURED_DOFS
    grids.scale_grid_mass(inst.grid.ids, 1.0)
    dt_grid = grids.bonded_timestep(inst.grid.ids, ts[0].timestepSafetyCoefficient if ts else 0.8)
    scale = mass_scale if mass_scale is not None else max(1.0, (dt_grains / dt_grid) ** 2)
    grids.scale_grid_mass(inst.grid.ids, scale)
    grids.refresh_timestep(inst.grid.ids)
    return ReleaseReport(O.iter - it0, time.time() - t1, scale, dt_grains, dt_grid, O.dt)


def friction_on(run: Preparation) -> FrictionReport:
    """Table 3's friction (mu = 0.85) on every contact, still under the compaction stress,
    until the plate stops."""
    from yade import O
    set_grain_friction(run.material, run.preset.params.friction)
    it0 = O.iter
    settled = run.until_plate_stops("friction on", (run.preset.compaction_max_steps // 1000 + 1) * 1000)
    return FrictionReport(O.iter - it0, settled)


def relax(run: Preparation) -> RelaxReport:
    """The locked-in stresses relaxed under the compaction stress (the servo keeps the plate
    on the sample, which goes on settling where a geogrid sags under it) until the clumps'
    unbalanced-force ratio is below relax_unbalanced and the mean boundary stress changed by
    less than relax_tolerance at relax_checks successive checks 500 steps apart; then the
    servo leaves the engines."""
    from yade import O
    from . import shearbox as sb
    p, box, cids = run.preset, run.box, run.clump_ids
    t1, it0 = time.time(), O.iter
    last, calm = None, 0
    total_mass = sum(O.bodies[i].state.mass for i in cids)
    energy_scale = total_mass * G * p.curve.size_at(50) / 1000
    while True:
        O.run(500, True)
        ub = unbalanced_force_ratio(cids)
        mean = sb.boundary_stresses(box)["mean"]
        stable = last is not None and abs(mean - last) <= p.relax_tolerance * abs(last)
        calm = calm + 1 if (stable and ub < p.relax_unbalanced) else 0
        if run.progress:
            bs = sb.boundary_stresses(box)
            run.say(f"relaxation: step {O.iter}  mean stress {mean / 1e3:7.3f} kPa (base {bs['base'] / 1e3:.3f}, "
                    f"x {bs['x'] / 1e3:.3f}, y {bs['y'] / 1e3:.3f}, plate {bs['plate'] / 1e3:.3f})  unbalanced {ub:.4f}")
        if calm >= p.relax_checks:
            break
        last = mean
        if O.iter - it0 > p.relax_max_steps:
            raise RuntimeError(f"relaxation did not converge in {p.relax_max_steps} steps "
                               f"(unbalanced force ratio {ub:.3g}, mean stress {mean:.4g} Pa)")
    ek = kinetic_energy(cids) / energy_scale
    bstress = sb.boundary_stresses(box)
    O.engines = [e for e in O.engines if e is not run.servo]
    gamma, n, h = unit_weight(box, cids)
    return RelaxReport(O.iter - it0, time.time() - t1, bstress["plate"] / 1e3, mean / 1e3, bstress["base"] / 1e3, ek,
                       ub, gamma, n, h, TARGET_UNIT_WEIGHT_KN_M3,
                       TARGET_UNIT_WEIGHT_KN_M3 * 1e3 / (p.params.density_kg_m3 * G),
                       max(O.bodies[i].state.vel.norm() for i in cids), O.dt)


STAGES = (place_grains, grow, compact, remove_guards, restore_stiffness, release_grid, friction_on, relax)
