"""benchmarks/throughput_case.py's conversion of a scene to YADE's built-in linear law stack,
against which the package's stack is timed: every contact must get the linear model's
stiffnesses (the two bodies' kn, and ks, in series) whatever the radii, so that both stacks
step the same contacts with the same stiffness and time step."""
import importlib.util
import os

import pytest
from yade import O, utils

from yade_geogrid.scene import bonds, masks, materials

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "benchmarks", "throughput_case.py")


def _load_script():
    spec = importlib.util.spec_from_file_location("throughput_case", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)   # defines the helpers; the case runs only as a script
    return mod


def series(a, b):
    return a * b / (a + b)


def test_yade_stack_gives_every_contact_the_linear_models_stiffness_whatever_the_radii():
    grains = materials.SUBBALLAST
    wall = grains.replace(kn_N_m=materials.WALL_STIFFNESS_N_M, ks_N_m=0.5 * materials.WALL_STIFFNESS_N_M)
    g = O.materials.append(materials.make_material(grains, label="grains"))
    w = O.materials.append(materials.make_material(wall, label="walls"))
    # a row of spheres of 1, 3 and 2 mm overlapping by 1 um, the last one on a wall below
    # it: Ip2_FrictMat's own rule would give each of these contacts another stiffness
    radii, x = (1e-3, 3e-3, 2e-3), 0.0
    for k, r in enumerate(radii):
        x += r if k == 0 else radii[k - 1] + r - 1e-6
        O.bodies.append(utils.sphere((x, 0, 0), r, material=g))
    O.bodies.append(utils.box((x, 0, -radii[-1] - 0.5e-3 + 1e-6), (2e-3, 2e-3, 0.5e-3), fixed=True, material=w))
    O.engines = bonds.engines()
    O.dt = 1e-9
    _load_script().yade_stack()
    assert {type(b.material).__name__ for b in O.bodies} == {"FrictMat"}
    O.step()
    found = {}
    for i in O.interactions:
        if not i.isReal:
            continue
        assert type(i.phys).__name__ == "FrictPhys"
        labels = tuple(sorted((O.bodies[i.id1].material.label, O.bodies[i.id2].material.label)))
        p = {"grains": grains, "walls": wall}
        a, b = p[labels[0]], p[labels[1]]
        # the same float expression as the linear model's: equal to rounding (1e-12 relative)
        assert i.phys.kn == pytest.approx(series(a.kn_N_m, b.kn_N_m), rel=1e-12), (i.id1, i.id2)
        assert i.phys.ks == pytest.approx(series(a.ks_N_m, b.ks_N_m), rel=1e-12), (i.id1, i.id2)
        found[labels] = found.get(labels, 0) + 1
    assert found == {("grains", "grains"): 2, ("grains", "walls"): 1}


def test_the_sheared_samples_shear_forces_are_carried_into_yades_stack():
    # two overlapping spheres loaded in shear by the package's law; in YADE's stack the
    # contact goes on from the same shear force, and the next step adds the same increment
    mat = O.materials.append(materials.make_material(materials.SUBBALLAST))
    a = O.bodies.append(utils.sphere((0, 0, 0), 1e-3, material=mat))
    b = O.bodies.append(utils.sphere((2e-3 - 1e-6, 0, 0), 1e-3, material=mat))
    for k in (a, b):
        O.bodies[k].state.blockedDOFs = "xyzXYZ"   # a held, b moved at its velocity:
    O.bodies[b].state.vel = (0, 1e-3, 0)           # sliding along y, well within friction
    O.engines = bonds.engines()
    O.dt = 1e-8
    O.run(10, True)
    before = {(i.id1, i.id2): tuple(i.phys.shearForce) for i in O.interactions if i.isReal}
    assert abs(before[(a, b)][1]) > 0
    O.interactions.clear()
    mod = _load_script()
    mod.yade_stack()
    mod.carry_shear_forces(before)
    i = O.interactions[a, b]
    assert type(i.phys).__name__ == "FrictPhys" and tuple(i.phys.shearForce) == before[(a, b)]
    O.step()
    # one more step of the same sliding goes on from the carried force: it grows by one
    # increment ks vel dt (vel dt = 1e-11 m), not from zero. The package's law made the ten
    # increments before to 1e-6; YADE's increment here is 1.0005 of ks vel dt (measured; its
    # formulation is another), so the increment is compared to 1e-3.
    ks = i.phys.ks
    assert before[(a, b)][1] == pytest.approx(-10 * ks * 1e-11, rel=1e-6)
    assert i.phys.shearForce[1] - before[(a, b)][1] == pytest.approx(-ks * 1e-11, rel=1e-3)


def test_yade_stack_uses_yades_own_collider_at_its_default_verlet_distance():
    # the other stride settings are carried over; verletDist is YADE's default, whatever the
    # package's shear stage set for its own collider
    from yade.wrapper import InsertionSortCollider
    mat = O.materials.append(materials.make_material(materials.SUBBALLAST))
    O.bodies.append(utils.sphere((0, 0, 0), 1e-3, material=mat))
    O.engines = bonds.engines()
    old = bonds.labelled("collider")
    old.verletDist, old.targetInterv = 2e-4, 37
    _load_script().yade_stack()
    c = bonds.labelled("collider")
    assert type(c).__name__ == "InsertionSortCollider"
    assert c.verletDist == InsertionSortCollider().verletDist == -0.5 and c.targetInterv == 37
    assert [type(f).__name__ for f in c.boundDispatcher.functors] == ["Bo1_Sphere_Aabb", "Bo1_Box_Aabb"]


def test_interaction_kinds_counts_bonds_contacts_and_potential_pairs():
    grid = O.materials.append(materials.make_material(materials.GEOGRID))
    grain = O.materials.append(materials.make_material(materials.SUBBALLAST))
    r = 1e-3
    a = O.bodies.append(utils.sphere((0, 0, 0), r, material=grid))
    b = O.bodies.append(utils.sphere((2 * r, 0, 0), r, material=grid))
    for i in (a, b):
        O.bodies[i].groupMask |= masks.GRID_MASK
    z = 3 ** 0.5 * r - 1e-6
    O.bodies.append(utils.sphere((r, 0, z), r, material=grain))   # touches both grid spheres
    O.bodies.append(utils.sphere((r, 0, z + 2 * r - 1e-6), r, material=grain))   # touches that grain
    O.bodies.append(utils.box((r, 0, -r - 0.5e-3 + 1e-6), (3e-3, 3e-3, 0.5e-3), fixed=True, material=grain))
    O.engines = bonds.engines()
    O.dt = 1e-9
    bonds.bond_all()
    O.bodies.append(utils.sphere((r + 2.2 * r, 0, z + 2 * r - 1e-6), r, material=grain))   # 0.2 r from the upper grain
    O.step()
    n = _load_script().interaction_kinds()
    assert n["potential"] >= 1   # the grain 0.2 r away: boxes overlap, no contact
    assert n["bond"] == 1 and n["grain_grid"] == 2 and n["grain_grain"] == 1 and n["wall"] == 2
    assert n["total"] == sum(v for k, v in n.items() if k != "total")
