"""What YADE's MPI module (yade.mpy) carries of this package's physics, on small scenes: grains
falling on a floor (Table 3's linear contact of ParallelBondMat, damping 0.3, gravity), cut
into slabs along x, one per worker rank (rank 0, mpy's master, keeps the floor).
  mpiexec -n N yade -n -x benchmarks/mpi_probe.py CASE STEPS        (N - 1 subdomains)
  yade -n -x benchmarks/mpi_probe.py CASE STEPS W                   (the same scene, serial)
with the YADE of `scripts/bootstrap --mpi`; benchmarks/mpi_probe.sh runs every case both ways.
CASE: spheres | clumps (two-sphere clumps, each wholly in one subdomain) | split_clumps (a
clump's second member in the next subdomain) | bonds (spheres, and a row of parallel-bonded
spheres across every subdomain, both ends held, sagging under its weight) | servo (spheres
under a plate held at 2 kPa by NormalStressServo, the plate on the master: under mpy with
the servo's parallelMode, its force and stiffness summed over the ranks, and
mpy.MASTER_UPDATE_STATES so that the plate's motion reaches the workers) | recorders (spheres,
with a FabricTensorRecorder and a PolarHistogramRecorder every STEPS / 4 steps, under mpy in
parallelMode: each contact counted on one rank, the ranks' contacts gathered, the master
writing; their files go to PROBE_OUT, default a temporary folder; the lattice is 1.98 radii
apart, so that its neighbours touch, across the subdomains' boundaries too, from the start).
PROBE_OWN_COLLIDER=1 keeps the package's VerletInsertionSortCollider; PROBE_MERGE=1 merges
the subdomains into the master at the end (mpirun(withMerge=True)).
Prints RESULT (bodies, real interactions, the floor's force, the grains' mean height; for
servo also the plate's height and measured stress; for recorders their last figures and the
rows written) and, for bonds, ROW (the bonded spheres' heights)."""
import json, os, sys, tempfile
from yade import O, utils, Vector3
from yade.wrapper import *
from yade_geogrid.scene import bonds, materials

case = sys.argv[1] if len(sys.argv) > 1 else "spheres"
steps = int(sys.argv[2]) if len(sys.argv) > 2 else 500
rank = os.getenv("OMPI_COMM_WORLD_RANK")
size = int(os.getenv("OMPI_COMM_WORLD_SIZE", "1"))
rank = None if rank is None else int(rank)
workers = max(1, size - 1) if rank is not None else int(sys.argv[3]) if len(sys.argv) > 3 else 1

mat = O.materials.append(materials.make_material(materials.SUBBALLAST.replace(kn_N_m=1e5, ks_N_m=5e4), label="grains"))
r = 0.01
ids = []
nx, ny, nz = 6 * workers, 6, 6
sp = 1.98 if case == "recorders" else 2.2   # recorders: a lattice whose neighbours touch from the start
for i in range(nx):
    for j in range(ny):
        for k in range(nz):
            c = Vector3(i * sp * r, j * sp * r, r + k * sp * r + (0 if case == "recorders" else 0.001 * ((i * 7 + j * 3 + k) % 5)))
            if case in ("clumps", "split_clumps"):
                cid, mids = O.bodies.appendClumped([utils.sphere(c, r, material=mat),
                                                    utils.sphere(c + Vector3(0.6 * r, 0, 0), 0.7 * r, material=mat)])
                ids.append((cid, mids, i))
            else:
                ids.append((O.bodies.append(utils.sphere(c, r, material=mat)), [], i))
floor = O.bodies.append(utils.box((nx * 1.1 * r, ny * 1.1 * r, -0.005), (nx * 2 * r, ny * 2 * r, 0.005), fixed=True, material=mat))
O.engines = bonds.engines(damping=0.3, gravity=(0, 0, -9.81))
# yade.mpy drives YADE's InsertionSortCollider and NewtonIntegrator by their class names: put
# them in place of the package's
if os.getenv("PROBE_OWN_COLLIDER", "0") != "1":
    O.engines = [InsertionSortCollider([Bo1_Sphere_Aabb(label="bo1s"), Bo1_Box_Aabb()], label="collider", verletDist=0.2 * r)
                 if e.__class__.__name__ == "VerletInsertionSortCollider" else e for e in O.engines]
bonds.replace_integrator("NewtonIntegrator")
ROW = []
if case == "bonds":   # a bonded row of spheres spanning the subdomains, both ends held, sagging under its weight
    gmat = O.materials.append(materials.make_material(materials.GEOGRID, label="grid"))
    row = [O.bodies.append(utils.sphere((k * 1.8 * r, ny * 1.1 * r, 0.2), r, material=gmat)) for k in range(nx)]
    for k in (0, nx - 1):
        O.bodies[row[k]].state.blockedDOFs = "xyzXYZ"
    bonds.bond_all(gap_factor=1.05)
    ids += [(row[k], [], k) for k in range(nx)]
ROW = row if case == "bonds" else []
servo = None
if case == "servo":   # a plate 1 mm above the highest grain, pushed down to 2 kPa
    top = max(O.bodies[b].state.pos[2] for (b, m, i) in ids) + r
    lx, ly = nx * 2.2 * r, ny * 2.2 * r
    plate = O.bodies.append(utils.box((lx / 2 - 1.1 * r, ly / 2 - 1.1 * r, top + 0.001 + 0.005), (lx / 2, ly / 2, 0.005),
                                      fixed=False, material=mat))
    O.bodies[plate].state.blockedDOFs = "xyzXYZ"
    servo = NormalStressServo(ids=[plate], targetStress=2e3, area=lx * ly, maxVelocity=0.05, label="servo",
                              parallelMode=rank is not None)
    k = O.engines.index(bonds.engines_of("NewtonIntegrator")[0])
    O.engines = O.engines[:k] + [servo] + O.engines[k:]
recorders = []
if case == "recorders":
    out = os.getenv("PROBE_OUT") or tempfile.mkdtemp(prefix="mpi_probe_")
    par = rank is not None
    recorders = [FabricTensorRecorder(file=os.path.join(out, "fabric.csv"), iterPeriod=max(1, steps // 4), parallelMode=par,
                                      label="fabric"),
                 PolarHistogramRecorder(file=os.path.join(out, "polar.csv"), iterPeriod=max(1, steps // 4), parallelMode=par,
                                        label="polar")]
    O.engines = O.engines + recorders
O.dt = 0.2 * utils.PWaveTimeStep()


def extra_result():
    out = {}
    if servo:
        out.update(plate_z=O.bodies[servo.ids[0]].state.pos[2], stress=servo.measuredStress, stiffness=servo.contactStiffness)
    if recorders and (rank is None or rank == 0):
        fab, pol = recorders
        rows = {}
        for r in recorders:
            with open(r.file) as fh:
                rows[os.path.basename(r.file)] = [ln.strip().split(",") for ln in fh][1:]
        out.update(fabric=[[fab.fabric[i, j] for j in range(3)] for i in range(3)], fabric_contacts=fab.nContacts,
                   polar_counts=list(pol.counts), polar_contacts=pol.nContacts, anisotropy=pol.anisotropy,
                   principal_direction=pol.principalDirection, force_anisotropy=pol.forceAnisotropy,
                   mean_normal_force=list(pol.meanNormalForce), rows=rows)
    return out


if rank is not None:
    per = nx // workers
    for (b, mids, i) in ids:
        sd = 1 + min(workers - 1, i // per)
        O.bodies[b].subdomain = sd
        for k, m in enumerate(mids):   # split_clumps: a clump's second member in the next subdomain
            O.bodies[m].subdomain = (1 + sd % workers) if (case == "split_clumps" and k == 1) else sd
    from yade import mpy as mp
    mp.ACCUMULATE_FORCES = True
    mp.VERBOSE_OUTPUT = False
    mp.MASTER_UPDATE_STATES = servo is not None or os.getenv("PROBE_MASTER_STATES", "0") == "1"   # the master's plate, moved by the servo, sent to the workers
    merge = os.getenv("PROBE_MERGE", "0") == "1"
    mp.mpirun(steps, withMerge=merge)
    if merge:
        if mp.rank == 0:
            zs = [O.bodies[b].state.pos[2] for (b, m, i) in ids]
            print("RESULT", json.dumps(dict(case=case, ranks=size, merged=True, iter=O.iter, bodies=len(O.bodies),
                                            real=sum(1 for x in O.interactions if x.isReal),
                                            floor_fz=O.forces.f(floor)[2], mean_z=sum(zs) / len(zs))), flush=True)
    else:   # each subdomain's own bodies and interactions, summed over the ranks
        mine = [b for (b, m, i) in ids if O.bodies[b] is not None and O.bodies[b].subdomain == mp.rank]
        zsum = sum(O.bodies[b].state.pos[2] for b in mine)
        real = sum(1 for x in O.interactions if x.isReal and (O.bodies[x.id1].subdomain == mp.rank or O.bodies[x.id2].subdomain == mp.rank)
                   and min(O.bodies[x.id1].subdomain, O.bodies[x.id2].subdomain) in (0, mp.rank))
        n = mp.comm.allreduce(len(mine)); z = mp.comm.allreduce(zsum); nr = mp.comm.allreduce(real)
        rz = mp.comm.allgather({b: O.bodies[b].state.pos[2] for b in ROW if O.bodies[b] is not None and O.bodies[b].subdomain == mp.rank})
        rz = {k: v for d in rz for k, v in d.items()}
        if mp.rank == 0 and ROW:
            print("ROW", json.dumps([round(rz[b], 9) for b in ROW]), flush=True)
        if mp.rank == 0:
            print("RESULT", json.dumps(dict(case=case, ranks=size, merged=False, iter=O.iter, grains=n, real=nr,
                                            floor_fz=O.forces.f(floor)[2], mean_z=z / max(n, 1), **extra_result())), flush=True)
    mp.MPI.Finalize()
else:
    O.run(steps, True)
    if ROW:
        print("ROW", json.dumps([round(O.bodies[b].state.pos[2], 9) for b in ROW]), flush=True)
    zs = sorted((O.bodies[b].state.pos[2] for (b, m, i) in ids))
    print("RESULT", json.dumps(dict(case=case, ranks=1, iter=O.iter, bodies=len(O.bodies),
                                    real=sum(1 for x in O.interactions if x.isReal),
                                    floor_fz=O.forces.f(floor, True)[2], mean_z=sum(zs) / len(zs), **extra_result())),
          flush=True)
os._exit(0)
