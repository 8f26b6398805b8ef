"""What the time stepper costs in a step: a saved shear-box scene run with YADE's
GlobalStiffnessTimeStepper and with the package's ClumpStiffnessTimeStepper in turn (the
same safety factor and update interval as the scene's), ROUNDS rounds of STEPS steps each,
alternating, with O.timingEnabled: the stepper's own time per step and its share of the
step, per round and the median.

  scripts/yade -j1 -n -x benchmarks/stepper_cost.py SCENE [STEPS] [ROUNDS]   (default 500, 3)
"""
import statistics
import sys

from yade import O
from yade.wrapper import ClumpStiffnessTimeStepper, GlobalStiffnessTimeStepper

from yade_geogrid.procedures import shearbox as sb
from yade_geogrid.scene import bonds

if len(sys.argv) < 2:
    sys.exit(__doc__)
scene = sys.argv[1]
steps = int(sys.argv[2]) if len(sys.argv) > 2 else 500
rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 3
sb.load_scene(scene)
old = bonds.labelled("timestepper")
settings = dict(timestepSafetyCoefficient=old.timestepSafetyCoefficient, timeStepUpdateInterval=old.timeStepUpdateInterval,
                label="timestepper")
k = list(O.engines).index(old)
O.timingEnabled = True
figures = {"GlobalStiffnessTimeStepper": [], "ClumpStiffnessTimeStepper": []}
for r in range(rounds):
    for cls in (GlobalStiffnessTimeStepper, ClumpStiffnessTimeStepper):
        eng = list(O.engines)
        eng[k] = cls(**settings)
        O.engines = eng
        O.run(50, True)     # its first update
        for e in O.engines:
            e.execTime = 0
        O.run(steps, True)
        total = sum(e.execTime for e in O.engines)
        mine = O.engines[k].execTime
        figures[cls.__name__].append((mine / steps * 1e-9, mine / total))
        print(f"round {r + 1} {cls.__name__}: {mine / steps * 1e-3:.2f} us per step, {100 * mine / total:.2f} % of the step, "
              f"dt {O.dt:.4g} s", flush=True)
for name, v in figures.items():
    print(f"median {name}: {statistics.median(a for a, _ in v) * 1e6:.2f} us per step, "
          f"{100 * statistics.median(b for _, b in v):.2f} % of the step")
