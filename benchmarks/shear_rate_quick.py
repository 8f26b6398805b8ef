"""Rate dependence on one prepared sample: the sample a shear run prepared (its
`prepared.yade.gz`, e.g. of `scripts/geogrid shear --grid none --preset quick --seed 1
--distance 0.25 --out DIR`) is consolidated to sigma_n as the campaign does, then sheared
undamped at each velocity from that same state, recording every 0.25 mm (each row the mean
since the previous one); prints tau/sigma_n, the plate's rise and sigma_n per row.

Run:  scripts/yade -j1 -n -x benchmarks/shear_rate_quick.py DIR [distance_mm] [velocities] [sigma_n_Pa] [integral_steps]
      e.g. DIR 1.0 0.017,0.0085,0.00425 6700 400  (the default; ~10 / 20 / 40 min per mm at 1 thread)
integral_steps: the servo's integral part during the shear (shearing.shear's integral_steps,
NormalStressServo.integralSteps; 400 by default, as the campaign).
"""
import os
import sys
import tempfile
import time

from yade_geogrid.procedures import shearing, subballast
from yade_geogrid.runs import direct_shear
from yade_geogrid.analysis.run_folder import RunFolder

if len(sys.argv) < 2:
    sys.exit("usage: benchmarks/shear_rate_quick.py DIR [distance_mm] [velocities] [sigma_n_Pa]: "
             "DIR is a shear run's output directory (it holds prepared.yade.gz and state.json)")
src = sys.argv[1]
distance_mm = float(sys.argv[2]) if len(sys.argv) > 2 else 1.0
velocities = [float(v) for v in sys.argv[3].split(",")] if len(sys.argv) > 3 else [0.017, 0.0085, 0.00425]
sigma_n = float(sys.argv[4]) if len(sys.argv) > 4 else 6.7e3
integral_steps = float(sys.argv[5]) if len(sys.argv) > 5 else 400
if not (distance_mm > 0 and all(v > 0 for v in velocities) and sigma_n > 0 and integral_steps >= 0):
    sys.exit(f"shear_rate_quick.py: distance {distance_mm} mm, velocities {velocities} m/s, sigma_n {sigma_n} Pa, "
             f"integral_steps {integral_steps}: expected distance, velocities and sigma_n > 0, integral_steps >= 0")
state = RunFolder(src).read_state()
p = subballast.preset(state.case["preset"])
out = tempfile.mkdtemp(prefix="shear_rate_quick_")
print(f"rate series on {src}: {distance_mm} mm at {velocities} m/s, {sigma_n / 1e3:g} kPa, shear damping "
      f"{p.shear_damping}, servo integral over {integral_steps:g} steps; records in {out}", flush=True)
for v in velocities:
    box, servo = direct_shear.consolidate_prepared(src, state, sigma_n, p, progress=False)
    path = os.path.join(out, f"v{v:g}.csv")
    rec = shearing.ShearRecorder(box=box, servo=servo, path=path, target_stress_Pa=sigma_n, every_m=0.25e-3)
    rec(force=True)
    t = time.time()
    run = shearing.shear(box, servo, v, distance_mm * 1e-3, path, state.d50_m, state.density_kg_m3, progress=False,
                   recorder=rec, damping=p.shear_damping, integral_steps=integral_steps)
    rows = "  ".join(f"{r['shear_displacement_mm']:.2f}: {r['stress_ratio']:.3f} / {-r['plate_displacement_mm']:.3f} / "
                     f"{r['normal_stress_kPa']:.2f}" for r in run.rows[1:])
    print(f"v {v:g} m/s (I = {run.inertial_number:.2e}), mm: tau/sigma_n / plate rise mm / sigma_n kPa:  {rows}"
          f"   [{time.time() - t:.0f} s]", flush=True)
