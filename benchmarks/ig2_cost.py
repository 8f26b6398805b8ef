"""YADE's sphere-sphere geometry functor against the package's one without the shear
increment (Ig2_Sphere_Sphere_ScGeomNoIncrement), on one shear-test scene in one process:
blocks of steps alternating between the two, the same engines otherwise; prints each one's
best and median time per step and the ratio of the medians.

Run:  scripts/yade -j1 -n -x benchmarks/ig2_cost.py SCENE [ROUNDS] [STEPS]
  SCENE  a shear test's checkpoint.yade.gz (e.g. of `scripts/geogrid shear --grid none
         --preset quick --seed 4 --distance 1 --out DIR`); ROUNDS (5) pairs of blocks of STEPS
         (200) steps, in the order a b b a ...
"""
import os
import statistics
import sys

from yade import O
from yade.wrapper import Ig2_Box_Sphere_ScGeom, Ig2_Sphere_Sphere_ScGeom, Ig2_Sphere_Sphere_ScGeomNoIncrement, InteractionLoop

from yade_geogrid.procedures import shearbox as sb, shearing
sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))   # under `yade -x`, __file__ is yade's own
from timing import timed_steps  # noqa: E402


def use(cls):
    eng = list(O.engines)
    k = [i for i, e in enumerate(eng) if isinstance(e, InteractionLoop)][0]
    old = eng[k]
    eng[k] = InteractionLoop([cls(label="ig2ss"), Ig2_Box_Sphere_ScGeom()], list(old.physDispatcher.functors),
                             list(old.lawDispatcher.functors))
    O.engines = eng


def main(path, rounds=5, steps=200):
    box = sb.load_scene(path)
    servo = sb.find_servo()
    v = shearing.quasi_static_velocity(2350.0, servo.targetStress)
    shearing.shear_engines(servo, v, damping=0.0)
    sb.set_shear_velocity(box, v)
    O.run(steps, True)
    pair = [("YADE's Ig2_Sphere_Sphere_ScGeom", Ig2_Sphere_Sphere_ScGeom),
            ("Ig2_Sphere_Sphere_ScGeomNoIncrement", Ig2_Sphere_Sphere_ScGeomNoIncrement)]
    res = {name: [] for name, _ in pair}
    for r in range(rounds):
        for name, cls in (pair if r % 2 == 0 else pair[::-1]):
            use(cls)
            O.run(20, True)
            res[name].append(timed_steps(steps) / steps)
    for name, ts in res.items():
        print(f"{name:40s} best {1e3 * min(ts):.2f} ms/step, median {1e3 * statistics.median(ts):.2f} ms/step")
    a, b = (statistics.median(res[n]) for n, _ in pair)
    print(f"ratio of the medians (package / YADE's): {b / a:.3f}")


if __name__ == "__main__":
    main(sys.argv[1], *(int(x) for x in sys.argv[2:4]))
