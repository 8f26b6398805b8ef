"""Small scene builders shared by the integration tests."""
import math

import numpy as np
from yade import O, utils
from yade_geogrid.procedures import shearbox as sb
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


def clump_sample(n_side=5, n_layers=6, seed=3, settle_steps=20000, integrator=None, loop=None):
    """Clumps of three overlapping spheres (2.5-3.5 mm) on a jittered lattice in a small
    split box, thrown about at up to 0.3 m/s and settled for `settle_steps` steps under 10 g
    with damping (the same in both runs, with this package's collider), then undamped, still
    under 10 g, with the lower half moving at 0.1 m/s: a packed sample, sheared. `integrator`:
    a NewtonIntegrator class to put in place of the engine list's (bonds.replace_integrator)."""
    rng = np.random.default_rng(seed)
    g = sb.BoxGeometry(length_m=0.06, width_m=0.06, height_m=0.04, headroom_m=0.05)
    box = sb.build_box(g)
    params = materials.SUBBALLAST.replace(kn_N_m=1e6, ks_N_m=5e5)
    mat = O.materials.append(materials.make_material(params, label="grains"))
    pitch = g.length_m / n_side
    for i in range(n_side):
        for j in range(n_side):
            for k in range(n_layers):
                c = np.array([(i + 0.5) * pitch, (j + 0.5) * pitch, 0.006 + k * pitch]) + rng.uniform(-1e-3, 1e-3, 3)
                axis = rng.normal(size=3)
                axis /= np.linalg.norm(axis)
                other = np.cross(axis, rng.normal(size=3))
                other /= np.linalg.norm(other)
                r = rng.uniform(2.5e-3, 3.5e-3, 3)
                centres = [c, c + 0.8 * (r[0] + r[1]) / 2 * axis, c + 0.8 * (r[0] + r[2]) / 2 * other]
                cid, _ = O.bodies.appendClumped([utils.sphere(tuple(x), float(rr), material=mat)
                                                 for x, rr in zip(centres, r)])
                O.bodies[cid].state.vel = tuple(rng.uniform(-0.3, 0.3, 3))
    O.engines = bonds.engines(damping=0.7, gravity=(0, 0, -98.1))
    if integrator is not None:
        bonds.replace_integrator(integrator)
    if loop is not None:
        bonds.replace_interaction_loop(loop)
    O.dt = 5e-6   # about 0.3 x the critical step of the lightest sphere on kn = 1e6 N/m
    O.run(settle_steps, True)
    bonds.labelled("newton").damping = 0.0   # (10 g kept: at 1 g the pile, pressed for 10 g, would spring apart)
    sb.set_shear_velocity(box, 0.1)


def loaded_grid(n=16, r=1e-3):
    """A 16 x 16 square sheet of bonded spheres (geogrid material, Table 2), its edge spheres
    held, a 6 mm ball thrown at 0.3 m/s onto its middle from 1 mm above, under gravity."""
    mat = O.materials.append(materials.make_material(materials.GEOGRID))
    for i in range(n):
        for j in range(n):
            b = O.bodies.append(utils.sphere((2 * r * i, 2 * r * j, 0), r, material=mat))
            if i in (0, n - 1) or j in (0, n - 1):
                O.bodies[b].state.blockedDOFs = "xyzXYZ"
    grains = O.materials.append(materials.make_material(materials.SUBBALLAST.replace(kn_N_m=1e6, ks_N_m=5e5)))
    mid = r * (n - 1)
    ball = O.bodies.append(utils.sphere((mid, mid, r + 1e-3 + 3e-3), 3e-3, material=grains))
    O.engines = bonds.engines(damping=0.0, gravity=(0, 0, -9.81))
    bonds.bond_all()
    O.bodies[ball].state.vel = (0, 0, -0.3)
    O.dt = 1e-6   # about 0.1 x the critical step of a grid sphere on its bonds


def snapshot():
    """Every body's position, orientation, velocity and angular velocity, every real
    interaction's forces, the colliders' run counts and the integrator's trigger: what two
    runs that should be identical are compared by, to the last bit."""
    bodies = [(b.id, tuple(b.state.pos), tuple(b.state.ori), tuple(b.state.vel), tuple(b.state.angVel))
              for b in O.bodies if b is not None]
    real = sorted((i.id1, i.id2, tuple(i.phys.normalForce), tuple(i.phys.shearForce))
                  for i in O.interactions if i.isReal)
    # the collider's runs so far, and the trigger the integrator left for its next step
    collider = [getattr(e, "numAction", None) for e in bonds.engines_of("Collider")]
    return bodies, real, (collider, bonds.labelled("newton").maxVelocitySq)


def compare_runs(kinds, build, steps, every, events=None):
    """Build the scene once for each of `kinds` (build(kind)) and run it `steps` steps,
    taking a snapshot() every `every` steps; `events` maps a step to a function applied to
    every run just before it. Asserts that the runs' snapshots are equal, to the last bit.
    Returns the number of real interactions at each snapshot of the last run."""
    events = events or {}
    snaps = []
    for kind in kinds:
        O.reset()
        build(kind)
        snaps.append([])
        done = 0
        while done < steps:
            nxt = min([done + every] + [s for s in events if s > done])
            O.run(nxt - done, True)
            done = nxt
            if done in events:
                events[done]()
            snaps[-1].append((done, snapshot()))
    for other in snaps[1:]:
        for (step, a), (_, b) in zip(snaps[0], other):
            assert a[0] == b[0], f"body states differ at step {step}"
            assert a[1] == b[1], f"contact forces differ at step {step}"
            assert a[2] == b[2], f"collider runs or trigger differ at step {step}"
    return [len(s[1]) for _, s in snaps[-1]]
