"""Does the servo hold the normal stress at a given shear velocity? The spheres of
tests/py/test_shearbox.py (661 spheres of 5 mm, 50 x 50 x 30 mm box, 20 kPa, density x 100,
no gravity) consolidated, then sheared 1 mm; prints sigma_n, tau/sigma_n and the plate's
rise every 0.25 mm.

Run:  scripts/yade -j1 -n -x benchmarks/shear_rate_spheres.py VELOCITY_M_S   (e.g. 0.01, 0.2)
"""
import os
import sys
import tempfile

from yade import O

from yade_geogrid.scene import materials
from yade_geogrid.procedures import shearbox as sb, shearing

v = float(sys.argv[1]) if len(sys.argv) > 1 else 0.01
params = materials.SUBBALLAST.replace(kn_N_m=1e7, ks_N_m=5e6, density_kg_m3=2350 * 100)
box = sb.build_box(sb.BoxGeometry(length_m=0.05, width_m=0.05, height_m=0.03, headroom_m=0.07))
sb.sphere_sample(box, 2.5e-3, params=params, seed=1)
servo = sb.normal_stress_servo(box, 20e3, max_velocity_m_s=0.5)
O.engines = sb.engines(box, servo, damping=0.2, gravity=(0, 0, 0))
O.dt = 1e-6
sb.consolidate(box, servo)
csv_path = os.path.join(tempfile.mkdtemp(), "shear.csv")
run = shearing.shear(box, servo, v, 1.0e-3, csv_path, d50_m=5e-3, density_kg_m3=params.density_kg_m3,
               record_every_m=0.25e-3, progress=False)
for r in run.rows:
    print(f"{r['shear_displacement_mm']:.2f} mm  sigma_n {r['normal_stress_kPa']:.1f} kPa  tau/sigma_n "
          f"{r['stress_ratio']:.3f}  plate rise {-r['plate_displacement_mm']:.3f} mm")
sys.stdout.flush()
os._exit(0)
