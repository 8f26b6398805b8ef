"""ClumpNewtonIntegrator against YADE's NewtonIntegrator on the same scenes: every body's
position, orientation, velocity and angular velocity, and every contact force, equal to the
last bit at every compared step, whichever path the engine takes (its flat lists, or
NewtonIntegrator's own pass for the steps they do not cover), and its lists made again
whenever the bodies or a clump's members change; the collider run at the same steps (its run
count and the trigger it reads are compared too), the integrator reading the bodies' bounds
only after the collider's runs, from its copies of them in between.

Equal to the last bit is the right bar: both engines perform the same floating-point
operations in the same order, and a clump sample is chaotic, so that any difference, down to
one unit in the last place of one body, grows into a visible one within a few hundred steps.
"""
import numpy as np
import pytest
from yade import O, utils
from yade.wrapper import Bo1_Sphere_Aabb, ClumpNewtonIntegrator, NewtonIntegrator, SpatialQuickSortCollider

from helpers import clump_sample, compare_runs, loaded_grid
from yade_geogrid.scene import bonds


def run_both(build, steps, every, events=None):
    """The scene built by build(cls) under each integrator, compared (helpers.compare_runs).
    Returns the ClumpNewtonIntegrator of the second run and the number of real contacts at
    each snapshot."""
    def build_checked(cls):
        build(cls)
        assert type(bonds.labelled("newton")) is cls
    contacts = compare_runs((NewtonIntegrator, ClumpNewtonIntegrator), build_checked, steps, every, events)
    return bonds.labelled("newton"), contacts


def test_a_settling_then_sheared_clump_sample_moves_as_under_newton_integrator():
    # 15,000 steps damped (0.7) under 10 g, then 5,000 undamped with the box's lower half moving
    newton, contacts = run_both(lambda cls: clump_sample(settle_steps=15000, integrator=cls), 5000, 250)
    assert newton.fastSteps == 15000 + 5000 and newton.listBuilds == 1   # the lists, made once, did all the steps
    # the bounds read at the steps the collider ran (it runs before the integrator), the
    # copies used at all others
    runs = bonds.labelled("collider").numAction
    assert newton.boundReads == runs and 0 < runs < newton.fastSteps / 5, (newton.boundReads, runs)
    # contacts in play at every compared step (73 when the shear starts; the undamped pile
    # loosens as it is sheared, to 19 at the fewest)
    assert min(contacts) > 10


def test_a_bonded_grid_under_an_impact_moves_as_under_newton_integrator():
    def build(cls):
        loaded_grid()
        bonds.replace_integrator(cls)
    newton, contacts = run_both(build, 4000, 250)
    assert newton.fastSteps == 4000
    assert min(contacts) >= 2 * 16 * 15   # the bonds (real interactions) throughout


def feature_scene(cls):
    """The sheared clump sample, with bodies on every other branch of the integrator: a clump
    with its rotation about z blocked (rotated as a sphere), one with its x translation
    blocked, a standalone sphere made aspherical (unequal inertia) thrown onto the pile, a
    sphere with every DOF blocked moving over it at an imposed velocity; damping 0.3 with
    gravity left out of it, the quaternions normalised every 7 steps."""
    clump_sample(settle_steps=15000, integrator=cls)
    clumps = [b.id for b in O.bodies if b.isClump]
    O.bodies[clumps[0]].state.blockedDOFs = "Z"
    O.bodies[clumps[1]].state.blockedDOFs = "x"
    mat = O.materials["grains"]
    top = max(b.state.pos[2] + b.shape.radius for b in O.bodies if b.isClumpMember)
    s = O.bodies.append(utils.sphere((0.03, 0.03, top + 0.003), 0.003, material=mat))
    O.bodies[s].aspherical = True
    O.bodies[s].state.inertia = tuple(np.array([0.6, 1.0, 1.7]) * O.bodies[s].state.inertia[0])
    O.bodies[s].state.vel = (0, 0, -0.5)
    O.bodies[s].state.angVel = (30, -10, 5)
    m = O.bodies.append(utils.sphere((0.005, 0.03, top + 0.0025), 0.002, material=mat))
    O.bodies[m].state.blockedDOFs = "xyzXYZ"
    O.bodies[m].state.vel = (0.2, 0, 0)
    O.bodies[m].state.angVel = (0, 0, 8)
    newton = bonds.labelled("newton")
    newton.damping = 0.3
    newton.dampGravity = False
    newton.normalizeEvery = 7


def test_every_branch_and_every_change_of_the_bodies_moves_as_under_newton_integrator():
    def insert_clump():
        mat = O.materials["grains"]
        z = max(b.state.pos[2] + b.shape.radius for b in O.bodies if b.isClumpMember) + 0.003   # clear of the pile
        O.bodies.appendClumped([utils.sphere((0.02, 0.02, z), 0.0025, material=mat),
                                utils.sphere((0.023, 0.02, z + 0.001), 0.0025, material=mat)])

    def erase_standalone():
        O.bodies.erase([b.id for b in O.bodies if b.isStandalone and b.aspherical and type(b.shape).__name__ == "Sphere"][0])

    def release_a_member():
        c = [b for b in O.bodies if b.isClump and len(b.shape.members) == 3][0]
        O.bodies.releaseFromClump(sorted(c.shape.members)[-1], c.id)

    def add_to_a_clump():
        mat = O.materials["grains"]
        c = [b for b in O.bodies if b.isClump][3]
        s = O.bodies.append(utils.sphere(tuple(c.state.pos + (0, 0, 0.0025)), 0.001, material=mat))
        O.bodies.addToClump([s], c.id)

    events = {400: insert_clump, 800: erase_standalone, 1200: release_a_member, 1600: add_to_a_clump}
    newton, contacts = run_both(feature_scene, 2400, 200, events)
    assert newton.fastSteps == 15000 + 2400   # the settling included
    # made for the settling, again after the two bodies added to it, then after each change only
    assert newton.listBuilds == 2 + len(events)
    print("real contacts at the compared steps", contacts)
    assert min(contacts) > 10   # contacts in play at every compared step


def test_bounds_updated_by_hand_between_steps_are_read_again():
    # a collider's boundDispatcher called from Python moves every bound's reference without
    # a collider run: the integrator sees it by its witness's update stamp, and reads the
    # bounds again at the next step, as NewtonIntegrator does at every step
    def update_bounds():
        bonds.labelled("collider").boundDispatcher()
    events = {300: update_bounds, 700: update_bounds}
    newton, contacts = run_both(lambda cls: clump_sample(settle_steps=15000, integrator=cls), 1000, 100, events)
    runs = bonds.labelled("collider").numAction
    print("bound reads", newton.boundReads, "collider runs", runs)
    assert newton.boundReads == runs + len(events)
    assert min(contacts) > 10


def test_with_a_collider_whose_runs_it_cannot_follow_it_reads_the_bounds_at_every_step():
    # SpatialQuickSortCollider updates the bounds at every step and has no run count for the
    # integrator to follow: the bounds are read every step, the motion NewtonIntegrator's.
    # (The bonded grid: that collider cannot take clumps, bodies without a bound.)
    def build(cls):
        loaded_grid()
        bonds.replace_integrator(cls)
        eng = list(O.engines)
        eng[eng.index(bonds.engines_of("Collider")[0])] = SpatialQuickSortCollider([Bo1_Sphere_Aabb()])
        O.engines = eng
    newton, contacts = run_both(build, 6000, 500)
    print("real interactions at the compared steps", contacts)
    assert newton.boundReads == newton.fastSteps == 6000
    assert max(contacts) > 2 * 16 * 15   # the ball's contact with the sheet besides the bonds


@pytest.mark.parametrize("setting", ["trackEnergy", "mask"])
def test_steps_it_does_not_cover_are_newton_integrators_own(setting):
    settled = {}

    def build(cls):
        clump_sample(settle_steps=1000, integrator=cls)
        settled["fastSteps"] = getattr(bonds.labelled("newton"), "fastSteps", None)
        if setting == "trackEnergy":
            O.trackEnergy = True
        else:
            for b in O.bodies:
                b.groupMask = 1 if b.id % 3 else 2   # the bodies of mask 2 stay where they are
            bonds.labelled("newton").mask = 1
    newton, _ = run_both(build, 1000, 250)
    assert newton.fastSteps == settled["fastSteps"] == 1000   # none of the 1,000 steps after the setting


def test_an_integrator_put_into_a_running_scene_is_the_one_its_collider_reads():
    # The collider keeps the integrator it found at its first run: replacing the integrator of
    # a scene that has run must point the collider at the new one, or the collider would read
    # a maximum displacement that no longer changes and stop running (contacts missed)
    def build(cls):
        clump_sample(settle_steps=2000, integrator=NewtonIntegrator)   # the collider has found it
        new = bonds.replace_integrator(cls)
        assert bonds.engines_of("InsertionSortCollider")[0].newton is new
    newton, _ = run_both(build, 3000, 250)
    assert newton.fastSteps == 3000
