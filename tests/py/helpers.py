"""Small scene builders shared by the integration tests."""
import math

from yade import O, utils
from yade_geogrid.scene import bonds, materials


def two_spheres(r1=1e-3, r2=1e-3, gap=0.0, params=materials.GEOGRID, dt_factor=0.1):
    """Spheres 0 (at the origin) and 1 (along +x, surfaces `gap` apart), both with all DOFs
    blocked so that their motion is prescribed. dt = dt_factor * sqrt(m / k_axial)."""
    mat = O.materials.append(materials.make_material(params))
    a = O.bodies.append(utils.sphere((0, 0, 0), r1, material=mat))
    b = O.bodies.append(utils.sphere((r1 + r2 + gap, 0, 0), r2, material=mat))
    for i in (a, b):
        O.bodies[i].state.blockedDOFs = "xyzXYZ"
    O.engines = bonds.engines()
    Rb = params.pb_radius_multiplier * min(r1, r2)
    k = params.pb_kn_Pa_m * math.pi * Rb ** 2 + params.kn_N_m / 2
    O.dt = dt_factor * math.sqrt(min(O.bodies[a].state.mass, O.bodies[b].state.mass) / k)
    return a, b


def move(body, vel=(0, 0, 0), ang_vel=(0, 0, 0), steps=1):
    """Prescribe a constant velocity and angular velocity for `steps` steps, then stop, and
    take one more step so that the last geometry update sees the final position (YADE's
    shear increment uses the velocity that brought the body where it is)."""
    s = O.bodies[body].state
    s.vel, s.angVel = vel, ang_vel
    O.run(steps, True)
    s.vel, s.angVel = (0, 0, 0), (0, 0, 0)
    O.step()


def rotate_rigidly(ids, axis, angle, steps, center=(0, 0, 0)):
    """Turn bodies rigidly about `axis` through `center` by `angle` [rad] in `steps` steps,
    moving every body along the chord of its circle each step (distances stay exact). As in
    YADE's own stepping, the geometry of step k sees the velocity of the move that led to it."""
    from yade import Quaternion, Vector3
    axis = Vector3(*axis).normalized()
    c = Vector3(*center)
    da = angle / steps
    q = Quaternion(axis, da)
    done = [0]

    def set_velocities():
        for i in ids:
            s = O.bodies[i].state
            if done[0] < steps:
                s.vel = (q * (s.pos - c) + c - s.pos) / O.dt
                s.angVel = axis * (da / O.dt)
            else:
                s.vel, s.angVel = (0, 0, 0), (0, 0, 0)
        done[0] += 1

    bonds.insert_before_integrator(bonds.pyrunner(set_velocities, 1))
    O.run(steps + 1, True)
    O.engines = O.engines[:-2] + [O.engines[-1]]
