"""The subballast sample: grains of the nine clump shapes sized to the gradation, placed at
random in the split box, compacted and relaxed.

Procedure (the paper's §3.4 steps 2 and 4; the method of compaction is this package's):
1. sizes are drawn so that the sample's mass follows the truncated gradation (gradation.py),
   each grain taking one of the nine shapes at random; the sample's total mass is that of
   the box volume at `fill_solid_fraction` (see below);
2. the grains are placed at random orientations and non-overlapping positions (random
   sequential addition of their bounding spheres) at a reduced scale `start_scale`, in the
   box (below the loading plate, which starts at the box's top);
3. growth: with friction off and the contact stiffness of grains and walls scaled by
   `prep_stiffness_factor` (1e-3, see "Soft preparation" below), the grains are grown
   homothetically (YADE's growParticles, which scales clump members and masses) back to
   their true size over `growth_steps` steps, fast while the grains are loose and slowing
   to zero at full size (the scale follows 1 - (1 - s0)(1 - t/T)^2), under gravity. The
   loading plate is held just above the cloud until the grains load it to
   `compaction_stress_Pa` (`growth_plate = "lid"`), then servo-controlled at that stress
   (growth pauses while the plate stress exceeds five times it; `"servo"`: servo from the
   start); the grains' velocities are zeroed every `quench_interval` steps (0: never; local
   damping acts on forces, so grains thrown apart by the growth would otherwise fly about);
4. compaction: still soft and frictionless (frictionless grains reach their densest
   random state), at the compaction stress, until the plate moves less than
   `settle_drift` x H in 1000 steps or for at most `compaction_max_steps` (the summary
   says which ended it); with a grid (see "Around a grid" below) its guards are then
   removed and the sample compacted again; then Table 3's stiffness (x
   `stiffness_factor`, or that of the preset's `stiffness_number` at the compaction stress,
   see "Shear stiffness") is brought back, doubling every `restore_steps` steps under the
   compaction stress, the finer grains' masses scaled first when the preset's
   `small_grain_mass_scaling` is on (scale_small_grain_masses, weight kept true);
5. friction restored (Table 3: mu = 0.85) on every contact, still under the compaction
   stress, until the plate stops (same drift criterion);
6. relaxation of the locked-in stresses: the sample is cycled under the compaction stress
   (the servo keeps the plate on it; a plate held in place lost the sample wherever it went
   on settling, as it does onto a geogrid) until the clumps' unbalanced-force ratio
   (unbalanced_force_ratio, grain contacts only) is below `relax_unbalanced` (0.02) and the
   mean stress on the box's boundaries (shearbox.boundary_stresses) changed by less than
   `relax_tolerance` (2 %) at `relax_checks` (2) successive checks 500 steps apart.

Around a grid (grid=, a grids.Installation). The grains are placed clear of the guarded slab;
the grid's spheres are held still (not dynamic) through growth and compaction, so that
growParticles leaves them alone and the soft stages keep their long time step; the guards
come out after the compaction and the sample is compacted again (`guard_settle_max_steps`) with
the lower layer, which the guards kept from the plate; the grid is released once the
stiffness is restored (preparation.release_grid): the sheet's spheres at the walls held horizontally,
free vertically (grids.install_in_box), and the mass of every grid sphere scaled by
`grid_mass_scale` with its weight kept true (grids.scale_grid_mass). By default (None) the
scale is (dt_grains / dt_grid)^2, at least 1: the factor that brings the bonded sheet's
critical time step up to the grains' one, so that the light sheet (972 kg/m^3, spheres of
1.5-3 mm, bonds of k_n A ~ 1e5-1e6 N/m) does not set a time step several times shorter than
the grains need. Its effect on the shear result is not measured yet.

Shear stiffness. `stiffness_factor` (paper 1, quick 0.1) scales every linear contact
stiffness (grains, walls, grid-grain; never the bonds) from the restore on, the shear
included: a quasi-static lever (dt ~ 1/sqrt(kn)), chosen so that the stiffness number
kappa = kn / (sigma_n d50) stays above 1e4 (quick: 2.41e7 N/m in series, d50 30 mm, 45 kPa:
kappa = 1.8e4; 6.7 kPa: 1.2e5), where shear strength no longer depends on kn. The quick
preset's grains are in the same rigid-grain regime as the paper's. The shear velocity
follows from the inertial number `shear_inertial_number` (1e-3 for both presets).

Shear damping. NewtonIntegrator's local damping opposes each body's absolute velocity, so
on the grains carried along by the moving half it acts as a drag, which stiffens the sample
against the shear by an amount that grows with the shear rate. Measured in the 60 mm test
box (SMALL preset of tests/py/test_subballast.py, seed 2, the same prepared sample),
tau / sigma_n at 1 mm: with the preparation's 0.7 kept for the shear, 2.75 / 2.18 / 1.81 at
0.017 / 0.005 / 0.0017 m/s; with 0.2, 1.80 / 1.57 at 0.017 / 0.005 m/s; undamped, 1.14 /
0.85 at 0.017 / 0.00425 m/s. Every damping falls towards the same quasi-static limit as the
rate drops (the drag vanishes with the force fluctuations), and the undamped shear is the
nearest to it at every rate, so the shear runs with `shear_damping` = 0 (friction and the
servo dissipate the energy); the preparation and the consolidation keep `damping`. Whether
the undamped test is quasi-static at I = 1e-3 is not settled: over three samples of that box
the rates differ by 5-15 % either way, within its scatter (benchmarks/shear_rate_clumps.py;
see docs/status.md).

Soft preparation. Quasi-static compaction needs a small inertial number, hence a number of
steps proportional to 1 / dt, and the stable dt goes as 1 / sqrt(kn). With kn scaled by
1e-3 the stiffness number kappa = kn / (sigma d) at the 20 kPa compaction stress is still
about 800 for the quick preset's d50 of 30 mm (3,300 for the paper's 7.4 mm): overlaps stay
near 1e-3 d, the rigid-grain regime in which the packing does not depend on kn, and dt is
31.6 times longer. The grains' weight and the unit weight are always the true ones (a preset's
mass scaling of the finer grains starts at the restore, with TrueWeight); Table 3's kn and ks
(x stiffness_factor, or the stiffness number's) are restored before friction is switched on,
and the relaxation and everything after run with them. A preset's levers thus shorten the
relaxation's steps as they do the shear's; a test's own lever settings (campaign.ShearCase)
act from its consolidation on and never change the prepared sample.

Unit weight. The brief's gamma_d = 18.5 kN/m^3 with Table 3's solid density 2350 kg/m^3
means a solid fraction of 18.5e3 / (2350 x 9.81) = 0.80, which no packing of these grains
(truncated at 2.5 mm, no fines) reaches: random packings of angular grains stay near 0.6.
The mass is never adjusted to meet it: the sample is filled for `fill_solid_fraction`,
compacted as densely as the procedure above allows, and the achieved unit weight and
porosity are reported next to the target.

Mass properties of every clump come from the exact integration of the union of its spheres
(clumps.union_mass_properties), set with ClumpInertia.
"""
import json
import math
import os
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from . import clumps, gradation, materials
from .masks import GRAIN_MASK  # noqa: F401  (the grains' groupMask)

G = 9.81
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
    shear_inertial_number: float = 1e-3  # the shear velocity's inertial number (shearbox.quasi_static_velocity)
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


@dataclass
class GrainShape:
    """A template at a given sphere count: unit sieve size, centroid origin, principal axes."""
    name: str
    centres: np.ndarray
    radii: np.ndarray
    volume: float              # [unit^3]
    principal_inertia: np.ndarray  # unit density [unit^5]
    frame: np.ndarray          # rotation from the principal frame to the template frame
    bounding_radius: float

    @classmethod
    def of(cls, template: clumps.ShapeTemplate, k=None):
        c, r = template.first(k)
        mp = clumps.union_mass_properties(c, r)
        w, v = mp.principal()
        if np.linalg.det(v) < 0:
            v[:, 2] = -v[:, 2]
        c = c - mp.centroid
        return cls(template.name, c, r, mp.volume, w, v, float((np.linalg.norm(c, axis=1) + r).max()))


def grain_shapes(spheres_per_clump=None, library=None):
    lib = clumps.load_library() if library is None else library
    return [GrainShape.of(t, spheres_per_clump) for t in lib]


@dataclass
class Grain:
    shape: int          # index into the shapes
    size_m: float       # sieve size (intermediate dimension)


def draw_sample(p: SamplePreset, box_volume_m3, shapes, rng):
    """Grains for one sample: the mass of box_volume_m3 at p.fill_solid_fraction, following
    p.curve by mass (see gradation.draw_grains)."""
    rho = p.params.density_kg_m3
    total = rho * p.fill_solid_fraction * box_volume_m3

    def new_grain(d_mm, rng):
        k = int(rng.integers(len(shapes)))
        return rho * shapes[k].volume * (d_mm / 1000) ** 3, k

    return [Grain(k, d / 1000) for d, k in gradation.draw_grains(p.curve, total, new_grain, rng)]


def _random_rotation(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def place(grains, shapes, lo, hi, scale, rng, tries=200, slab=None, max_blocks=50, progress=True):
    """Random non-overlapping centres and rotations for the grains at `scale` x their size,
    inside the box lo..hi [m] (random sequential addition of bounding spheres, largest
    first), none of them reaching into the horizontal slab (z0, z1) [m] if given (a grid and
    its guard walls). Returns a list of (centre, rotation) in the grains' order.

    Each grain gets candidate centres in blocks of `tries`, a new block only when the last
    one had no free place, up to `max_blocks` blocks; a grain that needs more than one block
    is reported (progress). A cloud close to the jamming limit of random sequential addition
    needs them for a few grains; where the first block suffices, the random draws, and so
    the cloud, are those of a single block."""
    if not (tries >= 1 and max_blocks >= 1):
        raise ValueError(f"tries = {tries}, max_blocks = {max_blocks} are invalid: expected both >= 1")
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    radii = np.array([shapes[g.shape].bounding_radius * g.size_m * scale for g in grains])
    cell = 2 * radii.max()
    dims = np.maximum(1, np.ceil((hi - lo) / cell).astype(int))
    buckets = {}
    centres = np.zeros((len(grains), 3))
    out = [None] * len(grains)
    offsets = [(dx, dy, dz) for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1)]

    def free(c, r):
        """The bucket of centre c if a grain of radius r fits there, else False."""
        if slab is not None and c[2] + r > slab[0] and c[2] - r < slab[1]:
            return False
        key = tuple(np.minimum(((c - lo) / cell).astype(int), dims - 1))
        near = [j for o in offsets for j in buckets.get((key[0] + o[0], key[1] + o[1], key[2] + o[2]), ())]
        if near:
            near = np.array(near)
            if (((centres[near] - c) ** 2).sum(axis=1) < (r + radii[near]) ** 2).any():
                return False
        return key

    for i in np.argsort(-radii):
        r = radii[i]
        found = None
        for block in range(max_blocks):
            for c in rng.uniform(lo + r, hi - r, size=(tries, 3)):
                key = free(c, r)
                if key:
                    found = c, key
                    break
            if found:
                break
        if not found:
            raise RuntimeError(f"could not place grain {i} (bounding radius {r * 1e3:.2f} mm) after {max_blocks} x "
                               f"{tries} tries: the cloud is too dense for random sequential addition; lower the "
                               "preset's start_scale or fill_solid_fraction")
        if block and progress:
            print(f"  placing: grain {i} (bounding radius {r * 1e3:.2f} mm) needed {block + 1} x {tries} tries", flush=True)
        c, key = found
        centres[i] = c
        out[i] = (c, _random_rotation(rng))
        buckets.setdefault(key, []).append(i)
    return out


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


def check_calm(ids, stage, max_speed_m_s=20.0):
    """Raise if any body's speed is not finite or above max_speed_m_s: the stage blew up
    (growth is brisk by design; grains of a few m/s are damped out in the next stages)."""
    from yade import O
    fast = [i for i in ids if not math.isfinite(O.bodies[i].state.vel.norm()) or O.bodies[i].state.vel.norm() > max_speed_m_s]
    if fast:
        v = O.bodies[fast[0]].state.vel.norm()
        raise RuntimeError(f"{stage}: {len(fast)} grains move faster than {max_speed_m_s} m/s (e.g. #{fast[0]} at {v:.3g} m/s): "
                           "the stage was unstable; use more growth_steps")
    return True


def unbalanced_force_ratio(clump_ids, gravity=(0, 0, -G)):
    """Mean |resultant force| on the clumps (their members' contact forces plus weight) over the
    mean contact-force magnitude over the contacts that touch a grain (a geogrid's bonds, which
    carry no force in a stress-free sheet, and wall-grid contacts are left out). (YADE's
    utils.unbalancedForce() counts a clump's weight alone when it is called between steps, as
    the clump's own force slot is then empty, and averages over every interaction.)"""
    from yade import O, Vector3
    gv = Vector3(*gravity)
    f = O.forces.f
    weight = true_masses()   # mass-scaled grains weigh their true mass
    res = [(sum((f(m) for m in O.bodies[c].shape.members.keys()), Vector3(0, 0, 0))
            + weight.get(c, O.bodies[c].state.mass) * gv).norm() for c in clump_ids]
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


def scale_contact_stiffness(factor):
    """Multiply the linear contact stiffness of every material and every existing contact
    by `factor` (grains and walls alike; bonds untouched)."""
    from yade import O
    for m in O.materials:
        if hasattr(m, "kn") and hasattr(m, "ks"):
            m.kn, m.ks = m.kn * factor, m.ks * factor
    for I in O.interactions:
        if not I.isReal or not hasattr(I.phys, "linearKn"):
            continue
        ph = I.phys
        bond_n, bond_s = ph.kn - ph.linearKn, ph.ks - ph.linearKs
        ph.linearKn, ph.linearKs = ph.linearKn * factor, ph.linearKs * factor
        ph.kn, ph.ks = ph.linearKn + bond_n, ph.linearKs + bond_s
        ph.linearShearForce = ph.linearShearForce * factor


def rescale_stiffness(factor, to, steps_per_doubling, show=None):
    """Bring the contact stiffness, now `factor` x its true value, to `to` x it, doubling or
    halving it every `steps_per_doubling` steps (all at once would turn the soft overlaps
    into a blast, or let the sample sag at once). show(current factor) is called after each
    step. Returns the final factor (`to`)."""
    from yade import O
    if not (factor > 0 and to > 0):
        raise ValueError(f"stiffness factors {factor} -> {to} are invalid: expected factors > 0")
    while abs(math.log(to / factor)) > 1e-12:
        step = min(2.0, max(0.5, to / factor))
        scale_contact_stiffness(step)
        factor *= step
        O.run(steps_per_doubling, True)
        if show:
            show(factor)
    return to


TRUE_WEIGHT_LABEL = "trueWeight"


def true_masses():
    """{body id: true mass [kg]} of the mass-scaled bodies (the TrueWeight engines' tables:
    the grains', and the grid's)."""
    from . import bonds
    out = {}
    for e in bonds.engines_of("TrueWeight"):
        out.update(zip(e.ids, e.trueMasses))
    return out


def scale_small_grain_masses(clump_ids, sizes_m, d50_m, gravity=(0, 0, -G)):
    """Mass scaling of the grains finer than d50: each clump of sieve size d < d50 gets its
    mass and inertia x (d50 / d)^3, so that its critical time step (sqrt(m / k), the same
    contact stiffness k whatever its size) is that of a d50 grain of its shape; the grains
    that carry the load, d50 and coarser, keep theirs. Their weight stays true: a TrueWeight
    engine (labelled trueWeight, before NewtonIntegrator) adds (m_true - m) g. Contacts'
    dashpot masses are refreshed. Returns what the summary states."""
    from yade import O, Vector3
    from yade.wrapper import TrueWeight
    from . import bonds
    if any(getattr(e, "label", "") == TRUE_WEIGHT_LABEL for e in O.engines):
        raise RuntimeError("the grains' masses are scaled already (a TrueWeight engine labelled trueWeight is in O.engines)")
    ids, true, total, scaled_mass, top = [], [], 0.0, 0.0, 1.0
    for c, d in zip(clump_ids, sizes_m):
        st = O.bodies[c].state
        total += st.mass
        if d >= d50_m:
            continue
        f = (d50_m / d) ** 3
        ids.append(c)
        true.append(st.mass)
        scaled_mass += st.mass
        st.mass = st.mass * f
        st.inertia = st.inertia * f
        top = max(top, f)
    bonds.insert_before_integrator(TrueWeight(ids=ids, trueMasses=true, gravity=Vector3(*gravity), label=TRUE_WEIGHT_LABEL))
    bonds.refresh_effective_masses()
    return dict(mass_scaled_grains=len(ids), mass_scaled_share_of_mass=scaled_mass / total if total else 0.0,
                max_mass_scale=top)


def small_grain_true_weight():
    """The TrueWeight engine (labelled trueWeight) of the grains' mass scaling in O.engines,
    or None."""
    from yade import O
    return next((e for e in O.engines if getattr(e, "label", "") == TRUE_WEIGHT_LABEL), None)


def unscale_small_grain_masses():
    """Undo scale_small_grain_masses: every scaled grain gets its true mass back (its inertia
    in proportion) and the TrueWeight engine goes; contacts' dashpot masses are refreshed, and
    the time step is cut by sqrt(m_true / m) of the most scaled grain (a critical step goes as
    sqrt(m)) until the time stepper next computes it. Returns the number of grains restored
    (0 when none was scaled)."""
    from yade import O
    from . import bonds
    tw = small_grain_true_weight()
    if tw is None:
        return 0
    lightest = 1.0
    for c, m in zip(tw.ids, tw.trueMasses):
        st = O.bodies[c].state
        lightest = min(lightest, m / st.mass)
        st.inertia = st.inertia * (m / st.mass)
        st.mass = m
    O.dt = O.dt * math.sqrt(lightest)
    O.engines = [e for e in O.engines if e is not tw]
    bonds.refresh_effective_masses()
    return len(tw.ids)


def set_contact_damping(material_label, normal_ratio, shear_ratio=0.0):
    """The critical-damping ratios of the contact dashpots of material `material_label` (the
    grains'), on the material and on every existing contact (each takes the smaller of its
    bodies' ratios, as the contact law does: contacts with walls and grids, whose materials
    have none, stay undamped), with the contacts' masses refreshed."""
    from yade import O
    from . import bonds
    mats = [m for m in O.materials if m.label == material_label]
    if not mats:
        raise LookupError(f"no material labelled {material_label!r} in O.materials")
    for m in mats:
        m.normalDampingRatio, m.shearDampingRatio = normal_ratio, shear_ratio
    for i in O.interactions:
        if not i.isReal or not hasattr(i.phys, "normalDampingRatio"):
            continue
        m1, m2 = O.bodies[i.id1].material, O.bodies[i.id2].material
        i.phys.normalDampingRatio = min(m1.normalDampingRatio, m2.normalDampingRatio)
        i.phys.shearDampingRatio = min(m1.shearDampingRatio, m2.shearDampingRatio)
    bonds.refresh_effective_masses()


def set_grain_friction(material_id, friction):
    """Friction of the grain material and of every existing contact it takes part in."""
    from yade import O
    mat = O.materials[material_id]
    mat.frictionAngle = math.atan(friction)
    for I in O.interactions:
        if not I.isReal:
            continue
        m1, m2 = O.bodies[I.id1].material, O.bodies[I.id2].material
        I.phys.tangensOfFrictionAngle = math.tan(min(m1.frictionAngle, m2.frictionAngle))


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


def make_sample(p: SamplePreset, seed, out_dir, geometry=None, progress=True):
    """Build a sample in a fresh scene and write out_dir/{sample.yade.gz, sample.json,
    summary.json, sieve.csv, gradation.png}. Returns the summary dict."""
    from yade import O
    from . import preparation, shearbox as sb, plots
    O.reset()
    box = sb.build_box(geometry or sb.BoxGeometry())
    sample = preparation.build_sample(box, p, seed=seed, progress=progress)
    rows = sieve_rows(sample, p.curve)
    summary = dict(sample.summary)
    summary["sieve_mm_generated_target_percent"] = rows
    summary["shapes"] = shape_table(p.spheres_per_clump)
    sample.summary = summary
    save_sample(box, sample, out_dir)
    with open(os.path.join(out_dir, "summary.json"), "w") as fh:
        json.dump(summary, fh, indent=1)
    with open(os.path.join(out_dir, "sieve.csv"), "w") as fh:
        fh.write("sieve_mm,generated_passing_percent,target_passing_percent\n")
        for r in rows:
            fh.write("%.4g,%.4f,%.4f\n" % r)
    plots.gradation_curves(rows, p.curve, os.path.join(out_dir, "gradation.png"),
                           title=f"preset {p.name}, seed {seed}: {summary['n_clumps']} clumps")
    if progress:
        print(f"sample written to {out_dir}: unit weight {summary['unit_weight_kN_per_m3']:.2f} kN/m^3 "
              f"(target {TARGET_UNIT_WEIGHT_KN_M3}), porosity {summary['porosity']:.3f}, {summary['seconds']:.0f} s",
              flush=True)
    return summary


def shape_table(spheres_per_clump=None, library=None):
    """Per shape: sphere count, elongation I/L, flatness S/I, Wadell sphericity."""
    lib = clumps.load_library() if library is None else library
    out = []
    for t in lib:
        c, r = t.first(spheres_per_clump)
        d = clumps.describe(c, r)
        out.append(dict(name=t.name, **{k: v for k, v in d.as_dict().items() if k != "dimensions"}))
    return out
