"""Micromechanical parameters of the reproduced study.

Ngo, Indraratna et al., "A study of the geogrid-subballast interface via experimental
evaluation and discrete element modelling", Granular Matter (2017): Table 2 (geogrid) and
Table 3 (subballast). Units are SI throughout (N, m, Pa, kg, rad).
"""
import math
from dataclasses import dataclass, asdict

from yade.wrapper import ParallelBondMat

G = 9.81   # gravitational acceleration [m/s^2]


@dataclass(frozen=True)
class LinearBondParameters:
    """Parameters of one material of the linear + parallel-bond model.

    density_kg_m3      particle density [kg/m^3]
    friction           inter-particle friction coefficient mu [-] (frictionAngle = atan(mu))
    kn_N_m, ks_N_m     linear contact stiffness of one body [N/m]
    pb_kn_Pa_m, pb_ks_Pa_m   parallel-bond stiffness per unit area [Pa/m] (0: never bonds)
    pb_radius_multiplier     lambda, bond radius = lambda * min(R1, R2) [-]
    pb_tensile_Pa, pb_cohesion_Pa   bond strengths [Pa]
    pb_friction_angle_rad    bond friction angle [rad] (0: constant shear strength)
    pb_moment_factor         beta in [0, 1] [-]
    damping_ratio_normal, damping_ratio_shear   critical-damping ratios of the linear part's
                             dashpots [-] (ParallelBondMat.normalDampingRatio, ...; 0: none;
                             damping_ratio(e) gives the ratio of a coefficient of restitution)
    """
    density_kg_m3: float
    friction: float
    kn_N_m: float
    ks_N_m: float
    pb_kn_Pa_m: float = 0.0
    pb_ks_Pa_m: float = 0.0
    pb_radius_multiplier: float = 1.0
    pb_tensile_Pa: float = math.inf
    pb_cohesion_Pa: float = math.inf
    pb_friction_angle_rad: float = 0.0
    pb_moment_factor: float = 1.0
    damping_ratio_normal: float = 0.0
    damping_ratio_shear: float = 0.0

    def replace(self, **changes):
        """A copy with some fields changed (e.g. a calibrated stiffness)."""
        d = asdict(self)
        unknown = set(changes) - set(d)
        if unknown:
            raise TypeError(f"unknown parameter(s) {sorted(unknown)}; valid: {sorted(d)}")
        d.update(changes)
        return LinearBondParameters(**d)


# Table 2: geogrid. 6.27e7 kPa/m = 6.27e10 Pa/m; 297 MPa = 2.97e8 Pa.
GEOGRID = LinearBondParameters(density_kg_m3=972.0, friction=0.47, kn_N_m=5.91e6, ks_N_m=5.91e6,
                               pb_kn_Pa_m=6.27e10, pb_ks_Pa_m=6.27e10, pb_radius_multiplier=0.5,
                               pb_tensile_Pa=2.97e8, pb_cohesion_Pa=2.97e8)
# Table 3: subballast grains (mu = 0.85 from the paper's parametric study at 35 kPa).
SUBBALLAST = LinearBondParameters(density_kg_m3=2350.0, friction=0.85, kn_N_m=4.82e8, ks_N_m=2.41e8)
# Tables 2-3: wall-particle stiffness 3.25e9 N/m (walls are rigid; density unused).
WALL_STIFFNESS_N_M = 3.25e9


def make_material(p: LinearBondParameters, label=""):
    """A ParallelBondMat with the given parameters (ValueError on a bad value)."""
    return ParallelBondMat(density=p.density_kg_m3, frictionAngle=math.atan(p.friction),
                           kn=p.kn_N_m, ks=p.ks_N_m, pbKn=p.pb_kn_Pa_m, pbKs=p.pb_ks_Pa_m,
                           pbRadiusMultiplier=p.pb_radius_multiplier,
                           pbTensileStrength=p.pb_tensile_Pa, pbCohesion=p.pb_cohesion_Pa,
                           pbFrictionAngle=p.pb_friction_angle_rad,
                           pbMomentFactor=p.pb_moment_factor, normalDampingRatio=p.damping_ratio_normal,
                           shearDampingRatio=p.damping_ratio_shear, label=label)


def damping_ratio(restitution):
    """The critical-damping ratio of a linear spring-dashpot contact whose head-on impacts
    rebound with `restitution` e in (0, 1]: zeta = -ln e / sqrt(pi^2 + ln^2 e)."""
    if not 0 < restitution <= 1:
        raise ValueError(f"restitution = {restitution} is invalid: expected a coefficient of restitution in (0, 1]")
    ln = math.log(restitution)
    return -ln / math.sqrt(math.pi ** 2 + ln ** 2)


def restitution(damping_ratio):
    """The coefficient of restitution of a head-on impact on a linear spring-dashpot contact
    of critical-damping ratio zeta: exp(-pi zeta / sqrt(1 - zeta^2)), 0 for zeta >= 1."""
    if not damping_ratio >= 0:
        raise ValueError(f"damping ratio = {damping_ratio} is invalid: expected a critical-damping ratio >= 0")
    return math.exp(-math.pi * damping_ratio / math.sqrt(1 - damping_ratio ** 2)) if damping_ratio < 1 else 0.0


def critical_step_factor(damping_ratio):
    """Critical time step of a spring-dashpot contact relative to the undamped one under
    central differences (leapfrog): sqrt(1 + zeta^2) - zeta."""
    return math.sqrt(1 + damping_ratio ** 2) - damping_ratio
