"""The subballast sample's grains: the sample presets (grading, clump resolution, the
preparation's settings and levers), the grains as clumps in a YADE scene with exact mass
properties, the sample's measures (unbalanced force, kinetic energy, unit weight, sieve
table) and saving and loading a prepared sample. The preparation itself is
preparation.build_sample; docs/method.md ("The preparation, stage by stage, and why")
gives each stage and setting its reasons."""
import json
import math
import os
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from ..geometry import clumps, gradation
from ..scene import materials
from ..scene.levers import true_masses
from ..scene.masks import GRAIN_MASK  # noqa: F401  (the grains' groupMask)
from ..scene.materials import G
TARGET_UNIT_WEIGHT_KN_M3 = 18.5


def contact_stiffness_factor(p: "SamplePreset", stress_Pa):
    """The factor on Tables 2-3's linear contact stiffness (grains, walls, grid contacts; never
    the bonds) at normal stress `stress_Pa` [Pa]: with a stiffness number kappa, the factor
    that makes a grain-grain contact's kn (the two grains' in series) equal kappa x sigma x
    d50; without one, p.stiffness_factor whatever the stress."""
    if p.stiffness_number is None:
        return p.stiffness_factor
    contact_kn = p.params.kn_N_m / 2     # two grains of Table 3 in series
    return p.stiffness_number * stress_Pa * (p.curve.size_at(50) / 1000) / contact_kn


@dataclass(frozen=True)
class SamplePreset:
    """What a sample is made of and how it is prepared."""
    name: str
    curve: gradation.Gradation
    spheres_per_clump: Optional[int]  # None: every sphere of each template (25-50)
    description: str
    fill_solid_fraction: float = 0.60
    start_scale: float = 0.6
    growth_steps: int = 4000            # steps over which the grains grow from start_scale to 1
    growth_interval: int = 5            # steps between growth increments
    quench_interval: int = 50           # growth: grain velocities zeroed this often
    compaction_stress_Pa: float = 20e3
    plate_velocity_m_s: float = 0.5     # speed cap of the plate's servo during growth and compaction
    settle_drift: float = 1e-4          # compaction ends when the plate moves < this x H per 1000 steps,
    compaction_max_steps: int = 3000    # or after this many steps
    relax_unbalanced: float = 0.02      # relaxation: clumps' unbalanced-force ratio below this, and
    relax_tolerance: float = 0.02       # ... mean boundary stress steady within this fraction,
    relax_checks: int = 2               # ... at this many successive checks 500 steps apart
    relax_max_steps: int = 100_000
    damping: float = 0.7
    growth_plate: str = "lid"           # growth: plate held until loaded to the compaction stress ("lid") or servo from the start
    prep_stiffness_factor: float = 1e-3  # contact stiffness x this during growth and compaction (see the module doc)
    stiffness_factor: float = 1.0       # contact stiffness x this from the restore on, shear included (see the module doc)
    guard_settle_max_steps: int = 20_000  # with a grid: steps allowed for the upper layer to settle once the guards are out
    grid_mass_scale: Optional[float] = None  # with a grid: mass x this from its release on (None: the rule in the module doc)
    shear_inertial_number: float = 1e-3  # the shear velocity's inertial number (shearing.quasi_static_velocity)
    shear_damping: float = 0.0          # NewtonIntegrator's local damping while shearing (see the module doc)
    restore_steps: int = 300            # steps per doubling while the stiffness is brought back
    params: materials.LinearBondParameters = materials.SUBBALLAST
    stiffness_number: Optional[float] = None  # kappa = kn / (sigma_n d50) of a grain contact at every sigma_n, the compaction stress's from the restore on (None: stiffness_factor)
    contact_damping_ratio: float = 0.0  # critical-damping ratio of the grains' normal contact dashpots from the consolidation on
    contact_damping_ratio_shear: float = 0.0  # ... of their shear dashpots
    small_grain_mass_scaling: bool = False  # grains finer than d50: mass and inertia x (d50 / d)^3 from the preparation's restore on, weight true

    def __post_init__(self):
        if self.growth_plate not in ("lid", "servo"):
            raise ValueError(f"SamplePreset.growth_plate = {self.growth_plate!r} is invalid: expected 'lid' or 'servo'")
        for k in ("fill_solid_fraction", "start_scale"):
            if not 0 < getattr(self, k) < 1:
                raise ValueError(f"SamplePreset.{k} = {getattr(self, k)} is invalid: expected 0 < value < 1")
        for k in ("damping", "shear_damping"):
            if not 0 <= getattr(self, k) < 1:
                raise ValueError(f"SamplePreset.{k} = {getattr(self, k)} is invalid: expected 0 <= damping < 1")
        if not 0 < self.shear_inertial_number < 1:
            raise ValueError(f"SamplePreset.shear_inertial_number = {self.shear_inertial_number} is invalid: expected "
                             "0 < I < 1")
        if not self.compaction_stress_Pa > 0:
            raise ValueError(f"SamplePreset.compaction_stress_Pa = {self.compaction_stress_Pa} is invalid: expected a "
                             "compressive stress > 0 Pa")
        if self.stiffness_number is not None and not self.stiffness_number > 0:
            raise ValueError(f"SamplePreset.stiffness_number = {self.stiffness_number} is invalid: expected None or a "
                             "stiffness number kn / (sigma_n d50) > 0 (1e4 or more: the rigid-grain regime)")
        for k in ("contact_damping_ratio", "contact_damping_ratio_shear"):
            if not 0 <= getattr(self, k) <= 1:
                raise ValueError(f"SamplePreset.{k} = {getattr(self, k)} is invalid: expected a critical-damping ratio in [0, 1]")
        if self.stiffness_number is not None and not self.prep_stiffness_factor <= contact_stiffness_factor(self, self.compaction_stress_Pa):
            raise ValueError(f"SamplePreset.prep_stiffness_factor = {self.prep_stiffness_factor} is invalid: expected at most "
                             f"the stiffness number's factor at the compaction stress, "
                             f"{contact_stiffness_factor(self, self.compaction_stress_Pa):.4g}")
        if not 0 < self.prep_stiffness_factor <= self.stiffness_factor <= 1:
            raise ValueError(f"SamplePreset.prep_stiffness_factor = {self.prep_stiffness_factor}, stiffness_factor = "
                             f"{self.stiffness_factor} are invalid: expected 0 < prep_stiffness_factor <= "
                             "stiffness_factor <= 1")
        if self.grid_mass_scale is not None and not self.grid_mass_scale >= 1:
            raise ValueError(f"SamplePreset.grid_mass_scale = {self.grid_mass_scale} is invalid: expected None "
                             "(the time-step rule) or a factor >= 1")
        if self.quench_interval < 0:
            raise ValueError(f"SamplePreset.quench_interval = {self.quench_interval} is invalid: expected >= 0 (0: never)")
        for k in ("growth_steps", "growth_interval", "compaction_max_steps", "relax_max_steps", "restore_steps",
                  "guard_settle_max_steps"):
            if getattr(self, k) < 1:
                raise ValueError(f"SamplePreset.{k} = {getattr(self, k)} is invalid: expected an integer >= 1")


PRESETS = {
    "paper": SamplePreset(
        "paper", gradation.truncated_curve(), None,
        "the paper's grains: 2.5-19 mm on the truncated lab curve, 25-50 spheres per clump"),
    "quick": SamplePreset(
        "quick", gradation.truncated_curve().scaled(4.0, d_max_mm=50.0), 6,
        "coarsened: the truncated curve with every size x4 (10-50 mm, cut at 50 mm), "
        "the first 6 spheres of each template", restore_steps=200, stiffness_factor=0.1),
    # the quick preset's method with grains coarsened less, so that the grids' apertures keep
    # the ratios to the grains that interlocking depends on: aperture / d50 = 2.8 / 4.5 / 2.6
    # (BG1 / BG2 / TG3, against 5.4 / 8.8 / 5.0 at the paper's sizes and 1.7 / 2.7 / 1.5 in
    # the quick preset) and every grain's sieve size below the smallest aperture (TG3's 37 mm)
    "interface": SamplePreset(
        "interface", gradation.truncated_curve().scaled(2.0, d_max_mm=36.0), 6,
        "coarsened for the grid interface: the truncated curve with every size x2 (5-36 mm, cut at "
        "36 mm, below the smallest aperture), the first 6 spheres of each template",
        restore_steps=200, stiffness_factor=0.1),
}


def preset(name):
    if name not in PRESETS:
        raise ValueError(f"preset {name!r} is unknown: expected one of {', '.join(sorted(PRESETS))}")
    return PRESETS[name]


def create_clumps(grains, shapes, placements, scale, material, params):
    """Clumps in the scene at `scale` x their size with exact mass properties. Returns
    (clump ids, member ids per clump)."""
    from yade import O, Quaternion, Vector3, Matrix3, utils
    from yade.wrapper import ClumpInertia
    rho = params.density_kg_m3
    cids, members = [], []
    for g, (c, rot) in zip(grains, placements):
        s = shapes[g.shape]
        d = g.size_m * scale
        pos = c[None, :] + (s.centres * d) @ rot.T
        bodies = [utils.sphere(tuple(p), float(r * d), material=material) for p, r in zip(pos, s.radii)]
        for b in bodies:
            b.groupMask = GRAIN_MASK
        cid, ids = O.bodies.appendClumped(bodies, discretization=0)
        frame = rot @ s.frame
        m = Matrix3(*frame.ravel())
        ClumpInertia.set(cid, Vector3(*c), Quaternion(m), rho * s.volume * d ** 3,
                         Vector3(*(rho * s.principal_inertia * d ** 5)))
        cids.append(cid)
        members.append(ids)
    return cids, members


@dataclass
class Sample:
    """A prepared sample: the box, its grains and what was measured."""
    preset: str
    seed: int
    clump_ids: list
    sizes_m: list
    shapes: list
    n_spheres: int
    summary: dict = field(default_factory=dict)
    box: object = field(default=None, repr=False, compare=False)    # the ShearBox it is in (preparation)
    grid: object = field(default=None, repr=False, compare=False)   # its grids.Installation, if any


def check_calm(ids, stage, max_speed_m_s=20.0):
    """Raise if any body's speed is not finite or above max_speed_m_s, or its angular velocity
    is not finite: the stage blew up (growth is brisk by design; grains of a few m/s are
    damped out in the next stages). A grain whose rotation alone has gone non-finite keeps a
    finite position while its members' positions do not, and their bounds then upset the
    collider's sorted lists, so that contacts are missed."""
    from yade import O
    broken = [i for i in ids if not math.isfinite(O.bodies[i].state.angVel.norm())]
    if broken:
        raise RuntimeError(f"{stage}: {len(broken)} grains have a non-finite angular velocity (e.g. #{broken[0]}, "
                           f"angular velocity {O.bodies[broken[0]].state.angVel}): the stage was unstable")
    fast = [i for i in ids if not math.isfinite(O.bodies[i].state.vel.norm()) or O.bodies[i].state.vel.norm() > max_speed_m_s]
    if fast:
        v = O.bodies[fast[0]].state.vel.norm()
        raise RuntimeError(f"{stage}: {len(fast)} grains move faster than {max_speed_m_s} m/s (e.g. #{fast[0]} at {v:.3g} m/s): "
                           "the stage was unstable; use more growth_steps")
    return True


def clump_resultants(clump_ids, gravity=(0, 0, -G)):
    """The resultant force on each clump [N, Vector3]: its members' contact forces of the last
    step plus its weight, the true one for a mass-scaled grain (true_masses)."""
    from yade import O, Vector3
    gv = Vector3(*gravity)
    f = O.forces.f
    weight = true_masses()
    return [sum((f(m) for m in O.bodies[c].shape.members.keys()), Vector3(0, 0, 0))
            + weight.get(c, O.bodies[c].state.mass) * gv for c in clump_ids]


def unbalanced_force_ratio(clump_ids, gravity=(0, 0, -G)):
    """Mean |resultant force| on the clumps (their members' contact forces plus weight) over the
    mean contact-force magnitude over the contacts that touch a grain (a geogrid's bonds, which
    carry no force in a stress-free sheet, and wall-grid contacts are left out). (YADE's
    utils.unbalancedForce() counts a clump's weight alone when it is called between steps, as
    the clump's own force slot is then empty, and averages over every interaction.)"""
    from yade import O
    res = [r.norm() for r in clump_resultants(clump_ids, gravity)]
    b = O.bodies
    contact = [(I.phys.normalForce + I.phys.shearForce).norm() for I in O.interactions
               if I.isReal and (b[I.id1].isClumpMember or b[I.id2].isClumpMember)]
    mean_contact = sum(contact) / len(contact) if contact else 0.0
    return (sum(res) / len(res)) / mean_contact if mean_contact > 0 else math.inf


def kinetic_energy(clump_ids):
    """Translational and rotational kinetic energy of the clumps [J] (principal frame)."""
    from yade import O
    e = 0.0
    for c in clump_ids:
        st = O.bodies[c].state
        w = st.ori.conjugate() * st.angVel  # spin in the principal frame
        e += 0.5 * st.mass * st.vel.squaredNorm() + 0.5 * sum(st.inertia[k] * w[k] ** 2 for k in range(3))
    return e


def unit_weight(box, clump_ids):
    """(unit weight [kN/m^3], porosity [-], sample height [m]) from the clumps' masses and the
    plate's position: gamma = M g / (L W H), n = 1 - (M / rho) / (L W H)."""
    from yade import O
    g = box.geometry
    h = box.plate_bottom_z()
    mass = sum(O.bodies[i].state.mass for i in clump_ids)
    rho = O.bodies[O.bodies[clump_ids[0]].shape.members.keys().__iter__().__next__()].material.density
    v = g.length_m * g.width_m * h
    return mass * G / v / 1e3, 1 - mass / rho / v, h


def sieve_sizes_from_scene(clump_ids):
    """Sieve size (intermediate principal dimension) of each clump recomputed from its
    members' current positions and radii."""
    from yade import O
    out = []
    for cid in clump_ids:
        ids = list(O.bodies[cid].shape.members.keys())
        c = np.array([tuple(O.bodies[i].state.pos) for i in ids])
        r = np.array([O.bodies[i].shape.radius for i in ids])
        mp = clumps.union_mass_properties(c, r, columns=60)
        _, axes = mp.principal()
        out.append(sorted(clumps.principal_dimensions(c - mp.centroid, r, axes))[1])
    return np.array(out)


SAMPLE_SCENE = "sample.yade.gz"


def save_sample(box, sample, out_dir):
    """Write the scene (loadable by shearbox.load_scene / load_sample) and the sample's
    description (out_dir/sample.json: clump ids, sieve sizes, shapes, summary)."""
    from . import shearbox as sb
    sb.save_scene(box, os.path.join(out_dir, SAMPLE_SCENE))
    with open(os.path.join(out_dir, "sample.json"), "w") as fh:
        json.dump(dict(preset=sample.preset, seed=sample.seed, clump_ids=sample.clump_ids, sizes_m=sample.sizes_m,
                       shapes=sample.shapes, n_spheres=sample.n_spheres, summary=sample.summary), fh)


def load_sample(out_dir):
    """(ShearBox, Sample) of a sample written by save_sample; the scene becomes current."""
    from . import shearbox as sb
    path = os.path.join(out_dir, "sample.json")
    if not os.path.exists(path):
        raise FileNotFoundError(f"{path} not found: expected a sample directory written by `scripts/geogrid sample`")
    box = sb.load_scene(os.path.join(out_dir, SAMPLE_SCENE))
    with open(path) as fh:
        d = json.load(fh)
    return box, Sample(d["preset"], d["seed"], d["clump_ids"], d["sizes_m"], d["shapes"], d["n_spheres"], d["summary"])


def sieve_rows(sample, curve):
    """Sieve table of a built sample by mass: (sieve [mm], generated [%], target [%])."""
    from yade import O
    masses = [O.bodies[i].state.mass for i in sample.clump_ids]
    sizes = [d * 1000 for d in sample.sizes_m]
    return gradation.sieve_table(sizes, masses, curve, curve.sieves_mm())


def shape_table(spheres_per_clump=None, library=None):
    """Per shape: sphere count, elongation I/L, flatness S/I, Wadell sphericity."""
    lib = clumps.load_library() if library is None else library
    out = []
    for t in lib:
        c, r = t.first(spheres_per_clump)
        d = clumps.describe(c, r)
        out.append(dict(name=t.name, **{k: v for k, v in d.as_dict().items() if k != "dimensions"}))
    return out
