"""A cantilever of bonded spheres under an end load, and its discrete beam solution.

A straight chain of n+1 equal spheres (radius r, centres 2r apart along +x) is joined by n
parallel bonds. Sphere 0 is clamped (all six degrees of freedom blocked); a transverse load P
(along -z) acts on the centre of sphere n.

Discrete Euler-Bernoulli solution (small deflection). Cut the chain at the contact point of
bond i (between spheres i-1 and i, at x = (2i - 1) r): the part beyond carries the shear force
P and the bending moment M_i = P (n - i + 1/2) L, with L = 2r. Each bond is a rotational
spring k_b = kn_bar * I and a shear spring k_s = ks_bar * A, so the relative rotation at bond
i is M_i / k_b and the relative shear displacement is P / k_s. With theta_0 = 0 the rotation of
sphere i is theta_i = sum_{j<=i} M_j / k_b, and the shear displacement at the contact,
(w_i - w_{i-1}) - r (theta_i + theta_{i-1}), equals P / k_s, so

    w_n = sum_{i=1..n} [ P / k_s + r (theta_i + theta_{i-1}) ].

As n grows this tends to the continuum cantilever P l^3 / (3 EI) + P l / (GA) with l = nL,
EI = k_b L and GA = k_s L (the printed "continuum" value).
"""
import math
from dataclasses import dataclass

from yade import O, utils

from ..scene import bonds, materials


@dataclass(frozen=True)
class BeamSolution:
    tip_deflection_m: float          # discrete solution
    continuum_deflection_m: float    # Euler-Bernoulli + shear (Timoshenko) continuum limit
    tip_rotation_rad: float


def discrete_cantilever(n_bonds, radius_m, pb_kn_Pa_m, pb_ks_Pa_m, radius_multiplier, load_N):
    """Tip deflection and rotation of the bonded-sphere cantilever (see module docstring)."""
    if n_bonds < 1:
        raise ValueError(f"n_bonds = {n_bonds} is invalid: expected >= 1")
    R = radius_multiplier * radius_m
    A, I = math.pi * R ** 2, math.pi * R ** 4 / 4
    kb, ks, L = pb_kn_Pa_m * I, pb_ks_Pa_m * A, 2 * radius_m
    theta = [0.0]
    for i in range(1, n_bonds + 1):
        theta.append(theta[-1] + load_N * (n_bonds - i + 0.5) * L / kb)
    w = sum(load_N / ks + radius_m * (theta[i] + theta[i - 1]) for i in range(1, n_bonds + 1))
    ell = n_bonds * L
    cont = load_N * ell ** 3 / (3 * kb * L) + load_N * ell / (ks * L)
    return BeamSolution(w, cont, theta[-1])


def build_cantilever(n_bonds, radius_m, params=materials.GEOGRID):
    """Chain of n_bonds+1 bonded spheres along +x with sphere 0 clamped. Returns the ids."""
    mat = O.materials.append(materials.make_material(params, label="beam"))
    ids = [O.bodies.append(utils.sphere((2 * radius_m * i, 0, 0), radius_m, material=mat))
           for i in range(n_bonds + 1)]
    O.bodies[ids[0]].state.blockedDOFs = "xyzXYZ"
    return ids


@dataclass(frozen=True)
class CantileverResult:
    dem_tip_deflection_m: float
    theory: BeamSolution
    steps: int
    seconds: float

    @property
    def relative_error(self):
        return abs(self.dem_tip_deflection_m - self.theory.tip_deflection_m) / self.theory.tip_deflection_m


def run_cantilever(n_bonds=10, radius_m=1e-3, tip_deflection_ratio=5e-3, params=materials.GEOGRID,
                   damping=0.4, tolerance=1e-7, max_steps=2_000_000, progress=None):
    """Load a bonded-sphere cantilever at its tip and relax it to static equilibrium.

    The load is chosen so that the theoretical tip deflection is `tip_deflection_ratio` times
    the beam length (small-deflection regime). Local damping only removes kinetic energy; it
    does not change the static solution. The run stops when the tip deflection changes by
    less than `tolerance` (relative) over 2,000 steps. Returns a CantileverResult.
    """
    import time
    O.reset()
    ids = build_cantilever(n_bonds, radius_m, params)
    O.engines = bonds.engines(damping=damping)
    unit = discrete_cantilever(n_bonds, radius_m, params.pb_kn_Pa_m, params.pb_ks_Pa_m,
                               params.pb_radius_multiplier, 1.0)
    load = tip_deflection_ratio * 2 * radius_m * n_bonds / unit.tip_deflection_m
    theory = discrete_cantilever(n_bonds, radius_m, params.pb_kn_Pa_m, params.pb_ks_Pa_m,
                                 params.pb_radius_multiplier, load)
    m = O.bodies[ids[-1]].state.mass
    Rb = params.pb_radius_multiplier * radius_m
    k_axial = params.pb_kn_Pa_m * math.pi * Rb ** 2
    # Rotational mode: sphere inertia 0.4 m r^2 against k_bar_n I (stiffest of the two).
    k_rot = params.pb_kn_Pa_m * math.pi * Rb ** 4 / 4
    O.dt = 0.2 * min(math.sqrt(m / (2 * k_axial)), math.sqrt(0.4 * m * radius_m ** 2 / (2 * k_rot)))
    assert bonds.bond_all() == n_bonds
    O.forces.setPermF(ids[-1], (0, 0, -load))
    t0, last = time.time(), None
    while O.iter < max_steps:
        O.run(2000, True)
        w = -O.bodies[ids[-1]].state.pos[2]
        if progress:
            progress(O.iter, w)
        if last is not None and abs(w - last) <= tolerance * abs(w):
            break
        last = w
    else:
        raise RuntimeError(f"cantilever did not reach equilibrium in {max_steps} steps")
    return CantileverResult(w, theory, O.iter, time.time() - t0)
