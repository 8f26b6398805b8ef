"""One case of benchmarks/throughput.py, in a process of its own (so that its memory is its
own): builds the scene, steps it `warmup` steps, then times `blocks` blocks of `steps` steps
with O.timingEnabled, and prints one line "RESULT {json}" with the sphere count, the time
per step of the fastest block, sphere-steps per second, each engine's share of the time, the
resident memory added by the scene and the modules its script imports, per sphere, and
YADE's time step.

Run by the harness:  scripts/yade -jT -n -x benchmarks/throughput_case.py CASE JSON_ARGS
CASE: yade-clump-triax | yade-dem2020-drum | consolidate | shear-quick | hexa (see throughput.py)
"""
import json
import math
import os
import sys
import tempfile
import time
import types

from yade import O, utils

from yade_geogrid.runs.estimate import rss_bytes
from yade_geogrid.scene import bonds
from yade_geogrid.analysis.run_folder import RunFolder


def run_yade_example(path, stop_before=None, argv=()):
    """Execute one of YADE's example scripts unchanged in yade's own namespace (the globals of
    `yade -x`), up to the first line starting with `stop_before` (its run loop) when given;
    the GUI calls of the script (yade.qt) are replaced by no-ops, as this YADE is built
    without a GUI."""
    import yade
    if not os.path.exists(path):
        raise FileNotFoundError(f"{path} not found: expected the YADE source tree the plugin was built against to hold its examples")
    qt = types.ModuleType("yade.qt")
    qt.Controller = qt.View = qt.Renderer = lambda *a, **k: types.SimpleNamespace()
    sys.modules["yade.qt"], yade.qt = qt, qt
    with open(path) as fh:
        lines = fh.read().splitlines()
    if stop_before is not None:
        cut = [k for k, line in enumerate(lines) if line.startswith(stop_before)]
        if not cut:
            raise RuntimeError(f"{path}: no line starts with {stop_before!r}: the example changed, update the harness")
        lines = lines[:cut[0]]
    sys.argv = [path, *argv]
    g = sys.modules["__main__"].__dict__
    g.setdefault("opts", types.SimpleNamespace(nogui=True))
    exec(compile("\n".join(lines) + "\n", path, "exec"), g)


def drum_inputs(where, radius_m=0.075, length_m=0.05, segments=64, r_m=1.5e-3):
    """Input files of DEM2020's Case 2 (rotating drum, axis y through the origin) in
    where/inputData, generated here: the benchmark's own files are downloaded by the script
    from the benchmark's web site, which this machine cannot reach. A closed cylinder of
    facets, and spheres of radius r_m (M1 for x < 0, M2 for x >= 0) on a cubic lattice
    filling the lower half, overlapping by 1e-4 r_m (Hertz forces of the order of the weight
    of a few layers): a bed in contact from the first step, as the benchmark's settled one."""
    d = os.path.join(where, "inputData")
    os.makedirs(d, exist_ok=True)
    h = length_m / 2
    with open(os.path.join(d, "Case2_Drum_Walls.txt"), "w") as fh:
        for k in range(segments):
            a0, a1 = 2 * math.pi * k / segments, 2 * math.pi * (k + 1) / segments
            p0 = (radius_m * math.cos(a0), radius_m * math.sin(a0))
            p1 = (radius_m * math.cos(a1), radius_m * math.sin(a1))
            tri = [((p0[0], -h, p0[1]), (p1[0], -h, p1[1]), (p1[0], h, p1[1])),
                   ((p0[0], -h, p0[1]), (p1[0], h, p1[1]), (p0[0], h, p0[1])),
                   ((0, -h, 0), (p0[0], -h, p0[1]), (p1[0], -h, p1[1])),
                   ((0, h, 0), (p1[0], h, p1[1]), (p0[0], h, p0[1]))]
            for t in tri:
                fh.write(" ".join(f"{c:.9g}" for v in t for c in v) + "\n")
    a = 2 * r_m - 1e-4 * r_m
    n = int(radius_m / a)
    with open(os.path.join(d, "Case2_Drum_PartCoordinates_M1.txt"), "w") as f1, \
            open(os.path.join(d, "Case2_Drum_PartCoordinates_M2.txt"), "w") as f2:
        for i in range(-n, n + 1):
            for j in range(-n, n + 1):
                for k in range(-n, 0):
                    x, y, z = i * a, j * a, k * a
                    if abs(y) > h - 1.5 * r_m or math.hypot(x, z) > radius_m - 1.5 * r_m:
                        continue
                    (f1 if x < 0 else f2).write(f"{x:.9g} {y:.9g} {z:.9g} {r_m:.9g}\n")


def replace_collider(name):
    """Replace the scene's collider by the YADE collider class `name` ("InsertionSortCollider",
    or this package's "VerletInsertionSortCollider", as a user puts it into a scene of their
    own) with the same bound functors and stride settings (verletDist, targetInterv, ...),
    keeping its label."""
    import yade.wrapper
    eng = list(O.engines)
    k = [i for i, e in enumerate(eng) if isinstance(e, yade.wrapper.Collider)][0]
    old = eng[k]
    eng[k] = getattr(yade.wrapper, name)(list(old.boundDispatcher.functors), label=old.label, verletDist=old.verletDist,
                                         targetInterv=old.targetInterv, minSweepDistFactor=old.minSweepDistFactor,
                                         updatingDispFactor=old.updatingDispFactor)
    O.engines = eng


def yade_verlet_dist():
    """Set the scene's InsertionSortCollider (YADE's) to YADE's own default verletDist. The
    package's shear stage sets a smaller one for its own collider, whose kept pairs it thins;
    with YADE's collider, whose box-overlapping pairs stay, it would only make it run more
    often."""
    import yade.wrapper
    [e for e in O.engines if type(e) is yade.wrapper.InsertionSortCollider][0].verletDist = \
        yade.wrapper.InsertionSortCollider().verletDist


def dump_state(path):
    """The scene's state for a comparison of two runs (benchmarks/collider_examples.py), as
    an .npz: every body's id, position and velocity; every real interaction's ids, normal
    and shear force."""
    import numpy as np
    ids = [b.id for b in O.bodies if b is not None]
    pos = [tuple(O.bodies[i].state.pos) for i in ids]
    vel = [tuple(O.bodies[i].state.vel) for i in ids]
    inter = sorted((min(i.id1, i.id2), max(i.id1, i.id2), tuple(i.phys.normalForce), tuple(i.phys.shearForce))
                   for i in O.interactions if i.isReal)
    radii = [O.bodies[i].shape.radius for i in ids if O.bodies[i].shape.__class__.__name__ == "Sphere"]
    np.savez(path, ids=np.array(ids), pos=np.array(pos), vel=np.array(vel),
             pairs=np.array([(a, b) for a, b, _, _ in inter], dtype=np.int64).reshape(-1, 2),
             fn=np.array([f for _, _, f, _ in inter]).reshape(-1, 3), fs=np.array([f for _, _, _, f in inter]).reshape(-1, 3),
             r_min=min(radii), iter=O.iter)


def interaction_kinds():
    """Counts of the scene's interactions by kind: parallel bonds (intact), real contacts
    grain-grain, grain-grid, grid-grid (unbonded), with a wall (box) and other, and the
    potential ones (in the container, not real: boxes overlap, no contact)."""
    from yade_geogrid.scene import masks

    def kind(b):
        if b.shape.__class__.__name__ == "Box":
            return "wall"
        return "grid" if b.groupMask & masks.GRID_MASK else "grain"
    n = dict(bond=0, grain_grain=0, grain_grid=0, grid_grid=0, wall=0, potential=0)
    for i in O.interactions.all(False):   # (iterating O.interactions gives the real ones only)
        if not i.isReal:
            n["potential"] += 1
        elif getattr(i.phys, "pbState", 0) == 3:
            n["bond"] += 1
        else:
            k = sorted((kind(O.bodies[i.id1]), kind(O.bodies[i.id2])))
            n["wall" if "wall" in k else "_".join(k)] += 1
    n["total"] = len(O.interactions)
    return n


class PerfProfile:
    """Samples this process with `perf record` (cpu-clock, ~1 kHz, every thread) from start()
    to stop(); stop() returns the functions taking at least `limit` percent of the samples,
    as [(percent, symbol)], or None when perf is not available."""

    def __init__(self, limit=0.3):
        self.limit, self.proc = limit, None

    def start(self):
        import shutil
        import subprocess
        if not shutil.which("perf"):
            return
        self.path = os.path.join(tempfile.mkdtemp(prefix="perf_"), "perf.data")
        self.proc = subprocess.Popen(["perf", "record", "-F", "997", "-p", str(os.getpid()), "-o", self.path],
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(1.0)   # perf attaches before the first timed step

    def stop(self):
        import signal
        import subprocess
        if self.proc is None:
            return None
        self.proc.send_signal(signal.SIGINT)
        self.proc.wait()
        rep = subprocess.run(["perf", "report", "-i", self.path, "--stdio", "--no-children", "--sort", "sym",
                              "--percent-limit", str(self.limit)], capture_output=True, text=True).stdout
        out = []
        for line in rep.splitlines():
            parts = line.split(None, 2)
            if len(parts) == 3 and parts[0].endswith("%") and parts[1].startswith("["):
                out.append((float(parts[0][:-1]), parts[2].strip()))
        return out


def yade_stack():
    """Replace the scene's parallel-bond law stack by YADE's built-in linear one
    (InsertionSortCollider, FrictMat, Ig2_*_ScGeom, Ip2_FrictMat_FrictMat_FrictPhys,
    Law2_ScGeom_FrictPhys_CundallStrack), with
    the same density and friction and the same contact stiffnesses: the linear model's, the
    two bodies' kn (ks) in series, given for every pair of materials through Ip2's kn and ks
    MatchMakers (Ip2's own rule, 2 E1 R1 E2 R2 / (E1 R1 + E2 R2), grows with the radii, which
    would give the polydisperse sample another time step and other contacts). Young's
    modulus E = kn / (2 r_mean) and poisson = ks / kn are set for completeness only. The
    collider is YADE's, at YADE's default verletDist, with the scene's other stride settings.
    Every other engine is kept. Interactions are rebuilt from the positions."""
    from yade.wrapper import (FrictMat, Ig2_Box_Sphere_ScGeom, Ig2_Sphere_Sphere_ScGeom, InteractionLoop,
                              Ip2_FrictMat_FrictMat_FrictPhys, Law2_ScGeom_FrictPhys_CundallStrack, MatchMaker)
    radii = [b.shape.radius for b in O.bodies if b.shape.__class__.__name__ == "Sphere"]
    r_mean = sum(radii) / len(radii)
    new, stiffness = {}, {}   # old material id -> new FrictMat; new id -> (kn, ks) of the old
    for b in O.bodies:
        m = b.material
        if m is None:   # a clump's own body: its members carry the material
            continue
        if m.id < 0:
            raise RuntimeError(f"body {b.id}: its material is not in O.materials; the conversion keys materials by id")
        if m.id not in new:
            mat = FrictMat(density=m.density, frictionAngle=m.frictionAngle, young=m.kn / (2 * r_mean),
                           poisson=m.ks / m.kn if m.kn > 0 else 0.5, label=m.label)
            O.materials.append(mat)
            new[m.id], stiffness[mat.id] = mat, (m.kn, m.ks)
        b.material = new[m.id]

    def series(a, b):   # as the linear model (pb::seriesStiffness): 0 when either is 0
        return a * b / (a + b) if a > 0 and b > 0 else 0.0

    ids = sorted(stiffness)
    pairs = [(i, j) for k, i in enumerate(ids) for j in ids[k:]]
    kn = MatchMaker(matches=[(i, j, series(stiffness[i][0], stiffness[j][0])) for i, j in pairs], algo="val", val=0)
    ks = MatchMaker(matches=[(i, j, series(stiffness[i][1], stiffness[j][1])) for i, j in pairs], algo="val", val=0)
    k = [i for i, e in enumerate(O.engines) if isinstance(e, InteractionLoop)][0]
    eng = list(O.engines)
    eng[k] = InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys(kn=kn, ks=ks)],
                             [Law2_ScGeom_FrictPhys_CundallStrack()])
    O.engines = eng
    replace_collider("InsertionSortCollider")
    yade_verlet_dist()
    bonds.replace_integrator("NewtonIntegrator")


def carry_shear_forces(shear):
    """Make the contacts of `shear` ((id1, id2) -> shear force on body 2 [N], as the package's
    law and YADE's linear one both define it) with the scene's present stack and give each its
    shear force: YADE's stack then goes on from the sheared sample's state. Made from the
    positions alone, its contacts would start without the tangential forces that carry the
    sample's shear stress, and the sample, relieved of them, would lose more than half of its
    contacts within 300 steps: on the quick unreinforced sample at 30 mm, 3,975 contacts fall
    to 1,660 in 280 steps, to 3,079 with the shear forces carried over, where the package's
    stack keeps 3,719 (the rest of the difference not examined)."""
    for (a, b), f in shear.items():
        i = utils.createInteraction(a, b)
        i.phys.shearForce = f


def hexa_scene(radius_m):
    """The quick preset's shear box holding a regular hexagonal packing of spheres of radius
    radius_m, pressed together by 1e-5 radius_m, resting on the base and under the plate
    (Table 3's subballast parameters with the quick preset's contact stiffness factor),
    under gravity, the normal-stress servo holding 6.7 kPa, local damping 0.7 (the
    consolidation's) and the lower half moving at the quasi-static velocity: a scene in
    contact from its first step whose number of spheres is set by radius_m, for the
    cost-per-step scaling."""
    from yade import pack
    from yade_geogrid.scene import materials
    from yade_geogrid.procedures import shearbox as sb, shearing, subballast
    g = sb.BoxGeometry()
    f = subballast.preset("quick").stiffness_factor
    params = materials.SUBBALLAST.replace(kn_N_m=materials.SUBBALLAST.kn_N_m * f, ks_N_m=materials.SUBBALLAST.ks_N_m * f)
    r, squeeze = radius_m, 1e-5 * radius_m
    sp = pack.regularHexa(pack.inAlignedBox((r, r, r), (g.length_m - r, g.width_m - r, g.height_m - r)),
                          radius=r, gap=-squeeze)
    z0 = min(b.state.pos[2] for b in sp) - (r - squeeze)
    for b in sp:
        b.state.pos = b.state.pos - (0, 0, z0)
    box = sb.build_box(g, plate_z_m=max(b.state.pos[2] for b in sp) + r - squeeze)
    mat = O.materials.append(materials.make_material(params, label="grains"))
    for b in sp:
        b.material = O.materials[mat]
    O.bodies.append(sp)
    servo = sb.normal_stress_servo(box, 6.7e3)
    O.engines = sb.engines(box, servo, damping=0.7)
    sb.set_shear_velocity(box, shearing.quasi_static_velocity(params.density_kg_m3, 6.7e3))
    return box


def main(case, args):
    here = os.path.dirname(os.path.abspath(sys.argv[0]))   # under `yade -x`, __file__ is yade's own
    sys.path.insert(0, here)
    from timing import timed_steps
    yade_examples = os.path.join(args.get("yade_source", ""), "examples")
    rss0 = rss_bytes()
    t_build = time.time()
    info = {}
    if case == "yade-clump-triax":
        import random
        os.chdir(tempfile.mkdtemp(prefix="throughput_triax_"))   # the example writes WallStresses_clumps here
        random.seed(1)   # the example draws its clumps with Python's random, unseeded
        run_yade_example(os.path.join(yade_examples, "clumps", "triax-basic-with-clumps.py"))
        info["source"] = "YADE examples/clumps/triax-basic-with-clumps.py, unchanged (GUI calls stubbed)"
        if args.get("collider") == "verlet":
            replace_collider("VerletInsertionSortCollider")
    elif case == "yade-dem2020-drum":
        os.chdir(tempfile.mkdtemp(prefix="throughput_drum_"))
        drum_inputs(os.getcwd())
        run_yade_example(os.path.join(yade_examples, "DEM2020Benchmark", "Case2_rotating_drum_openmp.py"),
                         stop_before="O.resetTime()", argv=["0.001"])
        info["source"] = ("YADE examples/DEM2020Benchmark/Case2_rotating_drum_openmp.py, unchanged up to its run loop; "
                          "drum and particle files generated (drum_inputs)")
        if args.get("collider") == "verlet":
            replace_collider("VerletInsertionSortCollider")
    elif case == "consolidate":
        from yade_geogrid.procedures import shearbox as sb, shearing, subballast
        from yade_geogrid.runs import direct_shear
        state = RunFolder(args["sample"]).read_state()
        box, servo = direct_shear.consolidate_prepared(args["sample"], state, 6.7e3, subballast.preset(state.case["preset"]),
                                                   progress=False)
        sb.save_scene(box, args["out"])
        print("RESULT " + json.dumps(dict(case=case, iter=O.iter, dt=O.dt)), flush=True)
        os._exit(0)
    elif case == "shear-quick":
        from yade_geogrid.procedures import shearbox as sb, shearing, subballast
        from yade_geogrid.runs import direct_shear
        with open(os.path.join(args["sample"], "state.json")) as fh:
            preset = subballast.preset(json.load(fh)["case"]["preset"])
        box = sb.load_scene(args["scene"])
        servo = sb.find_servo()
        v = shearing.quasi_static_velocity(args["density_kg_m3"], servo.targetStress, preset.shear_inertial_number)
        # the engines of the campaign's shear (direct_shear.run_shear -> shearing.shear)
        shearing.shear_engines(servo, v, damping=preset.shear_damping)
        direct_shear.add_fabric_recorder(box, os.path.join(tempfile.mkdtemp(), "fabric.csv"), v)
        sb.set_shear_velocity(box, v)
        if args["stack"] == "yade":   # (no bonds: unreinforced samples)
            shear = {(i.id1, i.id2): tuple(i.phys.shearForce) for i in O.interactions if i.isReal}
            O.interactions.clear()
            yade_stack()
            carry_shear_forces(shear)
            info["carried_contacts"] = len(shear)
        elif args.get("collider") == "yade":   # the package's stack with YADE's collider, as it was before
            replace_collider("InsertionSortCollider")   # this package's collider: at YADE's default verletDist
            yade_verlet_dist()
        info["source"] = f"quick unreinforced sample {args['sample']}, consolidated, sheared at {v:g} m/s"
    elif case == "hexa":
        hexa_scene(args["radius_m"])
        if args["stack"] == "yade":
            yade_stack()
        elif args.get("collider") == "yade":
            replace_collider("InsertionSortCollider")
        info["source"] = f"regular hexagonal packing of {args['radius_m'] * 1e3:g} mm spheres in the quick box"
    else:
        sys.exit(f"throughput_case.py: case {case!r} is unknown: expected yade-clump-triax, yade-dem2020-drum, "
                 "consolidate, shear-quick or hexa")

    # the integrator and the interaction loop: YADE's in YADE's stack, the package's in the
    # package's (a scene saved by an older build holds YADE's); "integrator" and "loop":
    # "yade" or "package" set them for any case
    for key, replace, yade_cls, own_cls in (
            ("integrator", bonds.replace_integrator, "NewtonIntegrator", "ClumpNewtonIntegrator"),
            ("loop", bonds.replace_interaction_loop, "InteractionLoop", "PrefetchingInteractionLoop")):
        which = args.get(key, "package" if args.get("stack") == "package" else None)
        if which is not None:
            if which not in ("yade", "package"):
                sys.exit(f"throughput_case.py: {key} {which!r} is unknown: expected yade or package")
            replace(yade_cls if which == "yade" else own_cls)
        info[key] = type(bonds.engines_of(yade_cls)[0]).__name__   # (either class is one)
    n_spheres = sum(1 for b in O.bodies if b.shape is not None and b.shape.__class__.__name__ == "Sphere")
    build_s = time.time() - t_build
    warmup, steps, blocks = int(args.get("warmup", 100)), int(args["steps"]), int(args.get("blocks", 3))
    O.run(warmup, True)
    rss = rss_bytes() - rss0
    O.timingEnabled = True
    before = [e.execTime for e in O.engines]   # by position: an engine loaded with the scene gets a new wrapper at each access
    block_s, probes = [], []
    probe = None
    if args.get("probe"):   # the machine's 1- and 2-thread speed next to every block (see omp_probe.py)
        sys.path.insert(0, here)
        from omp_probe import Probe
        probe = Probe()
    newton = bonds.engines_of("NewtonIntegrator")[0]
    deltas0 = {d[0]: d[1] for d in newton.timingDeltas.data}
    collider = bonds.engines_of("InsertionSortCollider")
    runs0 = collider[0].numAction if collider else 0
    perf = PerfProfile() if args.get("perf") else None
    if perf:
        perf.start()
    for _ in range(blocks):   # the same work in every run of a case: a fixed number of steps, timed in blocks
        if probe:
            probes.append(probe())
        block_s.append(timed_steps(steps))
    if probe:
        probes.append(probe())
        info["probe_s"] = probes   # before each block and after the last: see Probe.__call__
    if perf:
        info["perf_functions"] = perf.stop()
    info["newton_parts_ns_per_step"] = {d[0]: (d[1] - deltas0.get(d[0], 0)) / (blocks * steps)
                                        for d in newton.timingDeltas.data}
    O.timingEnabled = False
    if collider:   # how often the collider ran in the timed blocks: its cost is per run
        info["collider_runs"] = collider[0].numAction - runs0
    info["interactions"] = interaction_kinds()
    if args.get("dump"):
        dump_state(args["dump"])
    info["collider"] = next(e.__class__.__name__ for e in O.engines if "Collider" in e.__class__.__name__)
    # the fastest block: on this shared virtual machine the same block of steps takes up to twice
    # as long from one minute to the next, and a disturbance only ever slows it down
    per_step = min(block_s) / steps
    shares, total_ns = {}, 0
    for e, t0 in zip(O.engines, before):
        name = e.label or e.__class__.__name__
        ns = e.execTime - t0
        shares[name] = shares.get(name, 0) + ns
        total_ns += ns
    print("RESULT " + json.dumps(dict(
        case=case, args=args, threads=O.numThreads, n_spheres=n_spheres, n_bodies=len(O.bodies),
        n_contacts=sum(1 for i in O.interactions if i.isReal), steps=steps, blocks=blocks, warmup=warmup, block_s=block_s,
        seconds_per_step=per_step, sphere_steps_per_s=n_spheres / per_step, dt_s=O.dt,
        rss_bytes=rss, bytes_per_sphere=rss / n_spheres, build_s=build_s,
        engine_shares={k: v / total_ns for k, v in shares.items()},
        engine_ns_per_step={k: v / (blocks * steps) for k, v in shares.items()}, **info)), flush=True)
    os._exit(0)


if __name__ == "__main__":   # as `yade -x` runs it; a test imports it for yade_stack
    main(sys.argv[1], json.loads(sys.argv[2]))
