"""Where a saved scene's grains are against the box they should be in: for each scene, the
clumps whose centres lie below the base (z < 0), beyond a side wall (x or y outside the
box, along x the fixed half's span; for a scene before shearing), or above the plate, and
the member spheres whose centres lie inside the base. Self-contained (the box's ids from the
scene's sidecar), so that it reads scenes of earlier builds run with the build that saved
them:

  scripts/yade -n -x benchmarks/grains_outside.py SCENE [SCENE ...]
"""
import os
import sys

import numpy as np
from yade import O

from yade_geogrid.procedures import shearbox as sb

print("| scene | clumps | below the base | beyond a side wall | above the plate | member centres inside the base | largest member radius [mm] |")
print("|---|---|---|---|---|---|---|")
for path in sys.argv[1:]:
    box = sb.load_scene(path)
    g = box.geometry
    c = np.array([b.state.pos for b in O.bodies if b is not None and b.isClump])
    m = [(b.state.pos[2], b.shape.radius) for b in O.bodies if b is not None and b.isClumpMember]
    mz, mr = np.array([v[0] for v in m]), np.array([v[1] for v in m])
    below = c[:, 2] < 0
    side = ~below & ((c[:, 0] < 0) | (c[:, 0] > g.length_m) | (c[:, 1] < 0) | (c[:, 1] > g.width_m))
    above = c[:, 2] > box.plate_bottom_z()
    t = g.wall_thickness_m
    name = os.path.basename(os.path.dirname(os.path.abspath(path)))
    print(f"| {name} | {len(c)} | {below.sum()} | {side.sum()} | {above.sum()} | {((mz < 0) & (mz > -t)).sum()} | "
          f"{mr.max() * 1e3:.1f} |", flush=True)
