"""DEM tensile test of a geogrid and the calibration of its bond stiffness (the paper's
Fig. 4; methods brief §3.1).

Specimen (in the style of ASTM D6637 method B, multi-rib, and D4885, wide width): a piece
of the sheet cut `n_ribs` ribs wide across the machine direction (each rib standing for one
pitch of width; TG3: one spacing of its x-ribs, p sqrt(3)/2) and `n_cells` apertures long,
with half a pitch of rib beyond the outer junction rows at each end. Loaded along the
machine direction (x, the MD ribs).

Clamps: at each end the spheres within p/2 + w of the end (the rib ends and the first row
of junctions) are gripped: all their degrees of freedom are prescribed; one clamp is at
rest, the other moves along +x at constant speed after a short linear ramp. Gauge length
L0 = specimen length - 2 (p/2 + w); strain = clamp displacement / L0; tension per metre
width = the mean of the two clamps' reaction forces / specimen width.

Rate: `strain_rate_per_s` (default 10 /s; the lab's is far slower, but a DEM test is
quasi-static once the strain added while a stress wave crosses the specimen is small: at
10 /s about 1e-3 per crossing here). The result's sensitivity to it is measured by
running at half the rate (see docs/method.md). No gravity; local damping 0.7 (PFC's
default for such calibrations). Out-of-plane buckling is not modelled (the paper's stated
limitation): the sheet stays plane because nothing pushes it out of its plane.

Calibration (§3.1: "varying bond stiffness until the force-strain curve matches"): only
k̄n and k̄s are changed, together (Table 2 has k̄n = k̄s), until the tension at 5 % strain
matches Table 1 within `tolerance`; the stiffness is updated by a secant step on
log T5 against log k̄n (the response is close to proportional to k̄n). Strengths,
radius multiplier and linear stiffness stay at Table 2's values.
"""
import json
import math
import os
import time
from dataclasses import dataclass, asdict
from typing import Optional


from ..geometry import sheets
from ..scene import materials
from . import grids
from ..analysis import records
from ..analysis.run_folder import write_json


@dataclass(frozen=True)
class TensileSetup:
    n_ribs: int = 3
    n_cells: int = 2
    strain_rate_per_s: float = 10.0
    ramp_strain: float = 0.002        # the moving clamp reaches its speed over this strain
    max_strain: float = 0.30
    record_every_strain: float = 0.001
    damping: float = 0.7
    timestep_safety: float = 0.8

    def __post_init__(self):
        if self.n_ribs < 1 or self.n_cells < 1:
            raise ValueError(f"n_ribs = {self.n_ribs}, n_cells = {self.n_cells} are invalid: expected >= 1 each")
        for k in ("strain_rate_per_s", "max_strain", "record_every_strain"):
            if not getattr(self, k) > 0:
                raise ValueError(f"TensileSetup.{k} = {getattr(self, k)} is invalid: expected a value > 0")
        if not 0 <= self.damping < 1:
            raise ValueError(f"TensileSetup.damping = {self.damping} is invalid: expected 0 <= damping < 1")


@dataclass
class TensileResult:
    grid: str
    pb_kn_Pa_m: float
    strain: list
    tension_kN_per_m: list
    specimen: dict
    seconds: float
    steps: int
    failed: bool
    broken_bonds: int
    tension_at_2pct_kN_per_m: Optional[float] = None
    tension_at_5pct_kN_per_m: Optional[float] = None
    ultimate_kN_per_m: Optional[float] = None
    strain_at_ultimate: Optional[float] = None
    clamp_force_mismatch: float = 0.0   # max |F_fixed - F_moving| / peak F, up to the peak (quasi-static check)

    def summary(self, spec=None):
        d = {k: v for k, v in asdict(self).items() if k not in ("strain", "tension_kN_per_m")}
        if spec is not None:
            d.update(target_tension_at_5pct_kN_per_m=spec.tension_5pct_kN_m, target_ultimate_kN_per_m=spec.ultimate_kN_m)
        return d


def specimen_sheet(spec, setup: TensileSetup):
    """The specimen's spheres and its dimensions [mm]."""
    p, w = spec.pitch_mm, spec.rib_width_mm
    band = p if spec.structure == "biaxial" else p * math.sqrt(3) / 2
    length, width = (setup.n_cells + 1) * p, setup.n_ribs * band
    sheet = sheets.build_sheet(spec, length, width, origin_mm=(p / 2, band / 2))
    grip = p / 2 + w
    return sheet, dict(length_mm=length, width_mm=width, grip_mm=grip, gauge_mm=length - 2 * grip,
                       n_ribs=setup.n_ribs, n_cells=setup.n_cells, n_spheres=sheet.n_spheres)


def tensile_test(name, params=None, setup=TensileSetup(), stop_strain=None, csv_path=None, progress=True):
    """Run the tensile test of grid `name` (see the module doc) in a fresh scene.
    params: materials.LinearBondParameters (default: Table 2 with the saved calibration).
    stop_strain: end there (calibration runs); otherwise run to failure (tension below half
    its peak after the peak) or setup.max_strain. csv_path: the curve, appended row by row."""
    from yade import O, utils
    from yade.wrapper import GlobalStiffnessTimeStepper
    from ..scene import bonds
    spec = sheets.grid(name)
    params = params or grids.calibrated_parameters(spec.name)
    if stop_strain is not None and not stop_strain > 0:
        raise ValueError(f"stop_strain = {stop_strain} is invalid: expected a value > 0")
    t0 = time.time()
    O.reset()
    sheet, dims = specimen_sheet(spec, setup)
    gb = grids.add_sheet(sheet, 0.0, params)
    O.engines = bonds.engines(damping=setup.damping)
    O.engines = O.engines[:3] + [GlobalStiffnessTimeStepper(timestepSafetyCoefficient=setup.timestep_safety,
                                                            timeStepUpdateInterval=50, label="timestepper")] + O.engines[3:]
    O.dt = utils.PWaveTimeStep()   # replaced by the bonded spheres' critical step once bonded
    n_bonds = grids.bond_sheet(gb)
    L, W, grip, L0 = (dims[k] / 1000 for k in ("length_mm", "width_mm", "grip_mm", "gauge_mm"))
    fixed, moving = [], []
    for i in gb.ids:
        x = O.bodies[i].state.pos[0]
        if x < grip:
            fixed.append(i)
        elif x > L - grip:
            moving.append(i)
    for i in fixed + moving:
        O.bodies[i].state.blockedDOFs = "xyzXYZ"
        O.bodies[i].state.vel = O.bodies[i].state.angVel = (0, 0, 0)
    v = setup.strain_rate_per_s * L0
    x0 = {i: O.bodies[i].state.pos[0] for i in moving}
    dims.update(n_bonds=n_bonds, clamp_speed_m_s=v, strain_rate_per_s=setup.strain_rate_per_s, n_gripped=len(fixed) + len(moving))
    rows = []
    end = stop_strain if stop_strain is not None else setup.max_strain
    fh = None
    if csv_path:
        fh = open(csv_path, "w", newline="")
        fh.write(f"# tensile test of {spec.name}: pb_kn = {params.pb_kn_Pa_m:.6g} Pa/m, gauge {dims['gauge_mm']:.2f} mm, "
                 f"width {dims['width_mm']:.2f} mm, strain rate {setup.strain_rate_per_s} /s\n")
        fh.write("strain,tension_kN_per_m,fixed_clamp_kN_per_m,moving_clamp_kN_per_m,broken_bonds\n")
    law = bonds.labelled("law2pb")
    peak, failed = 0.0, False
    next_record = setup.record_every_strain
    shown = time.time()
    try:
        while True:
            disp = O.bodies[moving[0]].state.pos[0] - x0[moving[0]]
            eps = disp / L0
            ramp = min(1.0, eps / setup.ramp_strain) if setup.ramp_strain > 0 else 1.0
            speed = v * max(ramp, 0.05)
            for i in moving:
                O.bodies[i].state.vel = (speed, 0, 0)
            n = max(1, int(min(200, (next_record - eps) * L0 / (speed * O.dt))))
            O.run(n, True)
            eps = (O.bodies[moving[0]].state.pos[0] - x0[moving[0]]) / L0
            if eps + 1e-12 < next_record:
                continue
            next_record += setup.record_every_strain
            f_fixed = sum(O.forces.f(i, True)[0] for i in fixed)
            f_moving = -sum(O.forces.f(i, True)[0] for i in moving)
            t = 0.5 * (f_fixed + f_moving) / W / 1e3
            broken = law.brokenInTension + law.brokenInShear
            rows.append(dict(strain=eps, tension_kN_per_m=t, fixed_clamp_kN_per_m=f_fixed / W / 1e3,
                             moving_clamp_kN_per_m=f_moving / W / 1e3))
            if fh:
                fh.write(f"{eps:.6f},{t:.6f},{f_fixed / W / 1e3:.6f},{f_moving / W / 1e3:.6f},{broken}\n")
                fh.flush()
            peak = max(peak, t)
            if progress and time.time() - shown > 10:
                shown = time.time()
                rate = eps / (time.time() - t0)
                print(f"  tensile {spec.name}: step {O.iter}  strain {100 * eps:.2f} %  tension {t:.2f} kN/m  "
                      f"broken bonds {broken}  time left <= {(end - eps) / max(rate, 1e-12):.0f} s", flush=True)
            if peak > 0 and t < 0.5 * peak and broken > 0:
                failed = True
                break
            if eps >= end:
                break
    finally:
        if fh:
            fh.close()
    strain, tension = [r["strain"] for r in rows], [r["tension_kN_per_m"] for r in rows]
    res = TensileResult(spec.name, params.pb_kn_Pa_m, strain, tension, dims, time.time() - t0, O.iter, failed,
                        law.brokenInTension + law.brokenInShear)
    if rows:
        f = records.tensile_figures(rows)
        res.tension_at_2pct_kN_per_m, res.tension_at_5pct_kN_per_m = f["tension_at_2pct_kN_per_m"], f["tension_at_5pct_kN_per_m"]
        res.ultimate_kN_per_m, res.strain_at_ultimate = (f["peak_kN_per_m"], f["strain_at_peak"]) if failed else (None, None)
        res.clamp_force_mismatch = f["clamp_force_mismatch"]
    dims["timestep_s"] = O.dt
    return res


def calibrate(name, setup=TensileSetup(), tolerance=0.01, max_runs=6, start=None, progress=True):
    """Bond stiffness (k̄n = k̄s) giving Table 1's tension at 5 % strain within `tolerance`
    (see the module doc). Returns dict(pb_kn_Pa_m, pb_ks_Pa_m, runs=[(k, T5), ...])."""
    spec = sheets.grid(name)
    if not 0 < tolerance < 0.05:
        raise ValueError(f"tolerance = {tolerance} is invalid: expected 0 < tolerance < 0.05")
    target = spec.tension_5pct_kN_m
    k = start or materials.GEOGRID.pb_kn_Pa_m
    runs = []
    slope = 1.0
    for _ in range(max_runs):
        params = materials.GEOGRID.replace(pb_kn_Pa_m=k, pb_ks_Pa_m=k)
        r = tensile_test(spec.name, params, setup, stop_strain=0.0505, progress=False)
        t5 = r.tension_at_5pct_kN_per_m
        if t5 is None or not t5 > 0:
            raise RuntimeError(f"{spec.name}: no tension at 5 % strain with pb_kn = {k:.4g} Pa/m (broken bonds {r.broken_bonds})")
        runs.append(dict(pb_kn_Pa_m=k, tension_at_5pct_kN_per_m=t5, broken_bonds=r.broken_bonds, seconds=r.seconds))
        if progress:
            print(f"  calibrate {spec.name}: pb_kn = {k:.5g} Pa/m -> T(5 %) = {t5:.3f} kN/m (target {target}), "
                  f"{r.seconds:.0f} s", flush=True)
        if abs(t5 / target - 1) <= tolerance:
            return dict(grid=spec.name, pb_kn_Pa_m=k, pb_ks_Pa_m=k, tension_at_5pct_kN_per_m=t5,
                        target_kN_per_m=target, tolerance=tolerance, runs=runs, setup=asdict(setup))
        if len(runs) >= 2:
            (k1, t1), (k2, t2) = ((q["pb_kn_Pa_m"], q["tension_at_5pct_kN_per_m"]) for q in runs[-2:])
            if t1 != t2 and k1 != k2:
                slope = max(0.2, math.log(t2 / t1) / math.log(k2 / k1))
        k = k * (target / t5) ** (1 / slope)
    raise RuntimeError(f"{spec.name}: calibration did not converge in {max_runs} runs: {runs}")


def save_calibration(result, path):
    """Merge one grid's calibration into the calibration file `path` (a JSON object by grid
    name, created if needed; grids.calibrated_parameters reads it). Returns path."""
    data = {}
    if os.path.exists(path):
        with open(path) as fh:
            data = json.load(fh)
    data[result["grid"]] = {k: result[k] for k in ("pb_kn_Pa_m", "pb_ks_Pa_m", "tension_at_5pct_kN_per_m",
                                                   "target_kN_per_m", "tolerance", "setup")}
    write_json(path, data, indent=1, sort_keys=True)
    return path
