"""Cost of the parallel-bond law per bonded interaction per step, against YADE's
Law2_ScGeom6D_CohFrictPhys_CohesionMoment (incremental moments) on the same sheet.

Run:  scripts/yade -n -x benchmarks/bond_law_cost.py [side] [steps] [repeats] [scenes]
      (default: a 100 x 100 sheet = 10,000 spheres, 300 steps, 3 repeats, all three scenes;
      scenes: a comma-separated subset of ParallelBond,CohesionMoment,ParallelBond/ScGeom that
      includes CohesionMoment; OMP threads as given to YADE with -j)

Each scene is built once, in a YADE scene of its own (O.addScene), and the timed blocks of
`steps` steps alternate between the scenes, the order rotating from one repeat to the next:
the blocks of one repeat run seconds apart, so that a drift of the machine's speed (by up
to 2 x from one minute to the next on a shared virtual machine) cancels in their ratio.

Both scenes are the same square lattice of touching 1 mm spheres, bonded to their four
neighbours, with the same seeded random velocities; only the material, Ip2 and Law2 differ.
The figure compared is the InteractionLoop time per bonded interaction per step: geometry
(identical in both scenes: Ig2_Sphere_Sphere_ScGeom6D), Ip2 call and Law2. Because the
geometry cost is shared, the ratio of the laws alone is further from 1 than the printed ratio,
in the same direction.

A third scene runs the parallel bond with Ig2_Sphere_Sphere_ScGeom, the plainer geometry it
needs (it reads the normal, contact point and overlap only) and the one this package's engine
lists use; CohesionMoment cannot run on it. Its ratio to CohesionMoment is what a user pays
per bond for the whole stack of each law.
"""
import math
import random
import statistics
import sys
import time

from yade import O, utils
from yade.wrapper import (Bo1_Sphere_Aabb, CohFrictMat, ForceResetter, Ig2_Sphere_Sphere_ScGeom, Ig2_Sphere_Sphere_ScGeom6D,
                          InsertionSortCollider, InteractionLoop,
                          Ip2_CohFrictMat_CohFrictMat_CohFrictPhys,
                          Ip2_ParallelBondMat_ParallelBondMat_ParallelBondPhys,
                          Law2_ScGeom6D_CohFrictPhys_CohesionMoment,
                          Law2_ScGeom6D_ParallelBondPhys_ParallelBond, NewtonIntegrator)

from yade_geogrid.analysis import machine
from yade_geogrid.scene import materials

side = int(sys.argv[1]) if len(sys.argv) > 1 else 100
steps = int(sys.argv[2]) if len(sys.argv) > 2 else 300
repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 3
r = 1e-3
OWN_GEOMETRY = "ParallelBond/ScGeom"


def build(kind):
    """Build the sheet of `kind` in the current scene; returns its number of bonds."""
    if kind.startswith("ParallelBond"):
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
                 InteractionLoop([Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=1.01) if kind == OWN_GEOMETRY else
                                  Ig2_Sphere_Sphere_ScGeom6D(interactionDetectionFactor=1.01, updateRotations=False)],
                                 [ip2], [law]),
                 NewtonIntegrator(damping=0.0)]
    O.dt = 1e-7
    O.step()
    O.engines[1].boundDispatcher.functors[0].aabbEnlargeFactor = 1.0
    O.engines[2].geomDispatcher.functors[0].interactionDetectionFactor = 1.0
    n = sum(1 for i in O.interactions if i.isReal)
    return n


def timed_block(kind):
    """ns of InteractionLoop per bond and step over `steps` steps of the scene of `kind`."""
    O.switchToScene(scene_of[kind])
    loop = O.engines[2]
    O.timingEnabled = True
    t0, wall0 = loop.execTime, time.time()
    O.run(steps, True)
    ns = loop.execTime - t0
    O.timingEnabled = False
    return ns / (bonds[kind] * steps), time.time() - wall0


print(f"bond-law cost: {side}x{side} = {side * side} spheres, {steps} steps, {repeats} repeats, "
      f"{O.numThreads} OpenMP thread(s), on {machine.describe()}")

SCENES = ("ParallelBond", "CohesionMoment", OWN_GEOMETRY)
chosen = sys.argv[4].split(",") if len(sys.argv) > 4 else list(SCENES)
if "CohesionMoment" not in chosen or any(k not in SCENES for k in chosen):
    sys.exit(f"bond_law_cost.py: scenes {sys.argv[4]!r}: expected a comma-separated subset of {','.join(SCENES)} "
             "that includes CohesionMoment")
times = {k: [] for k in SCENES if k in chosen}
scene_of, bonds = {}, {}
for n, kind in enumerate(times):
    scene_of[kind] = O.addScene() if n else 0
    O.switchToScene(scene_of[kind])
    bonds[kind] = build(kind)
    O.run(20, True)  # warm-up
for rep in range(repeats):
    # Rotate which law runs first, so that a drift of the machine's speed does not favour one.
    order = list(times)[rep % len(times):] + list(times)[:rep % len(times)]
    for kind in order:
        per, wall = timed_block(kind)
        times[kind].append(per)
        print(f"  repeat {rep}: {kind:19s} {bonds[kind]} bonds, InteractionLoop {per:7.1f} ns per bond-step, wall {wall:.2f} s")
for kind in times:  # the sheets must still hold every bond, or the per-bond figures are off
    O.switchToScene(scene_of[kind])
    left = sum(1 for i in O.interactions if i.isReal)
    if left != bonds[kind]:
        sys.exit(f"bond_law_cost.py: {kind}: {left} interactions left of {bonds[kind]} bonds: expected all intact")
for stat, f in (("best", min), ("median", statistics.median)):
    coh = f(times["CohesionMoment"])
    if "ParallelBond" in times:
        pb = f(times["ParallelBond"])
        print(f"{stat:6s} of {repeats}: ParallelBond {pb:7.1f} ns, CohesionMoment {coh:7.1f} ns per bonded interaction "
              f"per step; ratio {pb / coh:.3f}  (target <= 1.0)")
    if OWN_GEOMETRY in times:
        own = f(times[OWN_GEOMETRY])
        print(f"{stat:6s} of {repeats}: ParallelBond on ScGeom {own:7.1f} ns; ratio to CohesionMoment on ScGeom6D "
              f"({coh:7.1f} ns) {own / coh:.3f}")
# Each repeat's blocks run back to back, so their ratio shares the machine's state of the moment.
for k in [k for k in times if k != "CohesionMoment"]:
    paired = sorted(p / c for p, c in zip(times[k], times["CohesionMoment"]))
    print(f"paired ratios {k} / CohesionMoment (per repeat): median {statistics.median(paired):.3f}, "
          f"quartiles {paired[len(paired) // 4]:.3f} - {paired[(3 * len(paired)) // 4]:.3f}")
