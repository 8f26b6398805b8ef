"""Does the undamped shear of clumps depend on the shear velocity? The 60 mm test box of
tests/py/test_subballast.py (SMALL preset: its gradation scaled to d_max 16 mm, 4-sphere
clumps), unreinforced, 6.7 kPa, one fresh sample per seed and velocity (the campaign's
preparation and consolidation), sheared `distance` mm; prints per run the record's means of
tau/sigma_n (each row of the record is the mean since the previous one), the plate's rise
and sigma_n, and per velocity the mean over the seeds.

Run:  scripts/yade -j1 -n -x benchmarks/shear_rate_clumps.py [distance_mm] [seeds] [velocities]
      e.g. 1.5 2,3,4 0.017,0.0085,0.00425   (the default; about 45 min at 1 thread)
"""
import os
import sys
import tempfile
import time

here = os.path.dirname(os.path.abspath(sys.argv[0]))   # (under yade -x, __file__ is yade itself)
sys.path.insert(0, os.path.join(here, "..", "tests", "py"))
from test_subballast import SMALL, SMALL_BOX  # noqa: E402  (the tests' 60 mm box)

from yade_geogrid.analysis import records  # noqa: E402
from yade_geogrid.runs import direct_shear  # noqa: E402

distance_mm = float(sys.argv[1]) if len(sys.argv) > 1 else 1.5
seeds = [int(s) for s in sys.argv[2].split(",")] if len(sys.argv) > 2 else [2, 3, 4]
velocities = [float(v) for v in sys.argv[3].split(",")] if len(sys.argv) > 3 else [0.017, 0.0085, 0.00425]

out = tempfile.mkdtemp(prefix="shear_rate_clumps_")
print(f"shear rate, 60 mm box, SMALL preset, 6.7 kPa, undamped shear (damping {SMALL.shear_damping}), "
      f"{distance_mm} mm; runs in {out}", flush=True)
means = {}
for v in velocities:
    for seed in seeds:
        run_dir = os.path.join(out, f"s{seed}_v{v}")
        case = direct_shear.ShearCase(grid="none", normal_stress_Pa=6.7e3, seed=seed, distance_m=distance_mm * 1e-3,
                                  velocity_m_s=v, checkpoint_mm=1.0)
        t = time.time()
        direct_shear.run_shear(case, run_dir, preset=SMALL, geometry=SMALL_BOX, progress=False)
        rows = records.read_csv(os.path.join(run_dir, "results.csv"))[1:]
        cells = "  ".join(f"{r['shear_displacement_mm']:.1f} mm: {r['stress_ratio']:.3f} (rise "
                          f"{-r['plate_displacement_mm']:.3f} mm, sigma_n {r['normal_stress_kPa']:.2f} kPa)"
                          for r in rows)
        print(f"v {v:g} m/s seed {seed}: {cells}   [{time.time() - t:.0f} s]", flush=True)
        for r in rows:
            means.setdefault((v, round(r["shear_displacement_mm"], 2)), []).append(r["stress_ratio"])
print("mean over the seeds of tau/sigma_n (record rows: means since the previous row):")
for (v, d), vals in sorted(means.items(), key=lambda kv: (kv[0][1], -kv[0][0])):
    print(f"  up to {d:.1f} mm, v {v:g} m/s: {sum(vals) / len(vals):.3f}  ({len(vals)} seeds)")
