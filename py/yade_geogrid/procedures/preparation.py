"""The preparation of a subballast sample: its stages (stages.STAGES) run in turn, and the
sample's summary from their reports. With checkpoint_dir, the scene and the reports are
saved after every stage from the growth on (CHECKPOINT_SCENE, CHECKPOINT_STATE there), and
a build_sample of the same preset, seed and grid given that directory goes on after the
last stage saved: a preparation interrupted loses at most one stage.
"""
import json
import math
import os
import time
from dataclasses import asdict

from ..analysis.run_folder import write_json
from .stage_reports import (CompactionReport, FrictionReport, GrowthReport, GuardsReport, PlaceReport, RelaxReport,
                            ReleaseReport, RestoreReport)
from .stages import (STAGES, Preparation, compact, friction_on, grow, place_grains, relax, release_grid, remove_guards,
                     restore_stiffness)
from .subballast import Sample, SamplePreset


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


def check_contained(run: Preparation, stage):
    """RuntimeError when grains have left the box or are caught in its walls
    (shearbox.grains_outside) by the end of `stage` (its name): a sample that lost grains is
    not the sample its figures describe."""
    from yade import O
    from . import shearbox as sb
    out = sb.grains_outside(run.box, run.clump_ids)
    lost = [i for i in out if not all(math.isfinite(v) for k in O.bodies[i].shape.members.keys() for v in O.bodies[k].state.pos)]
    if lost:
        raise RuntimeError(f"{stage}: {len(lost)} grains have members at non-finite positions (e.g. grain #{lost[0]}, "
                           f"orientation {O.bodies[lost[0]].state.ori}): the stage was unstable")
    if out:
        x, y, z = O.bodies[out[0]].state.pos
        raise RuntimeError(f"{stage}: {len(out)} of {len(run.clump_ids)} grains have left the box or are caught in its walls "
                           f"(a member sphere past a wall's mid-plane; e.g. grain #{out[0]} at ({x:.4g}, {y:.4g}, {z:.4g}) m): "
                           "expected none; thicker walls (BoxGeometry.wall_thickness_m) "
                           "or stiffer contacts (SamplePreset.prep_stiffness_factor) keep them in")


def build_sample(box, p: SamplePreset, seed=1, progress=True, library=None, stop_after=None, grid=None,
                 checkpoint_dir=None):
    """Generate, compact and relax a sample in the box of the current scene, stage by stage
    (STAGES). Returns a Sample whose summary holds the figures of each stage
    (`sample.summary["seconds"]`: the whole preparation's).
    stop_after: a stage of STAGES (e.g. stages.grow) to stop after it.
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
        check_contained(run, stage.__name__)
        if checkpoint_dir and stage is not place_grains and stage is not STAGES[-1]:
            save_checkpoint(checkpoint_dir, run, reports, stage)
        if stage is stop_after:
            break
    run.sample.summary = summary_of(reports)
    run.sample.box, run.sample.grid = run.box, run.grid
    if relax in reports:
        run.sample.summary["seconds"] = time.time() - run.t0
    return run.sample
