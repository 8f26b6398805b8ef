"""Where a prepared reinforced sample's grid lies and how high its plate stands: the height of
the grid's spheres against the shear plane (mean, lowest, highest, standard deviation) and
the plate's lower face, for each scene given (prepared.yade.gz of a run folder or of the
sample store). The lower half's walls are fixed, so a plate that ends lower than in an
unreinforced sample means a thinner upper layer, not a grid pushed down.

Run:  scripts/yade -n -x benchmarks/grid_level.py SCENE [SCENE ...]
"""
import os
import sys

import numpy as np
from yade import O

from yade_geogrid.procedures import shearbox as sb
from yade_geogrid.scene import masks

print("| scene | grid spheres | z mean [mm] | z min [mm] | z max [mm] | z sd [mm] | plate [mm] | shear plane [mm] |")
print("|---|---|---|---|---|---|---|---|")
for path in sys.argv[1:]:
    box = sb.load_scene(path)
    z = np.array([b.state.pos[2] for b in O.bodies if b is not None and b.groupMask & masks.GRID_MASK]) * 1e3
    name = os.path.basename(os.path.dirname(os.path.abspath(path)))
    if z.size == 0:
        print(f"| {name} | 0 | - | - | - | - | {box.plate_bottom_z() * 1e3:.2f} | {box.geometry.shear_plane_z_m * 1e3:.1f} |")
        continue
    print(f"| {name} | {z.size} | {z.mean():.2f} | {z.min():.2f} | {z.max():.2f} | {z.std():.2f} | "
          f"{box.plate_bottom_z() * 1e3:.2f} | {box.geometry.shear_plane_z_m * 1e3:.1f} |", flush=True)
