"""A quick sample's preparation in a box of a given wall thickness, to see whether grains leave
it and what the prepared sample's figures are (the preparation of a campaign test: the quick
preset, unreinforced or with a grid, the seed given):

  scripts/yade -n -x benchmarks/wall_leak.py GRID SEED OUT_DIR [WALL_MM]

GRID: none, BG1, BG2 or TG3; WALL_MM: the walls', base's and plate's thickness [mm] (default:
BoxGeometry's). Prints RESULT with the error the preparation stopped at when grains left the
box or went non-finite (preparation.check_contained, subballast.check_calm), or else the
prepared sample's figures, and the wall time."""
import json
import os
import sys
import time

from yade_geogrid.procedures import shearbox as sb
from yade_geogrid.runs import direct_shear

if len(sys.argv) < 4:
    sys.exit(__doc__)
grid, seed, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
geometry = sb.BoxGeometry(**({} if len(sys.argv) < 5 else dict(wall_thickness_m=float(sys.argv[4]) / 1e3)))
case = direct_shear.ShearCase(grid=grid, normal_stress_Pa=6.7e3, preset="quick", seed=seed)
os.makedirs(out, exist_ok=True)
t0 = time.time()
result = dict(grid=grid, seed=seed, wall_thickness_m=geometry.wall_thickness_m)
try:
    prepared = direct_shear._prepare(case, out, direct_shear.preparation_preset(case), geometry, progress=True)
    s = prepared["sample"]
    result.update(stopped=None, **{k: s.get(k) for k in (
        "unit_weight_kN_per_m3", "porosity", "sample_height_m", "relaxed_plate_stress_kPa", "relaxed_base_stress_kPa",
        "unbalanced_force", "compaction_steps", "relax_steps")})
except RuntimeError as e:
    if "have left the box" not in str(e) and "non-finite" not in str(e):
        raise
    result.update(stopped=str(e))
result["seconds"] = time.time() - t0
print("RESULT " + json.dumps(result), flush=True)
os._exit(0)
