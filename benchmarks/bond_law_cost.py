"""Cost of the parallel-bond law per bonded interaction per step, against YADE's
Law2_ScGeom6D_CohFrictPhys_CohesionMoment (incremental moments) on the same sheet.

Run:  scripts/yade -n -x benchmarks/bond_law_cost.py [side] [steps] [repeats]
      (default: a 100 x 100 sheet = 10,000 spheres, 300 steps, 3 repeats; OMP threads as
      given to YADE with -j)

Both scenes are the same square lattice of touching 1 mm spheres, bonded to their four
neighbours, with the same seeded random velocities; only the material, Ip2 and Law2 differ.
The figure compared is the InteractionLoop time per bonded interaction per step: geometry
(identical in both scenes), Ip2 call and Law2, i.e. what a user pays per bond. Because the
geometry cost is shared, the ratio of the laws alone is further from 1 than the printed ratio,
in the same direction.
"""
import math
import random
import sys
import time

from yade import O, utils
from yade.wrapper import (Bo1_Sphere_Aabb, CohFrictMat, ForceResetter, Ig2_Sphere_Sphere_ScGeom6D,
                          InsertionSortCollider, InteractionLoop,
                          Ip2_CohFrictMat_CohFrictMat_CohFrictPhys,
                          Ip2_ParallelBondMat_ParallelBondMat_ParallelBondPhys,
                          Law2_ScGeom6D_CohFrictPhys_CohesionMoment,
                          Law2_ScGeom6D_ParallelBondPhys_ParallelBond, NewtonIntegrator)

from yade_geogrid import materials

side = int(sys.argv[1]) if len(sys.argv) > 1 else 100
steps = int(sys.argv[2]) if len(sys.argv) > 2 else 300
repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 3
r = 1e-3


def build(kind):
    O.reset()
    if kind == "ParallelBond":
        mat = materials.make_material(materials.GEOGRID)
        ip2 = Ip2_ParallelBondMat_ParallelBondMat_ParallelBondPhys(setBondsNow=True)
        law = Law2_ScGeom6D_ParallelBondPhys_ParallelBond()
    else:
        mat = CohFrictMat(density=972, young=5.91e6 / (2 * r), poisson=1.0, frictionAngle=math.atan(0.47),
                          isCohesive=True, momentRotationLaw=True, normalCohesion=1e20,
                          shearCohesion=1e20)
        ip2 = Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=True)
        law = Law2_ScGeom6D_CohFrictPhys_CohesionMoment(useIncrementalForm=True)
    mid = O.materials.append(mat)
    O.bodies.append([utils.sphere((2 * r * i, 2 * r * j, 0), r, material=mid)
                     for i in range(side) for j in range(side)])
    rng = random.Random(1)
    for b in O.bodies:
        b.state.vel = tuple(rng.uniform(-1e-3, 1e-3) for _ in range(3))
        b.state.angVel = tuple(rng.uniform(-1, 1) for _ in range(3))
    O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=1.01)]),
                 InteractionLoop([Ig2_Sphere_Sphere_ScGeom6D(interactionDetectionFactor=1.01, updateRotations=False)], [ip2], [law]),
                 NewtonIntegrator(damping=0.0)]
    O.dt = 1e-7
    O.step()
    O.engines[1].boundDispatcher.functors[0].aabbEnlargeFactor = 1.0
    O.engines[2].geomDispatcher.functors[0].interactionDetectionFactor = 1.0
    n = sum(1 for i in O.interactions if i.isReal)
    return n


def measure(kind):
    n = build(kind)
    O.run(20, True)  # warm-up
    O.timingEnabled = True
    loop = O.engines[2]
    t0, wall0 = loop.execTime, time.time()
    O.run(steps, True)
    ns = loop.execTime - t0
    O.timingEnabled = False
    return n, ns / (n * steps), time.time() - wall0


print(f"bond-law cost: {side}x{side} = {side * side} spheres, {steps} steps, {repeats} repeats, "
      f"{O.numThreads} OpenMP thread(s)")
import statistics

times = {"ParallelBond": [], "CohesionMoment": []}
for rep in range(repeats):
    # Alternate which law runs first, so that a drift of the machine's speed does not favour one.
    for kind in (list(times) if rep % 2 == 0 else list(times)[::-1]):
        n, per, wall = measure(kind)
        times[kind].append(per)
        print(f"  repeat {rep}: {kind:15s} {n} bonds, InteractionLoop {per:7.1f} ns per bond-step, wall {wall:.2f} s")
for stat, f in (("best", min), ("median", statistics.median)):
    pb, coh = f(times["ParallelBond"]), f(times["CohesionMoment"])
    print(f"{stat:6s} of {repeats}: ParallelBond {pb:7.1f} ns, CohesionMoment {coh:7.1f} ns per bonded interaction "
          f"per step; ratio {pb / coh:.3f}  (target <= 1.0)")
# Each repeat's two runs are back to back, so their ratio shares the machine's state of the moment.
paired = sorted(p / c for p, c in zip(times["ParallelBond"], times["CohesionMoment"]))
print(f"paired ratios (per repeat): median {statistics.median(paired):.3f}, "
      f"quartiles {paired[len(paired) // 4]:.3f} - {paired[(3 * len(paired)) // 4]:.3f}")
