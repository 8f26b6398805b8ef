"""Time per step and memory per rank of the quick shear test under YADE's MPI (yade.mpy),
against the same scene run serially: a consolidated quick sample, sheared as the campaign
shears it (the servo with parallelMode under mpy), YADE's InsertionSortCollider in place of
the package's (mpy drives YADE's collider by its class name), no recorder.

  mpiexec -n N yade -n -x benchmarks/mpi_quick.py SCENE WARMUP STEPS     (N - 1 subdomains)
  yade -n -x benchmarks/mpi_quick.py SCENE WARMUP STEPS                  (serially)

with the YADE of `scripts/bootstrap --mpi` (GEOGRID_BUILD=build-mpi). The clumps are cut into
slabs along x with equal numbers of clumps, each clump whole in one subdomain (its members
with it); the walls, the moving half's boxes and the plate stay on the master (rank 0).
WARMUP steps first (for mpy: the scene's split and first exchange), then STEPS timed.
Prints RESULT: ranks, seconds per step, resident memory of every rank [MB], the plate's
height and stress and the number of contacts at the end."""
import json
import os
import sys
import time

from yade import O

here = os.path.dirname(os.path.abspath(sys.argv[0]))   # under `yade -x`, __file__ is yade's own
sys.path.insert(0, here)
import throughput_case as tc  # noqa: E402
from yade_geogrid.procedures import shearbox as sb, shearing, subballast  # noqa: E402
from yade_geogrid.scene import bonds  # noqa: E402
from yade_geogrid.runs.estimate import rss_bytes  # noqa: E402


def rss_mb():
    return rss_bytes() / 2 ** 20


def main(scene, warmup, steps):
    rank = os.getenv("OMPI_COMM_WORLD_RANK")
    size = int(os.getenv("OMPI_COMM_WORLD_SIZE", "1"))
    if warmup < 0 or steps < 1:
        sys.exit(f"WARMUP {warmup} / STEPS {steps} are invalid: expected WARMUP >= 0 and STEPS >= 1")
    box = sb.load_scene(scene)
    servo = sb.find_servo()
    preset = subballast.preset("quick")
    v = shearing.quasi_static_velocity(preset.params.density_kg_m3, servo.targetStress, preset.shear_inertial_number)
    shearing.shear_engines(servo, v, damping=0.0)
    sb.set_shear_velocity(box, v)
    tc.replace_collider("InsertionSortCollider")   # mpy finds the collider and the integrator by their
    tc.yade_verlet_dist()                          # exact class names: YADE's own
    bonds.replace_integrator("NewtonIntegrator")
    if rank is None:
        O.run(warmup, True)
        t = time.time()
        O.run(steps, True)
        per = (time.time() - t) / steps
        real = sum(1 for i in O.interactions if i.isReal)
        print("RESULT " + json.dumps(dict(ranks=1, s_per_step=per, rss_mb=[rss_mb()], plate_z=O.bodies[servo.ids[0]].state.pos[2],
                                          stress=servo.measuredStress, real=real, iter=O.iter)), flush=True)
        return
    servo.parallelMode = True
    for e in bonds.engines_of("GlobalStiffnessTimeStepper"):   # YADE's or the package's ClumpStiffnessTimeStepper
        e.parallelMode = True
    workers = size - 1
    clumps = sorted((b for b in O.bodies if b.isClump), key=lambda b: b.state.pos[0])
    per = (len(clumps) + workers - 1) // workers
    for k, c in enumerate(clumps):
        sd = 1 + min(workers - 1, k // per)
        c.subdomain = sd
        for m in c.shape.members.keys():
            O.bodies[m].subdomain = sd
    from yade import mpy as mp
    mp.ACCUMULATE_FORCES = True
    mp.VERBOSE_OUTPUT = False
    mp.MASTER_UPDATE_STATES = True   # the master's plate and moving boxes reach the workers
    mp.mpirun(max(warmup, 1), withMerge=False)
    mp.comm.barrier()
    t = time.time()
    mp.mpirun(steps, withMerge=False)
    mp.comm.barrier()
    per_step = (time.time() - t) / steps
    mine = sum(1 for i in O.interactions if i.isReal and (O.bodies[i.id1].subdomain == mp.rank or O.bodies[i.id2].subdomain == mp.rank)
               and min(O.bodies[i.id1].subdomain, O.bodies[i.id2].subdomain) in (0, mp.rank))
    real = mp.comm.allreduce(mine if mp.rank > 0 else 0)
    mem = mp.comm.gather(rss_mb())
    if mp.rank == 0:
        print("RESULT " + json.dumps(dict(ranks=size, s_per_step=per_step, rss_mb=mem, plate_z=O.bodies[servo.ids[0]].state.pos[2],
                                          stress=servo.measuredStress, real=real, iter=O.iter)), flush=True)
    mp.MPI.Finalize()


if __name__ == "__main__":
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    main(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]))
    sys.stdout.flush()
    os._exit(0)
