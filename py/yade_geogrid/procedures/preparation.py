"""The preparation of a subballast sample in the split box, as stages run in turn (the paper's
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

Each stage is a function of the Preparation it works on that returns its report, a small
dataclass whose `summary()` gives the keys it adds to the sample's summary.
build_sample(box, preset, stop_after=preparation.grow) stops after the stage named (tests,
cost estimates). With checkpoint_dir, the scene and the reports are saved after every stage
from the growth on (CHECKPOINT_SCENE, CHECKPOINT_STATE there), and a build_sample of the same
preset, seed and grid given that directory goes on after the last stage saved: a preparation
interrupted loses at most one stage.
"""
import json
import os
import time
from dataclasses import asdict, dataclass, field
from typing import Optional

import numpy as np

from ..scene import materials
from ..scene.levers import rescale_stiffness, scale_contact_stiffness, scale_small_grain_masses, set_grain_friction
from ..scene.materials import G
from ..geometry.packing import draw_sample, grain_shapes, place
from ..analysis.run_folder import write_json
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


class Report:
    def summary(self):
        return asdict(self)


@dataclass
class PlaceReport(Report):
    preset: str
    seed: int
    n_clumps: int
    n_spheres: int
    spheres_per_clump: object
    place_seconds: float


@dataclass
class GrowthReport(Report):
    growth_plate_released: bool
    growth_steps: int
    growth_seconds: float
    growth_held: int


@dataclass
class CompactionReport(Report):
    steps: int
    seconds: float
    settled: bool
    unit_weight_kN_per_m3: float
    porosity: float

    def summary(self):
        return dict(compaction_steps=self.steps, compaction_seconds=self.seconds, compaction_settled=self.settled,
                    compacted_unit_weight_kN_per_m3=self.unit_weight_kN_per_m3, compacted_porosity=self.porosity)


@dataclass
class GuardsReport(Report):
    steps: int
    seconds: float
    guards_removed_settled: bool
    unit_weight_kN_per_m3: float
    porosity: float

    def summary(self):
        return dict(guards_removed_settled=self.guards_removed_settled)


@dataclass
class RestoreReport(Report):
    steps: int
    seconds: float
    small_grain_mass_scaling: bool
    mass_scaling: dict
    stiffness_factor: float

    def summary(self):
        return dict(small_grain_mass_scaling=self.small_grain_mass_scaling, **self.mass_scaling,
                    stiffness_factor=self.stiffness_factor)


@dataclass
class ReleaseReport(Report):
    steps: int
    seconds: float
    grid_mass_scale: float
    grains_timestep_s: float
    grid_true_timestep_s: float
    timestep_after_release_s: float

    def summary(self):
        return {k: v for k, v in asdict(self).items() if k not in ("steps", "seconds")}


@dataclass
class FrictionReport(Report):
    friction_on_steps: int
    friction_on_settled: bool


@dataclass
class RelaxReport(Report):
    relax_steps: int
    relax_seconds: float
    relaxed_plate_stress_kPa: float
    relaxed_mean_stress_kPa: float
    relaxed_base_stress_kPa: float
    relaxed_kinetic_energy_M_g_d50: float
    unbalanced_force: float
    unit_weight_kN_per_m3: float
    porosity: float
    sample_height_m: float
    target_unit_weight_kN_per_m3: float
    target_solid_fraction: float
    max_grain_speed_m_s: float
    timestep_s: float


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
    bonds.insert_before_integrator(sb.pyrunner(grow_step, p.growth_interval, label="growth"))
    if p.quench_interval:
        bonds.insert_before_integrator(sb.pyrunner(quench, p.quench_interval, label="quench"))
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
    O.engines = [e for e in O.engines if getattr(e, "label", "") not in ("growth", "quench")]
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
    O.run(1, True)      # the time stepper's dt for the grains alone (the grid is not dynamic yet)
    ts = bonds.engines_of("GlobalStiffnessTimeStepper")
    if ts:
        ts[0].timeStepUpdateInterval, every = 1, ts[0].timeStepUpdateInterval
        O.run(1, True)
        ts[0].timeStepUpdateInterval = every
    dt_grains = O.dt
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


def summary_of(reports):
    """The sample's summary from its stages' reports (None: a stage that did not apply). The
    compaction's figures include the guards' stage, the restore's the grid's release, as the
    summary has always counted them."""
    s = {}
    for r in reports.values():
        if r is not None:
            s.update(r.summary())
    c, gd = reports.get(compact), reports.get(remove_guards)
    if c is not None and gd is not None:
        s.update(compaction_steps=c.steps + gd.steps, compaction_seconds=c.seconds + gd.seconds,
                 compacted_unit_weight_kN_per_m3=gd.unit_weight_kN_per_m3, compacted_porosity=gd.porosity)
    rs, rl = reports.get(restore_stiffness), reports.get(release_grid)
    if rs is not None:
        s.update(restore_steps=rs.steps + (rl.steps if rl else 0), restore_seconds=rs.seconds + (rl.seconds if rl else 0))
    return s


REPORTS = {place_grains: PlaceReport, grow: GrowthReport, compact: CompactionReport, remove_guards: GuardsReport,
           restore_stiffness: RestoreReport, release_grid: ReleaseReport, friction_on: FrictionReport,
           relax: RelaxReport}
CHECKPOINT_SCENE = "preparation.yade.gz"
CHECKPOINT_STATE = "preparation.json"


def _identity(run: Preparation):
    return dict(preset=run.preset.name, seed=run.seed, grid=None if run.grid is None else run.grid.grid.spec.name)


def save_checkpoint(directory, run: Preparation, reports, stage):
    """The scene after `stage` and what the later stages need (the sample, the grains'
    material, the grid's installation, the reports, the time spent), the state written last."""
    from . import shearbox as sb
    os.makedirs(directory, exist_ok=True)
    sb.save_scene(run.box, os.path.join(directory, CHECKPOINT_SCENE))
    inst = run.grid
    state = dict(_identity(run), done=stage.__name__, material=run.material, elapsed_s=time.time() - run.t0,
                 reports={st.__name__: None if r is None else asdict(r) for st, r in reports.items()},
                 sample=dict(clump_ids=run.sample.clump_ids, sizes_m=run.sample.sizes_m, shapes=run.sample.shapes,
                             n_spheres=run.sample.n_spheres),
                 installation=None if inst is None else dict(
                     ids=inst.grid.ids, material=inst.grid.material, z_m=inst.grid.z_m, guards=inst.guards,
                     secured=inst.secured, slab_m=list(inst.slab_m), n_bonds=inst.n_bonds))
    write_json(os.path.join(directory, CHECKPOINT_STATE), state)


def clear_checkpoint(directory):
    """Remove a preparation's checkpoint (once its sample is saved)."""
    for f in (CHECKPOINT_STATE, CHECKPOINT_SCENE, CHECKPOINT_SCENE + ".json"):
        if os.path.exists(os.path.join(directory, f)):
            os.remove(os.path.join(directory, f))


def _resume(directory, run: Preparation):
    """The stages' reports so far, with the checkpoint's scene loaded and `run` brought to
    it; None when `directory` holds no checkpoint. ValueError for one of another preparation."""
    from ..geometry import sheets
    from . import grids, shearbox as sb
    path = os.path.join(directory, CHECKPOINT_STATE)
    if not os.path.exists(path):
        return None
    with open(path) as fh:
        state = json.load(fh)
    mine = _identity(run)
    theirs = {k: state.get(k) for k in mine}
    if theirs != mine:
        raise ValueError(f"{path} is the checkpoint of another preparation ({theirs}): expected {mine}; "
                         "remove it or use another directory")
    run.box = sb.load_scene(os.path.join(directory, CHECKPOINT_SCENE))
    run.servo = sb.find_servo()
    run.material = state["material"]
    run.t0 = time.time() - state["elapsed_s"]
    run.sample = Sample(run.preset.name, run.seed, **state["sample"])
    if state["installation"] is not None:
        i = state["installation"]
        run.grid = grids.Installation(grids.GridBodies(sheets.grid(mine["grid"]), i["ids"], i["material"], i["z_m"]),
                                      i["guards"], i["secured"], tuple(i["slab_m"]), i["n_bonds"])
    by_name = {st.__name__: st for st in STAGES}
    reports = {by_name[k]: None if v is None else REPORTS[by_name[k]](**v) for k, v in state["reports"].items()}
    if run.progress:
        print(f"preparation resumed after its stage {state['done']} from {directory}", flush=True)
    return reports


def build_sample(box, p: SamplePreset, seed=1, progress=True, library=None, stop_after=None, grid=None,
                 checkpoint_dir=None):
    """Generate, compact and relax a sample in the box of the current scene, stage by stage
    (STAGES). Returns a Sample whose summary holds the figures of each stage
    (`sample.summary["seconds"]`: the whole preparation's).
    stop_after: a stage of STAGES (e.g. preparation.grow) to stop after it.
    grid: a grids.Installation already in the box: grains are placed above and below its
    guarded slab (the sample's mass is that of the box volume less the slab's); the grid is
    held still and the guard walls keep the slab clear during growth and compaction; then the
    guards are removed and the upper layer settles onto the grid under the compaction stress
    (still soft), and the grid is released once Table 3's stiffness is back.
    checkpoint_dir: where the scene is saved after every stage from the growth on, and from
    whose last checkpoint a preparation of the same preset, seed and grid goes on (the scene
    passed in is then replaced by the checkpoint's: the returned sample's `box` and `grid` are
    the ones to use)."""
    if stop_after is not None and stop_after not in STAGES:
        raise ValueError(f"stop_after = {stop_after!r} is not a stage: expected one of "
                         f"{', '.join(st.__name__ for st in STAGES)}")
    run = Preparation(box, p, seed, progress=progress, library=library, grid=grid)
    reports = (_resume(checkpoint_dir, run) if checkpoint_dir else None) or {}
    for stage in STAGES:
        if stage in reports:              # done before the checkpoint
            if stage is stop_after:
                break
            continue
        reports[stage] = stage(run)
        if checkpoint_dir and stage is not place_grains and stage is not STAGES[-1]:
            save_checkpoint(checkpoint_dir, run, reports, stage)
        if stage is stop_after:
            break
    run.sample.summary = summary_of(reports)
    run.sample.box, run.sample.grid = run.box, run.grid
    if relax in reports:
        run.sample.summary["seconds"] = time.time() - run.t0
    return run.sample
