"""Integration tests of the parallel-bond law on real YADE scenes, against analytic values.

Unless stated, bonds are made across a small gap (5 % of the radius) so that the linear
contact part is inactive and the bond is measured alone. Tolerances:
- 1e-8 relative where the answer is exact arithmetic on positions of order 1e-3 m moved by
  increments of order 1e-7 m (rounding of the accumulated positions, ~1e-10);
- 2e-4 relative where a translation also turns the contact normal by delta/d ~ 5e-5 rad
  (geometric nonlinearity of the incremental update, first order in delta/d).
"""
import math

import pytest
from yade import O, Vector3, Quaternion, utils
from yade.wrapper import ParallelBondMat

from helpers import move, rotate_rigidly, two_spheres
from yade_geogrid.scene import bonds, materials

P = materials.GEOGRID
R = 1e-3
GAP = 0.05 * R
RB = P.pb_radius_multiplier * R
A = math.pi * RB ** 2
I = math.pi * RB ** 4 / 4
J = 2 * I
EXACT = 1e-8
GEOM = 2e-4


def bonded_pair(params=P, gap=GAP):
    a, b = two_spheres(R, R, gap=gap, params=params)
    assert bonds.bond_all(gap_factor=1.1) == 1
    return a, b, O.interactions[a, b]


def test_axial_stiffness_compression_and_tension():
    a, b, i = bonded_pair()
    k = P.pb_kn_Pa_m * A
    d = 1e-7
    move(b, vel=(-d / (100 * O.dt), 0, 0), steps=100)
    assert i.phys.pbNormalForce == pytest.approx(k * d, rel=EXACT)
    assert O.forces.f(b)[0] == pytest.approx(k * d, rel=EXACT)     # pushes body 2 away
    assert O.forces.f(a)[0] == pytest.approx(-k * d, rel=EXACT)
    move(b, vel=(2 * d / (100 * O.dt), 0, 0), steps=100)
    assert i.phys.pbNormalForce == pytest.approx(-k * d, rel=EXACT)  # tension
    assert i.phys.pbSigmaMax == pytest.approx(k * d / A, rel=EXACT)


def test_shear_stiffness():
    a, b, i = bonded_pair()
    d = 1e-7
    move(b, vel=(0, d / (100 * O.dt), 0), steps=100)
    fs = i.phys.pbShearForce
    assert fs[1] == pytest.approx(-P.pb_ks_Pa_m * A * d, rel=GEOM)
    assert abs(fs[2]) < 1e-12 * abs(fs[1])
    assert i.phys.pbBendingMoment.norm() == 0      # no rotation of the spheres


def test_twist_stiffness():
    a, b, i = bonded_pair()
    phi = 1e-4
    move(b, ang_vel=(phi / (100 * O.dt), 0, 0), steps=100)
    assert i.phys.pbTwistMoment == pytest.approx(-P.pb_ks_Pa_m * J * phi, rel=EXACT)
    assert O.forces.t(b)[0] == pytest.approx(-P.pb_ks_Pa_m * J * phi, rel=EXACT)
    assert O.forces.t(a)[0] == pytest.approx(P.pb_ks_Pa_m * J * phi, rel=EXACT)


def test_bending_stiffness_and_torque_balance():
    a, b, i = bonded_pair()
    phi = 1e-4
    move(b, ang_vel=(0, 0, phi / (100 * O.dt)), steps=100)
    mb = i.phys.pbBendingMoment
    assert mb[2] == pytest.approx(-P.pb_kn_Pa_m * I * phi, rel=EXACT)
    # Turning sphere 2 also slides its material point at the contact (in the middle of the
    # gap, R + GAP/2 from its centre) by (R + GAP/2) phi along -y relative to sphere 1, so the
    # bond shears by ks A (R + GAP/2) phi along +y.
    assert i.phys.pbShearForce[1] == pytest.approx(P.pb_ks_Pa_m * A * (R + GAP / 2) * phi, rel=EXACT)
    # Torques consistent with forces at the contact point plus the bond moment.
    cp = i.geom.contactPoint
    f2 = i.phys.normalForce + i.phys.shearForce
    t2 = (cp - O.bodies[b].state.pos).cross(f2) + mb + i.phys.pbTwistMoment * i.geom.normal
    t1 = (cp - O.bodies[a].state.pos).cross(-f2) - mb - i.phys.pbTwistMoment * i.geom.normal
    assert (O.forces.t(b) - t2).norm() <= 1e-12 * t2.norm()
    assert (O.forces.t(a) - t1).norm() <= 1e-12 * t1.norm()
    assert (O.forces.f(a) + O.forces.f(b)).norm() <= 1e-12 * f2.norm()


def test_linear_part_adds_when_overlapping():
    a, b = two_spheres(R, R, gap=-1e-7)  # overlapping by 0.1 um
    assert bonds.bond_all() == 1
    i = O.interactions[a, b]
    d = 1e-7
    move(b, vel=(-d / (100 * O.dt), 0, 0), steps=100)
    lin = P.kn_N_m / 2 * d   # two bodies' kn in series times the overlap gained since bonding
    assert i.phys.linearRefOverlap == pytest.approx(1e-7, rel=1e-6)
    assert i.phys.pbNormalForce == pytest.approx(P.pb_kn_Pa_m * A * d, rel=1e-6)
    assert i.phys.normalForce[0] == pytest.approx(lin + P.pb_kn_Pa_m * A * d, rel=1e-6)


def test_scaling_the_contact_stiffness_keeps_the_bond_part():
    # levers.scale_contact_stiffness (sample preparation's soft contacts) scales the
    # linear part of every contact and every material, never the bond's. 1e-12 relative:
    # a few roundings of the stiffnesses (~1e-16 each), against a bond part of ~2 % of kn
    # whose scaling too would change the scaled kn by ~5 %.
    from yade_geogrid.scene import levers
    a, b, i = bonded_pair()
    kn_bond, ks_bond = P.pb_kn_Pa_m * A, P.pb_ks_Pa_m * A
    levers.scale_contact_stiffness(0.25)
    assert i.phys.linearKn == pytest.approx(0.25 * P.kn_N_m / 2, rel=1e-12)
    assert i.phys.kn == pytest.approx(0.25 * P.kn_N_m / 2 + kn_bond, rel=1e-12)
    assert i.phys.ks == pytest.approx(0.25 * P.ks_N_m / 2 + ks_bond, rel=1e-12)
    assert O.bodies[a].material.kn == pytest.approx(0.25 * P.kn_N_m, rel=1e-15)


def test_pair_bonded_while_overlapping_starts_stress_free():
    """Grid spheres overlap by design: bonded, they are at rest without load, and pulled apart
    (while still overlapping) only the bond resists."""
    a, b = two_spheres(R, R, gap=-0.4 * R)
    assert bonds.bond_all() == 1
    i = O.interactions[a, b]
    O.run(10, True)
    assert i.phys.normalForce.norm() == 0 and O.forces.f(b).norm() == 0
    d = 1e-7
    move(b, vel=(d / (100 * O.dt), 0, 0), steps=100)
    assert i.geom.penetrationDepth > 0.39 * R          # still overlapping
    assert i.phys.normalForce[0] == pytest.approx(-P.pb_kn_Pa_m * A * d, rel=1e-6)


def _local_loads(i):
    return (i.phys.pbNormalForce, Vector3(i.phys.pbShearForce), i.phys.pbTwistMoment,
            Vector3(i.phys.pbBendingMoment), Vector3(i.phys.normalForce + i.phys.shearForce))


def _preload_and_turn(steps):
    """Preload a bonded pair in all six modes, turn it rigidly 90 degrees about z and then
    90 degrees about the bond axis; return the loads before and after and the predicted
    bound of the kinematic error of the first turn (see the test below)."""
    O.reset()
    a, b, i = bonded_pair()
    n0 = 100
    move(b, vel=(-1e-7 / (n0 * O.dt), 2e-7 / (n0 * O.dt), -1e-7 / (n0 * O.dt)),
         ang_vel=(1e-4 / (n0 * O.dt), 2e-4 / (n0 * O.dt), -1e-4 / (n0 * O.dt)), steps=n0)
    before = _local_loads(i)
    center = 0.5 * (O.bodies[a].state.pos + O.bodies[b].state.pos)
    d = O.bodies[b].state.pos - O.bodies[a].state.pos
    da = (math.pi / 2) / steps
    bound = P.pb_ks_Pa_m * A * (steps * d.norm() * (da - math.sin(da)) + (math.pi / 2) * da / 2 * abs(d[2]))
    rotate_rigidly([a, b], (0, 0, 1), math.pi / 2, steps, center)
    rot = Quaternion(Vector3(0, 0, 1), math.pi / 2)
    after1 = _local_loads(i)
    n = Vector3(i.geom.normal)
    rotate_rigidly([a, b], n, math.pi / 2, steps, center)
    rot2 = Quaternion(n, math.pi / 2) * rot
    return before, (rot, after1), (rot2, _local_loads(i)), bound


def test_rigid_rotation_of_preloaded_pair_gives_no_spurious_load():
    """Objectivity. The law's normal force, twist and bending moments must follow a rigid
    rotation to rounding (1e-9). The shear force has two kinematic errors, both of the
    incremental (PFC) scheme with a finite rotation da per step and both vanishing as da -> 0:
    the driver's chord motion against the exact spin leaves a slip d (da - sin da) per step
    (O(da^2) in total), and the linearised rotation w dt x r leaves a radial slip d da^2 / 2
    whose tangential part, for a bond tilted out of the rotation plane by d_z, sums to
    (pi/2) (da / 2) d_z (O(da)). The test checks the shear error against that bound and its
    first-order convergence when da is halved."""
    errors = []
    for steps in (2500, 5000):
        (fn0, fs0, mt0, mb0, f0), (rot, (fn, fs, mt, mb, f)), (rot2, after2), bound = _preload_and_turn(steps)
        assert fs0.norm() > 0 and mb0.norm() > 0 and mt0 != 0
        tol = 1e-9
        assert fn == pytest.approx(fn0, rel=tol)
        assert mt == pytest.approx(mt0, rel=tol)
        assert (mb - rot * mb0).norm() <= tol * mb0.norm()
        err = (fs - rot * fs0).norm()
        assert err <= 1.05 * bound
        assert (f - rot * f0).norm() <= 1.05 * bound + tol * f0.norm()
        # The turn about the bond axis adds no slip at all: the error must not grow.
        fn2, fs2, mt2, mb2, _ = after2
        assert fn2 == pytest.approx(fn0, rel=tol) and mt2 == pytest.approx(mt0, rel=tol)
        assert (mb2 - rot2 * mb0).norm() <= tol * mb0.norm()
        assert (fs2 - rot2 * fs0).norm() <= err * (1 + 1e-6) + tol * fs0.norm()
        errors.append(err / fs0.norm())
    print(f"rigid rotation: relative shear-force error {errors[0]:.2e} (2500 steps), {errors[1]:.2e} (5000 steps)")
    assert errors[1] < 0.55 * errors[0]


def _load_until_break(i, body, vel=(0, 0, 0), ang_vel=(0, 0, 0), max_steps=20000):
    """Drive `body` at constant (angular) velocity; return peak stresses of the last intact
    step and of the step that broke the bond."""
    s = O.bodies[body].state
    s.vel, s.angVel = vel, ang_vel
    last = None
    for _ in range(max_steps):
        O.step()
        if i.phys is None or not i.isReal or i.phys.pbState != 3:
            return last
        last = (i.phys.pbSigmaMax, i.phys.pbTauMax, i.phys.pbNormalForce)
    raise AssertionError("bond did not break")


def test_tension_failure_at_tensile_strength():
    sc = 1e6
    a, b, i = bonded_pair(P.replace(pb_tensile_Pa=sc, pb_cohesion_Pa=1e12))
    law = O.engines[2].lawDispatcher.functors[0]
    inc = 1e-3 * sc                    # tensile stress increment per step, kn * v * dt
    v = inc / (P.pb_kn_Pa_m * O.dt)
    sigma_last, _, _ = _load_until_break(i, b, vel=(v, 0, 0))
    assert sigma_last < sc <= sigma_last + inc * (1 + 1e-6)
    assert law.brokenInTension == 1 and law.brokenInShear == 0
    assert not O.interactions[a, b].isReal  # broken and separated: erased


def test_section_and_peak_stresses_are_derived_read_only_values():
    a, b, i = bonded_pair(P.replace(pb_tensile_Pa=1e6, pb_cohesion_Pa=1e12))
    assert i.phys.pbArea == pytest.approx(A, rel=1e-15)
    with pytest.raises(AttributeError):
        i.phys.pbSigmaMax = 1.0
    # Tension then bending, each alone and exact: sigma = -Fn/A, then + |Mb| R / I.
    d = 1e-8
    move(b, vel=(d / (100 * O.dt), 0, 0), steps=100)
    assert i.phys.pbSigmaMax == pytest.approx(P.pb_kn_Pa_m * d, rel=EXACT)
    assert i.phys.pbTauMax == 0
    s = O.bodies[b].state
    s.vel, s.angVel = (0, 0, 0), (0, 0, 1e-6 / (100 * O.dt))
    for _ in range(100):
        O.step()
    mb = i.phys.pbBendingMoment.norm()
    assert mb > 0
    assert i.phys.pbSigmaMax == pytest.approx(-i.phys.pbNormalForce / A + mb * RB / I, rel=EXACT)
    # Broken (in tension, then erased as the gap opens; the physics object is kept here):
    # loads and hence peak stresses vanish, the section stays on record.
    phys = i.phys
    _load_until_break(i, b, vel=(1e-3 * 1e6 / (P.pb_kn_Pa_m * O.dt), 0, 0))
    assert phys.pbState == 1 and phys.pbSigmaMax == 0 and phys.pbTauMax == 0
    assert phys.pbArea == pytest.approx(A, rel=1e-15)
    # its stiffness is the linear part's alone again, bending and twisting stiffness none
    assert phys.kn == pytest.approx(P.kn_N_m / 2, rel=1e-12) and phys.linearKn == phys.kn
    assert phys.ks == pytest.approx(P.ks_N_m / 2, rel=1e-12) and phys.linearKs == phys.ks
    assert phys.kr == 0 and phys.ktw == 0


@pytest.mark.parametrize("phi_deg, sigma_n", [(0.0, 0.0), (0.0, 2e6), (30.0, 2e6)])
def test_shear_failure_with_and_without_compression(phi_deg, sigma_n):
    c = 1e6
    a, b, i = bonded_pair(P.replace(pb_tensile_Pa=1e12, pb_cohesion_Pa=c,
                                    pb_friction_angle_rad=math.radians(phi_deg)))
    law = O.engines[2].lawDispatcher.functors[0]
    if sigma_n:
        d = sigma_n / P.pb_kn_Pa_m
        move(b, vel=(-d / (100 * O.dt), 0, 0), steps=100)
        assert i.phys.pbNormalForce / A == pytest.approx(sigma_n, rel=EXACT)
    nominal = c + sigma_n * math.tan(math.radians(phi_deg))
    inc = 1e-3 * nominal
    v = inc / (P.pb_ks_Pa_m * O.dt)
    _, tau_last, fn = _load_until_break(i, b, vel=(0, v, 0))
    # Shearing by delta also stretches the bond by delta^2 / (2 d) (second order), which
    # changes the normal stress by up to ~1 % before failure: the strength is checked
    # against the compressive stress the bond actually carries at failure.
    assert fn / A == pytest.approx(sigma_n, abs=0.01 * sigma_n + 1e4)
    strength = c + (fn / A) * math.tan(math.radians(phi_deg))
    assert tau_last < strength * (1 + 1e-6) <= (tau_last + inc) * (1 + 2e-6)
    assert law.brokenInShear == 1 and law.brokenInTension == 0


def test_bending_failure_with_moment_factor_below_one():
    sc, beta = 1e6, 0.5
    a, b, i = bonded_pair(P.replace(pb_tensile_Pa=sc, pb_cohesion_Pa=1e12, pb_moment_factor=beta))
    law = O.engines[2].lawDispatcher.functors[0]
    m_star = sc * I / (beta * RB)           # pure-bending moment at failure
    dphi = 1e-3 * m_star / (P.pb_kn_Pa_m * I)
    s = O.bodies[b].state
    s.angVel = (0, 0, dphi / O.dt)
    last_m = None
    for _ in range(20000):
        O.step()
        if not O.interactions[a, b].isReal or i.phys.pbState != 3:
            break
        last_m = i.phys.pbBendingMoment.norm()
    assert law.brokenInTension == 1
    step_m = P.pb_kn_Pa_m * I * dphi
    assert last_m < m_star * (1 + 1e-6) <= (last_m + step_m) * (1 + 1e-6)


def test_bonding_across_a_gap_and_bond_persistence():
    a, b = two_spheres(R, R, gap=GAP)
    O.step()
    assert not O.interactions.has(a, b) or not O.interactions[a, b].isReal  # no contact
    O.reset()
    a, b = two_spheres(R, R, gap=GAP)
    assert bonds.bond_all(gap_factor=1.1) == 1
    i = O.interactions[a, b]
    assert i.phys.pbRadius == pytest.approx(RB, rel=1e-15)
    d = 1e-6
    move(b, vel=(d / (100 * O.dt), 0, 0), steps=100)   # pull further apart
    assert O.interactions[a, b].isReal
    assert i.phys.pbNormalForce == pytest.approx(-P.pb_kn_Pa_m * A * d, rel=EXACT)


def test_set_bonds_now_acts_during_one_step_only():
    # three touching spheres in a row; the third pair is brought into contact after bonding
    a, b = two_spheres(R, R, gap=-1e-7)
    ip2 = bonds.labelled("ip2pb")
    ip2.setBondsNow = True
    O.step()
    assert O.interactions[a, b].phys.pbState == 3 and ip2.bondingIter == O.iter - 1
    O.step()                                # the next step turns it off
    assert not ip2.setBondsNow and ip2.bondingIter == -1
    c = O.bodies.append(utils.sphere((4 * R - 2e-7, 0, 0), R, material=O.bodies[b].material))
    O.bodies[c].state.blockedDOFs = "xyzXYZ"
    O.step()
    assert O.interactions[b, c].isReal and O.interactions[b, c].phys.pbState == 0   # not bonded


def test_set_bonds_now_turned_off_by_hand_and_on_again():
    a, b = two_spheres(R, R, gap=-1e-7)
    ip2 = bonds.labelled("ip2pb")
    ip2.setBondsNow = True
    O.step()
    ip2.setBondsNow = False                 # by hand, before it turned itself off
    O.run(3, True)
    assert ip2.bondingIter == -1
    c = O.bodies.append(utils.sphere((4 * R - 2e-7, 0, 0), R, material=O.bodies[b].material))
    O.bodies[c].state.blockedDOFs = "xyzXYZ"
    O.step()
    assert O.interactions[b, c].phys.pbState == 0
    ip2.setBondsNow = True                  # a later request is honoured
    O.step()
    assert O.interactions[b, c].phys.pbState == 3 and O.interactions[a, b].phys.pbState == 3


def test_unbonded_contact_is_erased_on_separation():
    a, b = two_spheres(R, R, gap=-1e-6, params=P.replace(pb_kn_Pa_m=0.0))
    assert bonds.bond_all() == 0          # a body whose pbKn is 0 never bonds
    i = O.interactions[a, b]
    assert i.isReal and i.phys.pbState == 0
    move(b, vel=(2e-6 / (10 * O.dt), 0, 0), steps=10)
    O.step()
    assert not O.interactions.has(a, b) or not O.interactions[a, b].isReal


def test_undamped_oscillator_conserves_energy():
    a, b = two_spheres(R, R, gap=GAP, dt_factor=0.02)
    assert bonds.bond_all(gap_factor=1.1) == 1
    i = O.interactions[a, b]
    s = O.bodies[b].state
    s.blockedDOFs = ""
    k = P.pb_kn_Pa_m * A
    omega = math.sqrt(k / s.mass)
    s.vel = Vector3(1e-4, 3e-5, -2e-5)      # axial amplitude ~ 1e-4 / omega << gap
    s.angVel = Vector3(0.5, -0.3, 0.4)
    ph = i.phys

    def energy(v_mid, w_mid):
        e_bond = (ph.pbNormalForce ** 2 / (2 * ph.pbKn * A) + ph.pbShearForce.squaredNorm() / (2 * ph.pbKs * A)
                  + ph.pbTwistMoment ** 2 / (2 * ph.pbKs * J) + ph.pbBendingMoment.squaredNorm() / (2 * ph.pbKn * I))
        return 0.5 * s.mass * v_mid.squaredNorm() + 0.5 * s.inertia[0] * w_mid.squaredNorm() + e_bond

    period = 2 * math.pi / omega
    steps = int(100 * period / O.dt)
    energies = []
    v_old, w_old = Vector3(s.vel), Vector3(s.angVel)
    for _ in range(steps):
        O.step()
        energies.append(energy(0.5 * (v_old + s.vel), 0.5 * (w_old + s.angVel)))
        v_old, w_old = Vector3(s.vel), Vector3(s.angVel)
    e0 = energies[0]
    spread = (max(energies) - min(energies)) / e0
    n10 = len(energies) // 10
    drift = abs(sum(energies[-n10:]) / n10 - sum(energies[:n10]) / n10) / e0
    print(f"oscillator: {steps} steps, energy spread {spread:.2e}, drift {drift:.2e}")
    # Leapfrog: bounded fluctuation O((omega dt)^2) with omega dt <= 0.02 x sqrt(2); no drift.
    assert spread < 2e-3
    assert drift < 1e-4


@pytest.mark.parametrize("name, value", [
    ("pbRadiusMultiplier", 0.0), ("pbRadiusMultiplier", -0.5), ("kn", -1.0), ("pbKs", -1.0),
    ("pbTensileStrength", -1.0), ("pbCohesion", -2.0), ("pbMomentFactor", 1.5),
    ("pbMomentFactor", -0.1), ("pbFrictionAngle", math.pi / 2), ("frictionAngle", math.radians(95)),
    ("normalDampingRatio", -0.1), ("normalDampingRatio", 1.5), ("shearDampingRatio", -1e-3),
])
def test_bad_parameters_are_rejected_with_their_value(name, value):
    with pytest.raises(ValueError, match=name + r" = "):
        ParallelBondMat(**{name: value})
    m = ParallelBondMat()
    with pytest.raises(ValueError, match=name + r" = "):
        setattr(m, name, value)


def test_save_and_load_mid_run_resumes_identically(tmp_path):
    from yade_geogrid.procedures import beam
    ids = beam.build_cantilever(6, R)
    O.engines = bonds.engines(damping=0.0)
    O.dt = 1e-7
    bonds.bond_all()
    O.forces.setPermF(ids[-1], (0, 0, -1e-3))
    O.run(500, True)
    f = str(tmp_path / "mid.yade.gz")
    O.save(f)
    O.run(500, True)
    ref = [(i.phys.pbState, i.phys.pbNormalForce, Vector3(i.phys.pbShearForce), i.phys.pbTwistMoment,
            Vector3(i.phys.pbBendingMoment)) for i in O.interactions]
    O.load(f)
    O.forces.setPermF(ids[-1], (0, 0, -1e-3))   # permanent forces are not part of the saved scene
    O.run(500, True)
    got = [(i.phys.pbState, i.phys.pbNormalForce, Vector3(i.phys.pbShearForce), i.phys.pbTwistMoment,
            Vector3(i.phys.pbBendingMoment)) for i in O.interactions]
    assert len(got) == len(ref) == 6
    for r, g in zip(ref, got):
        assert g[0] == r[0] == 3
        assert g[1] == r[1] and g[3] == r[3]
        assert (g[2] - r[2]).norm() == 0 and (g[4] - r[4]).norm() == 0


# ---- the dashpots of the linear part ----

def impact(restitution, mass_ratio=4.0, steps_per_period=800, wall=False, shear_ratio=0.0):
    """A head-on impact of two grains (2 mm and 2 mm x mass_ratio^(1/3) radius, or one
    grain on a fixed box) at 0.1 m/s, with the normal dashpot of `restitution`, gravity off.
    Returns (rebound speed / impact speed, the time step over the contact period, the ratio)."""
    zeta = materials.damping_ratio(restitution)
    p = materials.SUBBALLAST.replace(kn_N_m=2e6, ks_N_m=1e6, friction=0.5, damping_ratio_normal=zeta,
                                     damping_ratio_shear=shear_ratio)
    mat = O.materials.append(materials.make_material(p))
    r1, r2 = 2e-3, 2e-3 * mass_ratio ** (1 / 3)
    if wall:
        a = O.bodies.append(utils.box((0, 0, 0), (5e-3, 5e-3, 1e-3), fixed=True, material=mat))
        b = O.bodies.append(utils.sphere((0, 0, 1e-3 + r2 + 1e-4), r2, material=mat))
        O.bodies[b].state.vel = (0, 0, -0.1)
        axis = 2
    else:
        a = O.bodies.append(utils.sphere((0, 0, 0), r1, material=mat))
        b = O.bodies.append(utils.sphere((r1 + r2 + 1e-4, 0, 0), r2, material=mat))
        O.bodies[b].state.vel = (-0.1, 0, 0)
        axis = 0
    O.engines = bonds.engines()
    m1 = math.inf if wall else O.bodies[a].state.mass
    m2 = O.bodies[b].state.mass
    m = m2 if wall else m1 * m2 / (m1 + m2)
    k = 1e6   # two bodies of kn = 2e6 N/m in series
    period = 2 * math.pi * math.sqrt(m / k)
    O.dt = period / steps_per_period
    while True:
        O.step()
        rel = O.bodies[b].state.vel[axis] - (0 if wall else O.bodies[a].state.vel[axis])
        touching = O.interactions.has(a, b) and O.interactions[a, b].isReal
        if rel > 0 and not touching and O.iter > 10:
            break
        if O.iter > 100 * steps_per_period:
            raise RuntimeError("no rebound")
    return rel / 0.1, zeta, m


@pytest.mark.parametrize("e", [0.9, 0.5, 0.2])
def test_dashpot_rebound_speed_ratio_equals_the_restitution(e):
    # Tolerance: the contact ends between two steps, where the dashpot force is about
    # 2 zeta omega m e v0; one step of it misplaced changes the rebound by up to
    # 4 pi zeta e v0 / N at N steps per contact period (the kernel test shows the bound).
    n = 800
    ratio, zeta, m = impact(e, steps_per_period=n)
    assert ratio == pytest.approx(e, rel=4 * math.pi * zeta / n)
    assert not any(i.isReal for i in O.interactions)   # separated


def test_dashpot_on_a_fixed_wall_uses_the_grain_mass():
    ratio, zeta, m = impact(0.5, wall=True, steps_per_period=800)
    assert ratio == pytest.approx(0.5, rel=4 * math.pi * zeta / 800)


def test_dashpot_settings_and_effective_mass_survive_save_and_load(tmp_path):
    zeta = materials.damping_ratio(0.5)
    p = materials.SUBBALLAST.replace(kn_N_m=2e6, ks_N_m=1e6, damping_ratio_normal=zeta, damping_ratio_shear=0.1)
    mat = O.materials.append(materials.make_material(p))
    c, _ = O.bodies.appendClumped([utils.sphere((0, 0, 0), 2e-3, material=mat), utils.sphere((2e-3, 0, 0), 2e-3, material=mat)])
    s = O.bodies.append(utils.sphere((1e-3, 0, 3.8e-3), 2e-3, material=mat))   # touches both members
    O.engines = bonds.engines()
    O.dt = 1e-7
    O.step()
    inter = [i for i in O.interactions if i.isReal]
    assert len(inter) == 2
    mc, ms = O.bodies[c].state.mass, O.bodies[s].state.mass
    for i in inter:   # a clump member counts with its clump's mass
        assert i.phys.effectiveMass == pytest.approx(mc * ms / (mc + ms), rel=1e-12)
        assert i.phys.normalDampingRatio == pytest.approx(zeta) and i.phys.shearDampingRatio == pytest.approx(0.1)
    O.bodies[s].state.mass = 2 * ms   # a mass change, then the refresh
    assert bonds.refresh_effective_masses() == 2
    assert inter[0].phys.effectiveMass == pytest.approx(mc * 2 * ms / (mc + 2 * ms), rel=1e-12)
    f = str(tmp_path / "dashpot.yade.gz")
    O.save(f)
    O.load(f)
    i = [i for i in O.interactions if i.isReal][0]
    assert i.phys.normalDampingRatio == pytest.approx(zeta) and i.phys.effectiveMass == pytest.approx(mc * 2 * ms / (mc + 2 * ms))
    m = O.materials[mat]
    assert m.normalDampingRatio == pytest.approx(zeta) and m.shearDampingRatio == pytest.approx(0.1)


def test_restitution_out_of_range_is_refused_with_its_value():
    for bad in (0.0, -0.2, 1.5):
        with pytest.raises(ValueError, match=f"restitution = {bad} is invalid"):
            materials.damping_ratio(bad)
    assert materials.restitution(materials.damping_ratio(0.3)) == pytest.approx(0.3, rel=1e-12)
    assert materials.critical_step_factor(0.1) == pytest.approx(math.sqrt(1.01) - 0.1)
