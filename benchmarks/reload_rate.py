"""Time per step of a shear test over many steps after a fresh load of its checkpoint, then
after a reload in memory (O.saveTmp / O.loadTmp: every body, interaction and engine
allocated anew, in container order), to see whether a long run slows as the collider's
churn scatters the interactions in memory.

Run:  scripts/yade -j2 -n -x benchmarks/reload_rate.py DIR [blocks] [steps] [blocks_after]
      DIR: a shear run's directory holding checkpoint.yade.gz (e.g. from
      scripts/geogrid shear --grid none --preset quick --seed 1 --distance 1 --checkpoint-mm 0.5 --out DIR);
      default 40 blocks of 1000 steps, then 8 after the reload.
The moving half is sheared at the run's own velocity with the campaign's servo settings for
the shear (shearing.shear_engines); the recorders' Python callbacks are left out. Prints ms
per step, the interactions and contacts, and the moving half's position after each block.
"""
import os
import sys
import time

from yade import O
from yade.wrapper import PyRunner

from yade_geogrid.procedures import shearbox as sb, shearing
from yade_geogrid.runs import direct_shear
from yade_geogrid.analysis.run_folder import RunFolder
sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))   # under `yade -x`, __file__ is yade's own
from timing import timed_steps  # noqa: E402

run_dir = sys.argv[1]
blocks = int(sys.argv[2]) if len(sys.argv) > 2 else 40
steps = int(sys.argv[3]) if len(sys.argv) > 3 else 1000
blocks_after = int(sys.argv[4]) if len(sys.argv) > 4 else 8
state = RunFolder(run_dir).read_state()
case = direct_shear.ShearCase(**state.case)
velocity = direct_shear.shear_velocity(case, state.density_kg_m3)
box = sb.load_scene(os.path.join(run_dir, "checkpoint.yade.gz"))


def set_up():
    O.engines = [e for e in O.engines if not isinstance(e, PyRunner)]
    shearing.shear_engines(sb.find_servo(), velocity, case.servo_integral_steps)
    sb.set_shear_velocity(box, velocity)


set_up()
print(f"{run_dir}: {len(O.bodies)} bodies, v = {velocity:g} m/s, {O.numThreads} thread(s)", flush=True)
for label, n in (("fresh load", blocks), ("after reload", blocks_after)):
    for b in range(n):
        ms = timed_steps(steps) / steps * 1e3
        real = sum(1 for i in O.interactions if i.isReal)
        print(f"{label} block {b}: {ms:.2f} ms/step  iteration {O.iter}  interactions {len(O.interactions)}  "
              f"contacts {real}  moving half x {O.bodies[box.moving[0]].state.pos[0] * 1e3:.3f} mm", flush=True)
    if label == "fresh load":
        t = time.time()
        O.saveTmp("reload_rate")
        O.loadTmp("reload_rate")
        set_up()
        print(f"reload in memory: {time.time() - t:.1f} s", flush=True)
