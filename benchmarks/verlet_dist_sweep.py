"""The collider's verletDist on a saved shear-test scene: blocks of steps at each setting,
interleaved (order reversed every round), with the collider runs per step and the
interactions in the container. Wall-clock; compare within one invocation only.

Run:  scripts/yade -j1 -n -x benchmarks/verlet_dist_sweep.py SCENE.yade.gz VALUES STEPS ROUNDS
      VALUES: comma-separated verletDist settings (negative: a fraction of the smallest
      radius, as InsertionSortCollider reads them), e.g. -0.5,-0.25,-0.1
"""
import os
import sys
from statistics import median

from yade import O

from yade_geogrid.procedures import shearbox as sb
from yade_geogrid.scene import bonds
sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))   # under `yade -x`, __file__ is yade's own
from timing import timed_steps  # noqa: E402


def main(path, values, steps, rounds):
    sb.load_scene(path)
    col = bonds.labelled("collider")
    print(f"{col.__class__.__name__}: verletDist {col.verletDist:g}, targetInterv {col.targetInterv}, dt {O.dt:.3g} s",
          flush=True)
    O.run(50, True)
    res = {v: [] for v in values}
    for k in range(rounds):
        for v in (values if k % 2 == 0 else values[::-1]):
            col.verletDist = v
            O.run(20, True)   # the sweep lengths adapt to the setting
            n0 = col.numAction
            res[v].append((timed_steps(steps) / steps, col.numAction - n0))
            print(f"  verletDist {v:g}: {res[v][-1][0]:.5f} s/step, {res[v][-1][1]} collider runs, "
                  f"{len(O.interactions)} interactions", flush=True)
    for v in values:
        print(f"verletDist {v:g}: median {median(s for s, _ in res[v]):.5f} s/step, "
              f"{sum(n for _, n in res[v]) / (steps * rounds):.3f} collider runs per step")


if __name__ == "__main__":
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    main(sys.argv[1], [float(v) for v in sys.argv[2].split(",")], int(sys.argv[3]), int(sys.argv[4]))
    sys.stdout.flush()
    os._exit(0)
