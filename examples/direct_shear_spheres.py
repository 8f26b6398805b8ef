"""Direct shear of plain frictional spheres at sigma_n = 20 kPa in the paper's 300 x 300 x 200 mm
split box: tau/sigma_n and eps_n against eps_s, as CSV and PNG.

Run:  scripts/yade -j2 -n -x examples/direct_shear_spheres.py [OUT_DIR]   (default out/spheres-20kPa)

Spheres, not the subballast clumps: diameter 20 mm +- 20 %, friction 0.5, kn = 1e7 N/m and
ks = 5e6 N/m per sphere (stiffness number kn / (sigma_n d) = 2.5e4, well above 1e4), real
density 2350 kg/m3 and gravity; side walls smooth, base and plate rough (mu = 0.5); local
damping 0.2. Sheared at 20 mm/s (inertial number about 7e-4) to 30 mm, recorded every 1 mm.
"""
import os
import sys
import time

from yade import O

from yade_geogrid.analysis import plots
from yade_geogrid.scene import materials
from yade_geogrid.procedures import shearbox as sb, shearing

out = sys.argv[1] if len(sys.argv) > 1 else os.path.join("out", "spheres-20kPa")
os.makedirs(out, exist_ok=True)
csv_path = os.path.join(out, "results.csv")
if os.path.exists(csv_path):
    os.remove(csv_path)
t0 = time.time()
sigma_n = 20e3
params = materials.LinearBondParameters(density_kg_m3=2350.0, friction=0.5, kn_N_m=1e7, ks_N_m=5e6)
box = sb.build_box(sb.BoxGeometry())
grains = sb.sphere_sample(box, radius_m=0.010, rel_fuzz=0.2, params=params, seed=1)
servo = sb.normal_stress_servo(box, sigma_n, max_velocity_m_s=0.5)
O.engines = sb.engines(box, servo, damping=0.2)
O.dt = 1e-6   # replaced by GlobalStiffnessTimeStepper at the first steps
print(f"{len(grains)} spheres; consolidating under {sigma_n / 1e3:g} kPa", flush=True)
steps = sb.consolidate(box, servo, progress=lambda i, s, u: print(f"  step {i}  plate stress {s / 1e3:6.2f} kPa  "
                                                                  f"unbalanced {u:.3f}", flush=True)
                        if i % 10000 == 0 else None)
print(f"consolidated in {steps} steps, {time.time() - t0:.0f} s; sample height {box.plate_bottom_z() * 1e3:.1f} mm",
      flush=True)
servo.maxVelocity = 0.05
run = shearing.shear(box, servo, velocity_m_s=0.02, distance_m=0.030, csv_path=csv_path, d50_m=0.020,
               density_kg_m3=params.density_kg_m3)
png = plots.shear_curves([(csv_path, "spheres, 20 kPa")], os.path.join(out, "shear.png"),
                         title="Direct shear of frictional spheres, $\\sigma_n$ = 20 kPa")
peak = max(run.rows, key=lambda r: r["stress_ratio"])
print(f"peak tau/sigma_n {peak['stress_ratio']:.3f} at eps_s {peak['shear_strain']:.1%}; "
      f"eps_n at 10 %: {run.rows[-1]['normal_strain']:.4f}")
print(f"wrote {csv_path} and {png}; total {time.time() - t0:.0f} s ({run.steps} shear steps, {run.seconds:.0f} s)")
