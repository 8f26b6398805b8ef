"""VerletInsertionSortCollider against YADE's InsertionSortCollider on the same scenes: the
same real interactions and the same forces at every compared step, with fewer potential
interactions for the interaction loop to visit.

Both runs loop over the interactions sorted by their ids (InteractionLoop.
loopOnSortedInteractions), so that the forces on each body are summed in the same order
whatever the order in which the colliders put interactions into the container: the two runs
are then identical to the last bit, and any contact the new collider missed, or created late,
would show as a difference.
"""
import math
import os

import numpy as np
import pytest
from yade import O, utils
from yade.wrapper import (Bo1_Box_Aabb, Bo1_Sphere_Aabb, InsertionSortCollider, InteractionLoop,
                          VerletInsertionSortCollider)

from helpers import clump_sample, loaded_grid
from yade_geogrid.scene import bonds, materials


def swap_collider(cls, **attrs):
    """Replace the engine labelled 'collider' by a new `cls` with the same bound functors
    (and `attrs`)."""
    eng = list(O.engines)
    k = [i for i, e in enumerate(eng) if getattr(e, "label", "") == "collider"][0]
    eng[k] = cls([Bo1_Sphere_Aabb(label="bo1s"), Bo1_Box_Aabb()], label="collider", **attrs)
    O.engines = eng
    return eng[k]


def sorted_loop():
    for e in O.engines:
        if isinstance(e, InteractionLoop):
            e.loopOnSortedInteractions = True


def snapshot():
    """Real interactions (ids, normal and shear force) and every body's position and velocity."""
    real = sorted((i.id1, i.id2, tuple(i.phys.normalForce), tuple(i.phys.shearForce))
                  for i in O.interactions if i.isReal)
    bodies = [(tuple(b.state.pos), tuple(b.state.vel)) for b in O.bodies]
    return real, bodies


def run_both(build, steps, every, **collider_attrs):
    """Build the scene twice, once with each collider, run `steps` steps and compare the
    snapshots every `every` steps. Returns (per-run mean interaction count, the new collider,
    the snapshots)."""
    records, counts, last = {}, {}, None
    for cls in (InsertionSortCollider, VerletInsertionSortCollider):
        O.reset()
        build()
        collider = swap_collider(cls, **collider_attrs)
        sorted_loop()
        snaps, n = [], []
        for _ in range(steps // every):
            O.run(every, True)
            snaps.append(snapshot())
            n.append(len(O.interactions))
        records[cls.__name__], counts[cls.__name__], last = snaps, float(np.mean(n)), collider
    a, b = records["InsertionSortCollider"], records["VerletInsertionSortCollider"]
    for k, (sa, sb_) in enumerate(zip(a, b)):
        ra, rb = sa[0], sb_[0]
        assert [r[:2] for r in ra] == [r[:2] for r in rb], f"real interactions differ at step {(k + 1) * every}"
        assert ra == rb, f"contact forces differ at step {(k + 1) * every}"
        assert sa[1] == sb_[1], f"body states differ at step {(k + 1) * every}"
    return counts, last, b


def test_clump_sample_identical_to_yade_collider_over_10000_steps():
    counts, collider, snaps = run_both(clump_sample, 10_000, 100)
    print("mean interactions", counts, "promoted", collider.nPromoted, "held back", collider.nHeldBack,
          "real contacts per snapshot", min(len(r) for r, _ in snaps), "-", max(len(r) for r, _ in snaps))
    n_real = [len(real) for real, _ in snaps]
    print("real contacts at the snapshots", n_real[::10])
    # a settling, sheared pile: tens to a couple of hundred contacts at each compared step (and
    # every body state equal at every snapshot: a contact missed at any step would show there)
    assert sum(n_real) / len(n_real) > 50
    assert collider.nPromoted > 100 and collider.nHeldBack > 100   # both paths were exercised
    # the container holds far fewer interactions: the loop visits fewer pairs
    assert counts["VerletInsertionSortCollider"] < 0.6 * counts["InsertionSortCollider"], counts


def test_loaded_bonded_grid_identical_to_yade_collider_over_10000_steps():
    counts, collider, snaps = run_both(loaded_grid, 10_000, 250)
    print("mean interactions", counts, "promoted", collider.nPromoted, "held back", collider.nHeldBack)
    assert bonds.count_bonds() == 2 * 16 * 15   # every neighbour pair of the sheet, intact
    ball = len(O.bodies) - 1
    loaded = [k for k, (real, _) in enumerate(snaps) if any(ball in r[:2] for r in real)]
    assert len(loaded) >= 3, loaded   # the ball pressed on the sheet at several compared steps
    assert counts["VerletInsertionSortCollider"] <= counts["InsertionSortCollider"], counts


def two_spheres_on_a_diagonal(speed, third=False):
    """Two spheres of 1 mm whose boxes overlap while the spheres are 1.3 mm apart along a
    body diagonal; sphere 1 moves towards sphere 0 at `speed` [m/s]. With `third`, a third
    sphere held on another diagonal, at (d, d, -d), whose pair with sphere 0 stays out of reach."""
    def build():
        mat = O.materials.append(materials.make_material(materials.SUBBALLAST.replace(kn_N_m=1e5, ks_N_m=5e4)))
        r = 1e-3
        a = O.bodies.append(utils.sphere((0, 0, 0), r, material=mat))
        d = 1.9e-3   # per axis: boxes (half-size r + sweep) overlap, centres sqrt(3) x 1.9 mm apart
        b = O.bodies.append(utils.sphere((d, d, d), r, material=mat))
        O.bodies[a].state.blockedDOFs = "xyzXYZ"
        O.bodies[b].state.blockedDOFs = "xyzXYZ"
        O.bodies[b].state.vel = tuple(-speed / math.sqrt(3) for _ in range(3))
        if third:
            c = O.bodies.append(utils.sphere((d, d, -d), r, material=mat))
            O.bodies[c].state.blockedDOFs = "xyzXYZ"
        O.engines = bonds.engines()
        O.dt = 1e-6
    return build


def first_contact_and_forces(build, steps, cls, **attrs):
    O.reset()
    build()
    collider = swap_collider(cls, **attrs)
    history, first = [], None
    for _ in range(steps):
        O.step()
        i = O.interactions[0, 1] if O.interactions.has(0, 1) else None
        real = i is not None and i.isReal
        if real and first is None:
            first = O.iter
        history.append(tuple(i.phys.normalForce) if real else None)
    return first, history, collider


def test_pair_approaching_from_a_box_overlap_touches_at_the_same_step():
    build = two_spheres_on_a_diagonal(speed=0.5)
    O.reset()
    build()
    c = swap_collider(VerletInsertionSortCollider, verletDist=5e-5)
    O.step()
    assert not O.interactions.has(0, 1) and c.nDeferred == 1   # boxes overlap, spheres out of reach
    first_a, hist_a, _ = first_contact_and_forces(build, 3000, InsertionSortCollider, verletDist=5e-5)
    first_b, hist_b, vc = first_contact_and_forces(build, 3000, VerletInsertionSortCollider, verletDist=5e-5)
    # (sqrt(3) x 1.9 - 2) mm at 0.5 m/s and 1 us per step: contact after about 2,580 steps
    assert first_a is not None and 2500 < first_a < 2700
    assert first_b == first_a and hist_b == hist_a
    assert vc.nPromoted == 1


def test_a_pair_put_back_gets_a_held_back_interaction_made_new():
    # both pairs with sphere 0 are held back at the first run, and the collider keeps their
    # interactions; the pair (0, 1) that comes within reach is put back in one of them
    # (InteractionContainer's order: the last held back, the pair (0, 2)'s), which must then
    # be an interaction of the pair (0, 1) as a new one would be
    build = two_spheres_on_a_diagonal(speed=0.5, third=True)
    first_a, hist_a, _ = first_contact_and_forces(build, 3000, InsertionSortCollider, verletDist=5e-5)
    first_b, hist_b, vc = first_contact_and_forces(build, 3000, VerletInsertionSortCollider, verletDist=5e-5)
    assert first_a is not None and first_b == first_a and hist_b == hist_a
    assert vc.nPromoted == 1 and vc.nDeferred == 1 and not O.interactions.has(0, 2)
    i = O.interactions[0, 1]
    assert (i.id1, i.id2, tuple(i.cellDist), i.isActive, i.iterMadeReal) == (0, 1, (0, 0, 0), True, first_b - 1)
    assert 0 < i.iterBorn < first_b - 1   # (O.iter counts the step done) put back at a collider run before the contact


def test_bodies_moving_beyond_the_verlet_distance_every_step_are_not_missed():
    # 0.2 mm per step against a Verlet distance of 0.01 mm: the sweep is left at every step,
    # so the collider runs at every step (YADE's stride logic) and must still see the contact
    build = two_spheres_on_a_diagonal(speed=200.0)
    first_a, hist_a, ca = first_contact_and_forces(build, 12, InsertionSortCollider, verletDist=1e-5)
    first_b, hist_b, cb = first_contact_and_forces(build, 12, VerletInsertionSortCollider, verletDist=1e-5)
    assert first_a is not None and first_b == first_a and hist_b == hist_a
    assert cb.numAction >= 10   # it ran at (nearly) every step


def test_periodic_scene_is_refused_before_any_step():
    O.periodic = True
    O.cell.setBox(1, 1, 1)
    O.bodies.append(utils.sphere((0.5, 0.5, 0.5), 0.1))
    O.engines = bonds.engines()
    O.dt = 1e-6
    with pytest.raises(RuntimeError, match="periodic.*expected an aperiodic scene"):
        O.step()


def test_geometry_without_shear_increment_gives_the_same_contacts_to_the_last_bit():
    # the package's sphere-sphere geometry functor against YADE's on the clump sample: the
    # parallel-bond law reads no shear increment, so every force and state is the same
    from yade.wrapper import Ig2_Box_Sphere_ScGeom, Ig2_Sphere_Sphere_ScGeom
    snaps = {}
    for yades in (True, False):
        O.reset()
        clump_sample()
        if yades:
            loop = [e for e in O.engines if isinstance(e, InteractionLoop)][0]
            law, phys = loop.lawDispatcher.functors, loop.physDispatcher.functors
            eng = list(O.engines)
            eng[eng.index(loop)] = InteractionLoop([Ig2_Sphere_Sphere_ScGeom(label="ig2ss"), Ig2_Box_Sphere_ScGeom()],
                                                   list(phys), list(law))
            O.engines = eng
        assert type(bonds.labelled("ig2ss")).__name__ == ("Ig2_Sphere_Sphere_ScGeom" if yades else
                                                          "Ig2_Sphere_Sphere_ScGeomNoIncrement")
        sorted_loop()
        out = []
        for _ in range(20):
            O.run(250, True)
            out.append(snapshot())
        snaps[yades] = out
    assert snaps[True] == snaps[False]
    assert sum(len(real) for real, _ in snaps[False]) / len(snaps[False]) > 30   # contacts there were


def test_yades_own_clump_example_gives_the_same_result_with_this_collider():
    # YADE's examples/clumps/triax-basic-with-clumps.py (512 clumps of up to 13 spheres, FrictMat,
    # Cundall-Strack, the triaxial engine compacting to 50 kPa), unchanged but for its GUI calls,
    # with the interaction loop over interactions sorted by ids and the time step held at 0.6 x
    # the p-wave step (GlobalStiffnessTimeStepper sums stiffnesses in the container's order).
    # The triaxial engine also sums its walls' stiffness in the container's order, which the
    # two colliders fill differently: a wall's velocity parts at the last bit after 25 steps
    # (seen here), and the forces after some 250. Over 200 steps: the same real interactions
    # and every contact force to the last bit, the bodies' states within 1e-12 (a few ulps).
    import __main__
    import importlib.util
    import random
    import tempfile
    src = os.environ.get("GEOGRID_YADE_SOURCE", "")
    path = os.path.join(src, "examples", "clumps", "triax-basic-with-clumps.py")
    if not os.path.exists(path):
        pytest.skip(f"{path} not found: GEOGRID_YADE_SOURCE names the YADE source tree (set by CTest)")
    spec = importlib.util.spec_from_file_location(
        "throughput_case", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "benchmarks", "throughput_case.py"))
    tc = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tc)
    # the example runs in the main namespace, as under `yade -x`, with YADE's names
    exec("from math import *\nfrom yade import *\nfrom yade.utils import *", __main__.__dict__)
    result = {}
    cwd = os.getcwd()
    for cls in (InsertionSortCollider, VerletInsertionSortCollider):
        O.reset()
        os.chdir(tempfile.mkdtemp(prefix="clump_triax_"))   # its recorder writes here while it runs
        try:
            random.seed(1)
            tc.run_yade_example(path)
            result[cls.__name__] = run_clump_example(cls)
        finally:
            os.chdir(cwd)
    for (a, na), (b, nb) in zip(result["InsertionSortCollider"], result["VerletInsertionSortCollider"]):
        assert len(a[0]) > 300           # contacts: hundreds, as the walls close in
        assert a[0] == b[0]              # every real interaction and contact force, to the last bit
        for (pa, va), (pb, vb) in zip(a[1], b[1]):
            for x, y in zip(pa + va, pb + vb):
                assert x == pytest.approx(y, rel=1e-12, abs=1e-300)
        assert nb < na                   # through fewer interactions
    print("interactions: YADE's collider", na, "this package's", nb, "real", len(a[0]))


def run_clump_example(cls):
    """The loaded clump example with collider `cls` in place of its own, 200 steps:
    (snapshot, container size) every 50."""
    eng = list(O.engines)
    k = [i for i, e in enumerate(eng) if isinstance(e, InsertionSortCollider)][0]
    eng[k] = cls([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()])
    O.engines = [e for e in eng if e.__class__.__name__ != "GlobalStiffnessTimeStepper"]
    sorted_loop()
    O.dt = 0.6 * utils.PWaveTimeStep()
    snaps = []
    for _ in range(4):
        O.run(50, True)
        snaps.append((snapshot(), len(O.interactions)))
    return snaps
