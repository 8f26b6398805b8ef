"""One direct shear test of subballast, unreinforced or with a geogrid at the shear plane,
end to end and resumable (the paper's §3.4).

Phases, each ending in a checkpoint in the output directory (DIR/state.json says how far
the run got, so that the same call resumes an interrupted run instead of starting again):
1. prepared: the box; the grid (grids.install_in_box: at the shear plane, secured to the
   walls, two guard walls); the subballast sample generated and compacted around it, the
   guard walls removed, the sample relaxed (subballast.build_sample). Scene:
   DIR/prepared.yade.gz.
2. consolidated: the normal stress applied by the servo (shearbox.consolidate).
3. shear, in segments of `checkpoint_mm`: rows of DIR/results.csv every 1 mm
   (shearbox.ShearRecorder, appended and flushed row by row), the fabric tensor every row
   (DIR/fabric.csv), and at eps_s = 0, 5 and 10 % a polar histogram (DIR/polar.csv), the
   contact-force profile (DIR/force_profile_<pct>.csv) and, with a grid, its bond strains
   (DIR/grid_strain_<pct>.csv). After each segment the scene is saved to
   DIR/checkpoint.yade.gz with the recorder's state in DIR/state.json.
4. DIR/summary.json (peak_stress_ratio, shear_strain_at_peak, normal_strain_at_10pct - at the
   end of a shorter test -, max_inertial_number, n_clumps, n_grid_spheres, seconds summed
   over every session of the run) and the plots (DIR/shear.png, DIR/fabric.png).
"""
import json
import math
import os
import time
from dataclasses import dataclass, asdict, replace
from typing import Optional

import numpy as np

from . import grids, subballast

GRID_CHOICES = ("none",) + tuple(sorted(grids.GRIDS))
SNAPSHOT_STRAINS = (0.0, 0.05, 0.10)


@dataclass(frozen=True)
class ShearCase:
    """What one test is. velocity_m_s None: the velocity that keeps the inertial number at
    1e-3 (shearbox.inertial_number with a band of 10 d50)."""
    grid: str = "TG3"
    normal_stress_Pa: float = 6.7e3
    preset: str = "quick"
    seed: int = 1
    friction: Optional[float] = None      # grain friction mu (None: Table 3's 0.85)
    distance_m: float = 0.030
    velocity_m_s: Optional[float] = None
    checkpoint_mm: float = 5.0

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


def _state(out_dir):
    path = os.path.join(out_dir, "state.json")
    if not os.path.exists(path):
        return {}
    with open(path) as fh:
        return json.load(fh)


def _save_state(out_dir, state):
    path = os.path.join(out_dir, "state.json")
    with open(path + ".tmp", "w") as fh:
        json.dump(state, fh, indent=1)
    os.replace(path + ".tmp", path)


def _prepare(case, out_dir, preset, geometry, progress):
    from yade import O
    from . import shearbox as sb
    O.reset()
    box = sb.build_box(geometry or sb.BoxGeometry())
    inst = None
    if case.grid != "none":
        servo0 = sb.normal_stress_servo(box, preset.compaction_stress_Pa)
        servo0.dead = True
        O.engines = sb.engines(box, servo0)
        inst = grids.install_in_box(box, case.grid)
    sample = subballast.build_sample(box, preset, seed=case.seed, progress=progress, grid=inst)  # removes the guards
    sb.save_scene(box, os.path.join(out_dir, "prepared.yade.gz"))
    return dict(n_clumps=len(sample.clump_ids), clump_ids=sample.clump_ids, n_spheres_grains=sample.n_spheres,
                n_grid_spheres=len(inst.grid.ids) if inst else 0, grid_ids=inst.grid.ids if inst else [],
                d50_m=preset.curve.size_at(50) / 1000, density_kg_m3=preset.params.density_kg_m3,
                sample=sample.summary)


def _snapshot(box, out_dir, pct, grid_ref):
    from . import micromechanics as mm
    g = box.geometry
    mm.polar_recorder(os.path.join(out_dir, "polar.csv"), label=f"polar{pct}")()
    mm.contact_force_profile(0.0, g.height_m, g.height_m / 20).to_csv(os.path.join(out_dir, f"force_profile_{pct}.csv"))
    if grid_ref is not None:
        mm.bond_strains(grid_ref).to_csv(os.path.join(out_dir, f"grid_strain_{pct}.csv"))


def run_shear(case: ShearCase, out_dir, preset=None, geometry=None, progress=True, stop_after_m=None):
    """Run (or resume) the test of `case` in out_dir (see the module doc). preset: a
    subballast.SamplePreset overriding case.preset (tests); geometry: a BoxGeometry.
    stop_after_m: stop once the shear displacement reaches it (as if interrupted).
    Returns the summary dict (None when stopped early)."""
    from yade import O
    from . import micromechanics as mm, plots, shearbox as sb
    os.makedirs(out_dir, exist_ok=True)
    p = preset or subballast.preset(case.preset)
    if case.friction is not None:
        p = replace(p, params=p.params.replace(friction=case.friction))
    state = _state(out_dir)
    if state and state.get("case") != asdict(case):
        raise ValueError(f"{out_dir} holds a run of another case ({state.get('case')}): expected {asdict(case)}; "
                         "use another directory")
    t0 = time.time()
    state.setdefault("seconds", 0.0)
    state["case"] = asdict(case)
    if not state.get("prepared"):
        state.update(prepared=True, **_prepare(case, out_dir, p, geometry, progress))
        state["seconds"] += time.time() - t0
        t0 = time.time()
        _save_state(out_dir, state)
    csv_path = os.path.join(out_dir, "results.csv")
    if state.get("checkpoint"):
        box = sb.load_scene(os.path.join(out_dir, "checkpoint.yade.gz"))
        servo = [e for e in O.engines if e.__class__.__name__ == "NormalStressServo"][0]
        rec = sb.ShearRecorder(box=box, servo=servo, path=csv_path, target_stress_Pa=case.normal_stress_Pa,
                               fresh=False, **state["recorder"])
        if progress:
            print(f"resuming {out_dir} at {1e3 * rec.displacement_m():.2f} mm", flush=True)
    else:
        box = sb.load_scene(os.path.join(out_dir, "prepared.yade.gz"))
        servo = sb.normal_stress_servo(box, case.normal_stress_Pa)
        O.engines = sb.engines(box, servo)
        if state["grid_ids"]:
            grids.refresh_timestep(state["grid_ids"])   # the new time stepper does not see stress-free bonds
        sb.consolidate(box, servo, unbalanced_force=lambda: subballast.unbalanced_force_ratio(state["clump_ids"]))
        if os.path.exists(csv_path):
            os.remove(csv_path)     # rows of an attempt that never reached its first checkpoint
        rec = sb.ShearRecorder(box=box, servo=servo, path=csv_path, target_stress_Pa=case.normal_stress_Pa)
    v = case.velocity_m_s or sb.quasi_static_velocity(state["density_kg_m3"], case.normal_stress_Pa)
    grid_ref = None
    if state["grid_ids"]:
        ref_path = os.path.join(out_dir, "grid_reference.npz")
        if not os.path.exists(ref_path):
            mm.grid_reference(state["grid_ids"]).save(ref_path)
        grid_ref = mm.GridReference.load(ref_path)
    if not any(getattr(e, "label", "") == "fabric" for e in O.engines):
        from . import bonds
        steps_per_mm = max(1, int(1e-3 / (v * O.dt)))
        bonds.insert_before_integrator(mm.fabric_recorder(os.path.join(out_dir, "fabric.csv"), steps_per_mm,
                                                          strain=(box.moving[0], box.geometry.length_m)))
    done = state.setdefault("snapshots", [])
    while True:
        dh = rec.displacement_m()
        for eps in SNAPSHOT_STRAINS:
            pct = int(round(100 * eps))
            if pct not in done and dh >= eps * box.geometry.length_m - 1e-9:
                _snapshot(box, out_dir, pct, grid_ref)
                done.append(pct)
        if dh >= case.distance_m - 1e-12 or (stop_after_m is not None and dh >= stop_after_m - 1e-12):
            break
        target = min(case.distance_m, (math.floor(dh / (case.checkpoint_mm * 1e-3) + 1e-9) + 1) * case.checkpoint_mm * 1e-3)
        for eps in SNAPSHOT_STRAINS:        # stop at the next snapshot strain too
            if dh < eps * box.geometry.length_m < target:
                target = eps * box.geometry.length_m
        run = sb.shear(box, servo, v, target, csv_path, state["d50_m"], state["density_kg_m3"], progress=progress,
                       recorder=rec)
        state["inertial_number"] = run.inertial_number
        sb.save_scene(box, os.path.join(out_dir, "checkpoint.yade.gz"))
        state.update(checkpoint=True, recorder=rec.state())
        state["seconds"] += time.time() - t0
        t0 = time.time()
        _save_state(out_dir, state)
    if rec.displacement_m() < case.distance_m - 1e-12:
        return None
    rows = sb.read_record(csv_path)
    k = int(np.argmax([r["stress_ratio"] for r in rows]))
    es = [r["shear_strain"] for r in rows]
    en = [r["normal_strain"] for r in rows]
    summary = dict(case=asdict(case), peak_stress_ratio=rows[k]["stress_ratio"], shear_strain_at_peak=rows[k]["shear_strain"],
                   normal_strain_at_10pct=float(np.interp(0.10, es, en)) if es[-1] >= 0.10 else en[-1],
                   max_inertial_number=state["inertial_number"], shear_velocity_m_s=v,
                   n_clumps=state["n_clumps"], n_grid_spheres=state["n_grid_spheres"],
                   n_spheres=state["n_spheres_grains"] + state["n_grid_spheres"],
                   seconds=state["seconds"] + time.time() - t0, sample=state["sample"])
    with open(os.path.join(out_dir, "summary.json"), "w") as fh:
        json.dump(summary, fh, indent=1)
    label = f"{case.grid}, {case.normal_stress_Pa / 1e3:g} kPa, seed {case.seed}"
    plots.shear_curves([(csv_path, label)], os.path.join(out_dir, "shear.png"))
    plots.fabric_evolution([(os.path.join(out_dir, "fabric.csv"), label)], os.path.join(out_dir, "fabric.png"))
    return summary
