"""ClumpStiffnessTimeStepper: YADE's GlobalStiffnessTimeStepper, with each clump's rotation
counted about the clump's centre (a hand-built elongated clump on a floor against the
formula from its contacts; the step of a scene without clumps unchanged; the settings it does
not support refused)."""
import math

import numpy as np
import pytest
from yade import O, utils
from yade.wrapper import ClumpStiffnessTimeStepper, GlobalStiffnessTimeStepper

from yade_geogrid.scene import bonds, materials

R = 0.01


def scene(stepper, clumped=True):
    """A rod of three spheres along x (one clump, or three free spheres) pressed onto a floor,
    its end spheres overlapping the floor by 2 µm (the middle one 8 µm above it), held still,
    with shear springs a tenth of the normal ones
    (so that the rod's pitch, which its normal springs resist at their lever arms about its
    centre, is its stiffest mode: omega^2 1.27 x its translation's); the stepper inserted where shearbox.engines puts it."""
    O.reset()
    p = materials.SUBBALLAST
    mat = O.materials.append(materials.make_material(p.replace(ks_N_m=0.1 * p.kn_N_m), label="grains"))
    spheres = [utils.sphere((x, 0, R - 2e-6 + (1e-5 if x == 0 else 0)), R, material=mat) for x in (-1.8 * R, 0, 1.8 * R)]
    ids = O.bodies.appendClumped(spheres)[1] if clumped else [O.bodies.append(s) for s in spheres]
    O.bodies.append(utils.box((0, 0, -0.005), (0.1, 0.1, 0.005), fixed=True, material=mat))
    O.dt = 1e-9   # before the stepper is in the engines: setting O.dt switches a time stepper off
    O.engines = bonds.engines(gravity=(0, 0, -9.81))
    O.engines = O.engines[:3] + [stepper] + O.engines[3:]
    O.engines[-1].dead = True   # NewtonIntegrator: the bodies stay where the stepper saw them
    O.step()   # contacts made, their forces set, and the stepper after them (the rod then leaves the floor)
    return ids


def expected_rotation_step(clump_id, safety):
    """sqrt(2) safety / omega, omega^2 the largest eigenvalue of J^-1/2 R^T K R J^-1/2, K the
    clump's contacts' [d]x^T (kn n n^T + ks (1 - n n^T)) [d]x about its centre."""
    c = O.bodies[clump_id]
    members = set(c.shape.members.keys())
    K = np.zeros((3, 3))
    for I in O.interactions:
        if not I.isReal or I.phys.normalForce.norm() == 0:
            continue
        for i in (I.id1, I.id2):
            if i in members:
                d = np.array(I.geom.contactPoint - c.state.pos)
                n = np.array(I.geom.normal)
                S = I.phys.kn * np.outer(n, n) + I.phys.ks * (np.eye(3) - np.outer(n, n))
                dx = np.array([[0, -d[2], d[1]], [d[2], 0, -d[0]], [-d[1], d[0], 0]])
                K += dx.T @ S @ dx
    Rm = np.array(c.state.ori.toRotationMatrix())
    J = np.array(c.state.inertia)
    M = np.diag(J ** -0.5) @ Rm.T @ K @ Rm @ np.diag(J ** -0.5)
    return 1.41044 * safety / math.sqrt(np.linalg.eigvalsh(M).max())


def test_an_elongated_clumps_rotation_sets_the_step():
    # the rod rests on its two end spheres: about the y axis its normal springs act at lever
    # arms of 1.8 R from its centre, which YADE's stepper does not count (it sees ks R^2 per
    # contact about each member's centre)
    ts = ClumpStiffnessTimeStepper(timestepSafetyCoefficient=0.8, timeStepUpdateInterval=1)
    scene(ts)
    clump = [b.id for b in O.bodies if b.isClump][0]
    assert ts.limitingClump == clump and ts.clumpLimited
    assert ts.clumpRotationDt == pytest.approx(expected_rotation_step(clump, 0.8), rel=1e-9)
    assert O.dt == pytest.approx(ts.clumpRotationDt, rel=1e-12)
    # YADE's stepper on the same scene: the rod's translation on its two normal springs,
    # sqrt(2) 0.8 sqrt(m / (2 kn)), 1.13 x the step its pitch allows
    mine = ts.clumpRotationDt
    scene(GlobalStiffnessTimeStepper(timestepSafetyCoefficient=0.8, timeStepUpdateInterval=1))
    kn = [I.phys.kn for I in O.interactions if I.isReal][0]
    assert O.dt == pytest.approx(1.41044 * 0.8 * math.sqrt(O.bodies[clump].state.mass / (2 * kn)), rel=1e-9)
    assert O.dt > 1.1 * mine


def test_without_clumps_the_step_is_yades():
    steps = []
    for ts in (GlobalStiffnessTimeStepper(timestepSafetyCoefficient=0.8, timeStepUpdateInterval=1),
               ClumpStiffnessTimeStepper(timestepSafetyCoefficient=0.8, timeStepUpdateInterval=1)):
        scene(ts, clumped=False)
        steps.append(O.dt)
    assert steps[1] == steps[0] and ts.limitingClump == -1 and not ts.clumpLimited and ts.clumpRotationDt == 0


def test_density_scaling_is_refused_at_the_first_computation():
    with pytest.raises(RuntimeError, match="densityScaling = 1, viscEl = 0 are not supported"):
        scene(ClumpStiffnessTimeStepper(densityScaling=True, timeStepUpdateInterval=1))


def test_the_shear_box_engines_take_it_on_request():
    from yade_geogrid.procedures import shearbox as sb
    box = sb.build_box(sb.BoxGeometry())
    servo = sb.normal_stress_servo(box, 6.7e3)
    kinds = {k: [type(e).__name__ for e in sb.engines(box, servo, clump_rotation_step=k) if "TimeStepper" in type(e).__name__]
             for k in (False, True)}
    assert kinds == {False: ["GlobalStiffnessTimeStepper"], True: ["ClumpStiffnessTimeStepper"]}
