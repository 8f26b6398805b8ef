"""One direct shear test of subballast, unreinforced or with a geogrid at the shear plane,
end to end and resumable (the paper's §3.4).

Phases, each ending in a checkpoint in the output directory (DIR/state.json says how far
the run got, so that the same call resumes an interrupted run instead of starting again):
1. prepared: the box; the grid (grids.install_in_box: at the shear plane, secured to the
   walls, two guard walls); the subballast sample generated and compacted around it, the
   guard walls removed, the sample relaxed (preparation.build_sample). Scene:
   DIR/prepared.yade.gz.
2. consolidated: the normal stress applied by the servo (shearbox.consolidate).
3. shear, in segments of `checkpoint_mm`: rows of DIR/results.csv every 1 mm
   (shearing.ShearRecorder, appended and flushed row by row), the fabric tensor every row
   (DIR/fabric.csv), and at eps_s = 0, 5 and 10 % a polar histogram (DIR/polar.csv), the
   contact-force profile (DIR/force_profile_<pct>.csv) and, with a grid, its bond strains
   (DIR/grid_strain_<pct>.csv.gz), and 3D files for ParaView of grains, grid (bonds coloured
   by axial strain) and walls (DIR/paraview_<pct>_{grains,grid,walls}.vtk, see
   paraview.py). After each segment the scene is saved to DIR/checkpoint.yade.gz with the
   recorder's state in DIR/state.json.
4. DIR/summary.json (peak_stress_ratio, shear_strain_at_peak, normal_strain_at_10pct - at the
   end of a shorter test -, max_inertial_number, n_clumps, n_grid_spheres, seconds summed
   over every session of the run) and the plots (DIR/shear.png, DIR/fabric.png).
"""
import math
import os
import time
from dataclasses import dataclass, asdict, replace
from typing import Optional

from ..geometry import sheets
from ..analysis import records
from ..scene import levers
from ..procedures import grids, preparation, subballast
from ..analysis.run_folder import RunFolder, SampleStore, truncate_csv, write_json

GRID_CHOICES = ("none",) + tuple(sorted(sheets.GRIDS))
SNAPSHOT_STRAINS = records.SNAPSHOT_STRAINS
#: thickness of the layers whose mean contact force a summary states at each snapshot [m]: the
#: one centred on the shear plane (where a grid lies), the sample's top one (under the plate)
#: and its bottom one (on the base)
LAYER_M = 0.020


@dataclass(frozen=True)
class ShearCase:
    """What one test is. velocity_m_s None: the velocity that keeps the inertial number at
    1e-3 (shearing.inertial_number with a band of 10 d50). servo_integral_steps: the
    servo's integral part during the shear over that many steps (shearing.shear's
    integral_steps, NormalStressServo.integralSteps; >= 0, 0 none; default 400)."""
    grid: str = "TG3"
    normal_stress_Pa: float = 6.7e3
    preset: str = "quick"
    seed: int = 1
    friction: Optional[float] = None      # grain friction mu (None: Table 3's 0.85)
    distance_m: float = 0.030
    velocity_m_s: Optional[float] = None
    checkpoint_mm: float = 5.0
    servo_integral_steps: float = 400
    # the quasi-static levers, None: the preset's (subballast.SamplePreset); they act from the
    # consolidation on, so that runs differing in them shear the same prepared sample
    inertial_number: Optional[float] = None
    stiffness_number: Optional[float] = None
    contact_damping_ratio: Optional[float] = None
    mass_scaling: Optional[bool] = None

    def __post_init__(self):
        if self.grid not in GRID_CHOICES:
            raise ValueError(f"grid {self.grid!r} is unknown: expected one of {', '.join(GRID_CHOICES)}")
        if not self.normal_stress_Pa > 0:
            raise ValueError(f"normal stress = {self.normal_stress_Pa} Pa is invalid: expected a compressive "
                             "stress > 0 Pa")
        subballast.preset(self.preset)
        if self.friction is not None and not self.friction >= 0:
            raise ValueError(f"friction = {self.friction} is invalid: expected mu >= 0")
        for k in ("distance_m", "checkpoint_mm"):
            if not getattr(self, k) > 0:
                raise ValueError(f"ShearCase.{k} = {getattr(self, k)} is invalid: expected a value > 0")
        if self.velocity_m_s is not None and not self.velocity_m_s > 0:
            raise ValueError(f"velocity = {self.velocity_m_s} m/s is invalid: expected > 0")
        if self.inertial_number is not None and not 0 < self.inertial_number < 1:
            raise ValueError(f"inertial number = {self.inertial_number} is invalid: expected 0 < I < 1")
        if self.stiffness_number is not None and not self.stiffness_number > 0:
            raise ValueError(f"stiffness number = {self.stiffness_number} is invalid: expected kn / (sigma_n d50) > 0")
        if self.contact_damping_ratio is not None and not 0 <= self.contact_damping_ratio <= 1:
            raise ValueError(f"contact damping ratio = {self.contact_damping_ratio} is invalid: expected a "
                             "critical-damping ratio in [0, 1]")
        if not self.servo_integral_steps >= 0:
            raise ValueError(f"servo_integral_steps = {self.servo_integral_steps} is invalid: expected >= 0 steps "
                             "(0: no integral part)")


def preparation_preset(case: ShearCase, preset=None):
    """The preset a test's sample is prepared with: case.preset's (or `preset`) with the
    case's friction. The preset's own levers (stiffness number, small-grain mass scaling)
    act in the preparation too; a case's lever settings never change it."""
    p = preset or subballast.preset(case.preset)
    return p if case.friction is None else replace(p, params=p.params.replace(friction=case.friction))


def shear_preset(case: ShearCase, preset=None):
    """The preset a test shears with: its preparation_preset with the levers the case sets.
    ValueError when the stiffness number asks for a stiffer contact than Table 3's at the
    case's normal stress."""
    levers = dict(shear_inertial_number=case.inertial_number, stiffness_number=case.stiffness_number,
                  contact_damping_ratio=case.contact_damping_ratio, small_grain_mass_scaling=case.mass_scaling)
    p = replace(preparation_preset(case, preset), **{k: v for k, v in levers.items() if v is not None})
    f = subballast.contact_stiffness_factor(p, case.normal_stress_Pa)
    if f > 1:
        raise ValueError(f"stiffness number {p.stiffness_number} at {case.normal_stress_Pa} Pa asks for {f:.3g} x "
                         "Table 3's contact stiffness: expected at most 1 x it (a smaller stiffness number)")
    return p


def _prepare(case, out_dir, preset, geometry, progress):
    from yade import O
    from ..procedures import shearbox as sb
    O.reset()
    box = sb.build_box(geometry or sb.BoxGeometry())
    inst = None
    if case.grid != "none":
        servo0 = sb.normal_stress_servo(box, preset.compaction_stress_Pa)
        servo0.dead = True
        O.engines = sb.engines(box, servo0)
        inst = grids.install_in_box(box, case.grid)
    # removes the guards; resumes an interrupted preparation from its last stage saved in out_dir
    sample = preparation.build_sample(box, preset, seed=case.seed, progress=progress, grid=inst, checkpoint_dir=out_dir)
    box, inst = sample.box, sample.grid
    sb.save_scene(box, RunFolder(out_dir).prepared_scene)
    preparation.clear_checkpoint(out_dir)
    return dict(n_clumps=len(sample.clump_ids), clump_ids=sample.clump_ids, sizes_m=sample.sizes_m,
                n_spheres_grains=sample.n_spheres,
                n_grid_spheres=len(inst.grid.ids) if inst else 0, grid_ids=inst.grid.ids if inst else [],
                d50_m=preset.curve.size_at(50) / 1000, density_kg_m3=preset.params.density_kg_m3,
                sample=sample.summary)


def _snapshot(box, out_dir, pct, grid_ref):
    """The files of the snapshot at eps_s = pct %; returns the layers' mean contact forces
    (layer_forces)."""
    from ..procedures import micromechanics as mm, paraview
    g, run = box.geometry, RunFolder(out_dir)
    paraview.write_snapshot(run.paraview_prefix(pct), grid_ref)
    mm.polar_recorder(run.polar_csv, label=f"polar{pct}", strain=(box.moving[0], g.length_m))()
    mm.contact_force_profile(0.0, g.height_m, g.height_m / 20).to_csv(run.force_profile_csv(pct))
    if grid_ref is not None:
        mm.bond_strains(grid_ref).to_csv(run.grid_strain_csv(pct))
    return layer_forces(box)


def layer_forces(box, layer_m=LAYER_M):
    """Mean contact-force magnitude [N] (micromechanics.contact_force_profile's, every
    sphere-sphere contact) of the current scene in three layers `layer_m` thick: centred on
    the shear plane ('shear_plane', the grid's layer in a reinforced test), under the plate
    ('top') and on the base ('bottom'); None for a layer without contact."""
    from ..procedures import micromechanics as mm
    zc, top = box.geometry.shear_plane_z_m, box.plate_bottom_z()
    out = {}
    for name, (lo, hi) in (("shear_plane", (zc - layer_m / 2, zc + layer_m / 2)), ("top", (top - layer_m, top)),
                           ("bottom", (0.0, layer_m))):
        f = float(mm.contact_force_profile(lo, hi, hi - lo).mean_force_N[0])
        out[name] = None if math.isnan(f) else f
    return out


def consolidate_prepared(out_dir, state, normal_stress_Pa, preset, progress=True):
    """Load out_dir's prepared sample (with `state`, its DIR/state.json) and consolidate it to
    normal_stress_Pa [Pa] under the servo, as a test does before it shears: the preset's
    damping, the preparation's grid mass scale, its grains' mass scaling (the TrueWeight
    engine of the saved scene) and the bonded sheet's time step restored; the time step is
    ClumpStiffnessTimeStepper's (shearbox.engines).
    Returns (box, servo)."""
    from yade import O
    from ..scene import bonds
    from ..procedures import shearbox as sb
    box = sb.load_scene(RunFolder(out_dir).prepared_scene)
    true_weight = levers.small_grain_true_weight()   # a preparation's mass scaling
    servo = sb.normal_stress_servo(box, normal_stress_Pa)
    if preset.contact_damping_ratio or preset.contact_damping_ratio_shear:   # before the engines: the time step sees it
        levers.set_contact_damping("grains", preset.contact_damping_ratio, preset.contact_damping_ratio_shear)
    O.engines = sb.engines(box, servo, damping=preset.damping)
    if true_weight is not None:
        bonds.insert_before_integrator(true_weight)
    if state.grid_ids:   # the preparation's grid mass scale and weight, and the bonded sheet's time step
        grids.scale_grid_mass(state.grid_ids, state.sample["grid_mass_scale"])
        grids.refresh_timestep(state.grid_ids)
    applied = apply_levers(servo, state, normal_stress_Pa, preset, progress)
    t_c, last = time.time(), [0.0]

    def show(it, stress, ub):
        if progress and time.time() - last[0] > 10:
            last[0] = time.time()
            print(f"  consolidation to {normal_stress_Pa / 1e3:g} kPa: step {it}  plate {stress / 1e3:.2f} kPa  "
                  f"unbalanced {ub:.3f}  {time.time() - t_c:5.0f} s", flush=True)
    # re-loading a packed sample that may still creep (grains settling through a grid's
    # apertures): the integral part removes the proportional servo's steady lag
    sb.servo_for_packed_sample(servo)
    sb.consolidate(box, servo, unbalanced_force=lambda: subballast.unbalanced_force_ratio(state.clump_ids),
                   progress=show)
    applied["timestep_s"] = O.dt   # the time stepper's, once it has adapted over the consolidation
    applied["time_stepper"] = type(bonds.labelled("timestepper")).__name__
    state.levers = applied
    return box, servo


def apply_levers(servo, state, normal_stress_Pa, preset, progress=True):
    """The quasi-static levers of `preset` on a loaded prepared sample, before it is
    consolidated: the contact stiffness brought from the preparation's to the one of the
    stiffness number at normal_stress_Pa (halving or doubling every preset.restore_steps under
    the servo), the small grains' masses scaled (kept when the preparation scaled them,
    undone when it did and `preset` does not), the grid's mass scale set anew for the
    grains' time step at that stiffness. Returns what the run states (DIR/state.json's
    'levers', the summary's)."""
    from yade import O
    from ..scene import bonds
    out = dict(stiffness_number=preset.stiffness_number, contact_damping_ratio=preset.contact_damping_ratio,
               contact_damping_ratio_shear=preset.contact_damping_ratio_shear,
               small_grain_mass_scaling=preset.small_grain_mass_scaling)
    f0, f1 = state.sample["stiffness_factor"], subballast.contact_stiffness_factor(preset, normal_stress_Pa)
    out["stiffness_factor"] = levers.rescale_stiffness(
        f0, f1, preset.restore_steps,
        (lambda f: print(f"  stiffness x{f:.4g}: step {O.iter}  plate {servo.measuredStress / 1e3:.2f} kPa  dt {O.dt:.2e} s",
                         flush=True)) if progress else None)
    d50 = state.d50_m
    out["grain_contact_kn_N_m"] = preset.params.kn_N_m / 2 * f1
    out["stiffness_number_at_normal_stress"] = out["grain_contact_kn_N_m"] / (normal_stress_Pa * d50)
    sample = state.sample
    if preset.small_grain_mass_scaling and sample.get("small_grain_mass_scaling"):   # scaled in the preparation
        out.update({k: sample[k] for k in ("mass_scaled_grains", "mass_scaled_share_of_mass", "max_mass_scale")})
    elif preset.small_grain_mass_scaling:
        sizes = state.sizes_m or subballast.sieve_sizes_from_scene(state.clump_ids)
        out.update(levers.scale_small_grain_masses(state.clump_ids, sizes, d50,
                                                       gravity=bonds.labelled("newton").gravity))
    elif sample.get("small_grain_mass_scaling"):
        out["mass_scaling_undone_grains"] = levers.unscale_small_grain_masses()
    if state.grid_ids and state.sample.get("grid_mass_scale", 1.0) > 1.0:
        out.update(grids.cap_grid_mass(state.grid_ids))
    return out


def add_fabric_recorder(box, csv_path, velocity_m_s):
    """The shear test's fabric recorder (micromechanics.fabric_recorder: one row per mm of
    shear at `velocity_m_s` [m/s], shear strain from the moving half's travel over the box
    length) to `csv_path`, before the integrator. A scene that has one labelled "fabric"
    already (a test resumed from its checkpoint) keeps it, pointed at `csv_path`: the path
    it was saved with is that of the directory the checkpoint was written in, which a
    checkpoint copied or moved elsewhere must not write to."""
    from yade import O
    from ..scene import bonds
    from ..procedures import micromechanics as mm
    if not velocity_m_s > 0:
        raise ValueError(f"shear velocity = {velocity_m_s} m/s is invalid: expected > 0")
    fabric = bonds.labelled("fabric", required=False)
    if fabric is not None:
        fabric.file = str(csv_path)
        return
    steps_per_mm = max(1, int(1e-3 / (velocity_m_s * O.dt)))
    bonds.insert_before_integrator(mm.fabric_recorder(csv_path, steps_per_mm, strain=(box.moving[0], box.geometry.length_m)))


def shear_band_m(d50_m, sample_height_m=None):
    """The height of the shear band the inertial number is taken over [m]: 10 d50, but no more
    than the sample's height (the quick preset's 10 d50, 241 mm, exceed its 186 mm)."""
    band = 10 * d50_m
    return min(band, sample_height_m) if sample_height_m else band


def shear_velocity(case: ShearCase, density_kg_m3, preset=None, d50_m=None, sample_height_m=None):
    """The shear velocity [m/s] of `case`: its velocity_m_s, else the one that gives the
    preset's inertial number (preset: a SamplePreset, default shear_preset(case)'s) over a
    band of shear_band_m(d50_m, sample_height_m) (10 d50 when either is not given)."""
    from ..procedures import shearing
    if case.velocity_m_s:
        return case.velocity_m_s
    p = preset or shear_preset(case)
    band = 10.0 if d50_m is None else shear_band_m(d50_m, sample_height_m) / d50_m
    return shearing.quasi_static_velocity(density_kg_m3, case.normal_stress_Pa, p.shear_inertial_number,
                                    band_thickness_d50=band)


def sample_key(case: ShearCase, preset=None):
    """Name of a prepared sample in a sample store: what the preparation depends on."""
    p = preset or subballast.preset(case.preset)
    mu = "" if case.friction is None else f"_mu{case.friction:g}"
    kappa = "" if p.stiffness_number is None else f"_k{p.stiffness_number:g}"
    mass = "_ms" if p.small_grain_mass_scaling else ""
    return f"{p.name}_{case.grid}_s{case.seed}{mu}{kappa}{mass}"


def _check_stored_box(run, key, geometry):
    """ValueError when the store's sample `key` (copied into the run's folder) was prepared in
    a box other than `geometry` (None: BoxGeometry())'s, e.g. by a version with thinner walls."""
    import json
    from ..procedures import shearbox as sb
    with open(run.prepared_scene + ".json") as fh:
        theirs = json.load(fh)["geometry"]
    mine = asdict(geometry or sb.BoxGeometry())
    if theirs != mine:
        diff = ", ".join(f"{k} {theirs.get(k)} (expected {v})" for k, v in mine.items() if theirs.get(k) != v)
        raise ValueError(f"the stored sample {key} was prepared in another box: {diff}; use another sample store")


def run_shear(case: ShearCase, out_dir, preset=None, geometry=None, progress=True, stop_after_m=None, samples_dir=None):
    """Run (or resume) the test of `case` in out_dir (see the module doc). preset: a
    subballast.SamplePreset overriding case.preset (tests); geometry: a BoxGeometry.
    stop_after_m: stop once the shear displacement reaches it (as if interrupted).
    samples_dir: a store of prepared samples (by preset, grid, seed and friction): the test
    starts from the store's sample when it holds one, and a sample prepared here goes into
    it, so that tests differing only in the shear's settings shear the same grains.
    Returns the summary dict (None when stopped early)."""
    from yade import O
    from ..analysis import plots
    from ..procedures import micromechanics as mm, shearbox as sb, shearing
    os.makedirs(out_dir, exist_ok=True)
    run = RunFolder(out_dir)
    base = preparation_preset(case, preset)
    p = shear_preset(case, preset)   # (checks the levers before any step)
    state = run.read_state()
    if run.has_state():
        # a run saved before a case field existed ran with that field's default
        state.case = {**asdict(ShearCase()), **state.case}
        if state.case != asdict(case):
            raise ValueError(f"{out_dir} holds a run of another case ({state.case}): expected {asdict(case)}; "
                             "use another directory")
    t0 = time.time()
    state.case = asdict(case)
    if not state.prepared:
        key = sample_key(case, preset)
        store = SampleStore(samples_dir) if samples_dir else None
        prepared = store.get(key, run) if store else None
        if prepared is not None:
            _check_stored_box(run, key, geometry)
            prepared["sample_from_store"] = store.folder(key)
            if progress:
                print(f"prepared sample {key} taken from {samples_dir}", flush=True)
        else:
            prepared = _prepare(case, out_dir, base, geometry, progress)   # the preparation never depends on the levers
            if store:
                store.put(key, run, prepared)
        state.take_prepared(prepared)
        state.seconds += time.time() - t0
        t0 = time.time()
        run.save_state(state)
    csv_path = run.results_csv
    if state.checkpoint:
        box = sb.load_scene(run.checkpoint_scene)
        servo = sb.find_servo()
        rec = shearing.ShearRecorder(box=box, servo=servo, path=csv_path, target_stress_Pa=case.normal_stress_Pa,
                               fresh=False, **state.recorder)
        # rows written after the checkpoint are written again from it
        truncate_csv(csv_path, lambda r: float(r["shear_displacement_mm"]) <= 1e3 * rec.last_m + 1e-6)
        for path in (run.fabric_csv, run.polar_csv):
            truncate_csv(path, lambda r: float(r["iteration"]) <= O.iter)
        if progress:
            print(f"resuming {out_dir} at {1e3 * rec.displacement_m():.2f} mm", flush=True)
    else:
        box, servo = consolidate_prepared(out_dir, state, case.normal_stress_Pa, p, progress)
        # outputs of an attempt that never reached its first checkpoint start afresh
        for path in run.records():
            if os.path.exists(path):
                os.remove(path)
        state.snapshots = []
        rec = shearing.ShearRecorder(box=box, servo=servo, path=csv_path, target_stress_Pa=case.normal_stress_Pa)
    v = shear_velocity(case, state.density_kg_m3, p, state.d50_m, state.sample.get("sample_height_m"))
    state.shear_band_m = shear_band_m(state.d50_m, state.sample.get("sample_height_m"))
    grid_ref = None
    if state.grid_ids:
        ref_path = run.grid_reference
        if not os.path.exists(ref_path):
            mm.grid_reference(state.grid_ids).save(ref_path)
        grid_ref = mm.GridReference.load(ref_path)
    add_fabric_recorder(box, run.fabric_csv, v)
    done = state.snapshots
    while True:
        dh = rec.displacement_m()
        for eps in SNAPSHOT_STRAINS:
            pct = int(round(100 * eps))
            if pct not in done and dh >= eps * box.geometry.length_m - 1e-9:
                state.layer_forces[str(pct)] = _snapshot(box, out_dir, pct, grid_ref)
                done.append(pct)
                run.save_state(state)
        if dh >= case.distance_m - 1e-12 or (stop_after_m is not None and dh >= stop_after_m - 1e-12):
            break
        target = min(case.distance_m, (math.floor(dh / (case.checkpoint_mm * 1e-3) + 1e-9) + 1) * case.checkpoint_mm * 1e-3)
        for eps in SNAPSHOT_STRAINS:        # stop at the next snapshot strain too
            if dh < eps * box.geometry.length_m < target:
                target = eps * box.geometry.length_m
        segment = shearing.shear(box, servo, v, target, csv_path, state.d50_m, state.density_kg_m3, progress=progress,
                                 band_m=state.shear_band_m,
                       recorder=rec, inertial_limit=max(shearing.INERTIAL_NUMBER_LIMIT, 1.01 * p.shear_inertial_number),
                       total_m=case.distance_m, damping=p.shear_damping, integral_steps=case.servo_integral_steps)
        state.inertial_number = segment.inertial_number
        sb.save_scene(box, run.checkpoint_scene)
        state.checkpoint, state.recorder = True, rec.state()
        state.seconds += time.time() - t0
        t0 = time.time()
        run.save_state(state)
    if rec.displacement_m() < case.distance_m - 1e-12:
        return None
    figs = records.shear_figures(records.read_csv(csv_path))
    summary = dict(case=asdict(case), **{k: figs[k] for k in ("peak_stress_ratio", "shear_strain_at_peak",
                                                              "mean_stress_ratio_2_10", "normal_strain_at_10pct")},
                   max_inertial_number=state.inertial_number, shear_velocity_m_s=v, shear_damping=p.shear_damping,
                   n_clumps=state.n_clumps, n_grid_spheres=state.n_grid_spheres,
                   n_spheres=state.n_spheres_grains + state.n_grid_spheres, shear_band_m=state.shear_band_m,
                   levers=state.levers, geometry=asdict(box.geometry), **records.micromechanics_figures(run, state),
                   seconds=state.seconds + time.time() - t0, sample=state.sample)
    write_json(run.summary_json, summary, indent=1)   # atomic: the campaign takes a summary for a finished run
    label = f"{case.grid}, {case.normal_stress_Pa / 1e3:g} kPa, seed {case.seed}"
    plots.shear_curves([(csv_path, label)], run.shear_png)
    plots.fabric_evolution([(run.fabric_csv, label)], run.fabric_png)
    return summary
