"""The split direct shear box: walls, loading plate, the constant-normal-stress servo and
the consolidation under it, the boundary forces, the engine list of a box scene, saving
and loading one. Shearing the box and its record are in the module shearing.

Geometry (the paper's lab box by default, §2 of the methods brief): inner length L along x
(the shear direction), width W along y, height H along z, split at mid-height into two
halves; the lower half is moved along +x at constant velocity, the upper half is fixed
(``moving="upper"`` swaps the roles); a loading plate on top is held at constant normal
stress by :yref:`NormalStressServo`. All walls are rigid boxes of this package's
ParallelBondMat (linear contact, never bonded) with the wall stiffness of Tables 2-3.
"""
import functools
import math
import os
from dataclasses import dataclass, asdict, field
from typing import List, Optional

from yade import O, utils
from yade.wrapper import NormalStressServo

from ..scene import materials

@dataclass(frozen=True)
class BoxGeometry:
    """Inner dimensions of the split box [m] and its walls."""
    length_m: float = 0.300          # along x, the shear direction
    width_m: float = 0.300           # along y
    height_m: float = 0.200          # both halves together
    gap_m: float = 0.0               # opening between the two halves
    wall_thickness_m: float = 0.050  # walls, base and plate; at least a sphere's diameter (check_walls_hold)
    headroom_m: float = 0.250        # upper walls extend this far above the sample height (room for a loose cloud)
    wall_stiffness_N_m: float = materials.WALL_STIFFNESS_N_M
    wall_friction: float = 0.0       # side walls; the paper does not state it: smooth walls
    plate_friction: float = 0.5      # base and loading plate (rough platens)

    def __post_init__(self):
        for name in ("length_m", "width_m", "height_m", "wall_thickness_m", "wall_stiffness_N_m"):
            v = getattr(self, name)
            if not v > 0:
                raise ValueError(f"BoxGeometry.{name} = {v} is invalid: expected a value > 0")
        for name in ("gap_m", "headroom_m", "wall_friction", "plate_friction"):
            v = getattr(self, name)
            if not v >= 0:
                raise ValueError(f"BoxGeometry.{name} = {v} is invalid: expected a value >= 0")
        if self.gap_m >= self.height_m / 2:
            raise ValueError(f"BoxGeometry.gap_m = {self.gap_m} is invalid: expected less than half the height")

    @property
    def area_m2(self):
        return self.length_m * self.width_m

    @property
    def shear_plane_z_m(self):
        return self.height_m / 2


@dataclass
class ShearBox:
    """Body ids of a built box. anchors: the spheres of a grid secured to the walls
    (grids.install_in_box), held horizontally by the fixed half, whose horizontal reaction is
    therefore part of the fixed half's."""
    geometry: BoxGeometry
    lower: List[int]
    upper: List[int]
    plate: int
    moving_half: str = "lower"
    anchors: List[int] = field(default_factory=list)

    @property
    def moving(self):
        return self.lower if self.moving_half == "lower" else self.upper

    @property
    def fixed(self):
        return self.upper if self.moving_half == "lower" else self.lower

    def plate_bottom_z(self):
        b = O.bodies[self.plate]
        return b.state.pos[2] - b.shape.extents[2]


def build_box(geometry: BoxGeometry = BoxGeometry(), moving: str = "lower", plate_z_m: Optional[float] = None):
    """Create the walls of the split box and the loading plate in the current scene.

    The inner volume is 0 <= x <= L, 0 <= y <= W, 0 <= z <= H (shear plane at H/2).
    plate_z_m: height of the plate's lower face at creation (default: top of the upper walls,
    so that the plate descends onto a loose sample). Returns a ShearBox.
    """
    if moving not in ("lower", "upper"):
        raise ValueError(f"moving = {moving!r} is invalid: expected 'lower' or 'upper'")
    g = geometry
    wall = O.materials.append(_wall_material(g, g.wall_friction, "shearbox-walls"))
    rough = O.materials.append(_wall_material(g, g.plate_friction, "shearbox-platens"))
    t, L, W, H = g.wall_thickness_m, g.length_m, g.width_m, g.height_m
    # Walls are longer than the box by the shear travel allowance so that the moving half
    # never opens a hole at its ends (30 mm in the lab; use 20 % of L).
    travel = 0.2 * L

    def box(lo, hi, mat):
        c = tuple((a + b) / 2 for a, b in zip(lo, hi))
        e = tuple((b - a) / 2 for a, b in zip(lo, hi))
        return O.bodies.append(utils.box(center=c, extents=e, fixed=True, material=mat))

    def side_walls(z0, z1, trailing_lip):
        # The moving half's trailing end wall (at x = 0) is `travel` longer towards -x: as the
        # half moves by up to `travel`, its top (or bottom) face keeps covering the strip
        # 0 <= x <= displacement of the other half's footprint, which would otherwise open
        # onto the space behind the moving wall once the displacement exceeds the wall's
        # thickness: the fixed half's grains could pour out through it.
        back = t + (travel if trailing_lip else 0.0)
        return [box((-back, -t, z0), (0, W + t, z1), wall),
                box((L, -t, z0), (L + t, W + t, z1), wall),
                box((-t - travel, -t, z0), (L + t + travel, 0, z1), wall),
                box((-t - travel, W, z0), (L + t + travel, W + t, z1), wall)]

    half = H / 2
    lower = [box((-t - travel, -t - travel, -t), (L + t + travel, W + t + travel, 0), rough)]
    lower += side_walls(0, half - g.gap_m / 2, moving == "lower")
    upper = side_walls(half + g.gap_m / 2, H + g.headroom_m, moving == "upper")
    clearance = 1e-3
    z = H + g.headroom_m if plate_z_m is None else plate_z_m
    plate = box((clearance, clearance, z), (L - clearance, W - clearance, z + t), rough)
    return ShearBox(geometry=g, lower=lower, upper=upper, plate=plate, moving_half=moving)


def _wall_material(g, friction, label):
    return materials.make_material(materials.LinearBondParameters(
        density_kg_m3=7850.0, friction=friction, kn_N_m=g.wall_stiffness_N_m, ks_N_m=g.wall_stiffness_N_m), label=label)


def normal_stress_servo(box: ShearBox, stress_Pa: float, gain: float = 0.5, max_velocity_m_s: float = 0.05,
                        label="servo"):
    """A NormalStressServo holding `stress_Pa` (compression, > 0) on the plate over the box's
    nominal area. Insert it in O.engines after InteractionLoop, before NewtonIntegrator."""
    if not stress_Pa > 0:
        raise ValueError(f"normal stress = {stress_Pa} Pa is invalid: expected a compressive stress > 0 Pa")
    return NormalStressServo(ids=[box.plate], targetStress=stress_Pa, area=box.geometry.area_m2, gain=gain,
                             maxVelocity=max_velocity_m_s, label=label)


def find_servo():
    """The scene's NormalStressServo: the one engine of that class in O.engines, whatever its
    label (e.g. of a scene loaded with load_scene). LookupError if there is none or several."""
    found = [e for e in O.engines if isinstance(e, NormalStressServo)]
    if len(found) != 1:
        raise LookupError(f"O.engines holds {len(found)} NormalStressServo engines: expected exactly one "
                          "(shearbox.engines(box, shearbox.normal_stress_servo(...)) puts one in)")
    return found[0]


def servo_for_packed_sample(servo, integral_steps=400, max_velocity_m_s=None, integral_window=None):
    """Servo settings for a packed sample (shearing, re-loading), as opposed to compacting a
    loose cloud: Σkn refreshed every step and released slowly (stiffnessMemory 20), so that
    a plate whose contacts open and close keeps a gain fit for the whole contact set (no
    impact when they close again), and an integral part over `integral_steps` steps, which
    removes the proportional servo's lag v / G while the sample contracts or dilates."""
    servo.stiffnessInterval = 1
    servo.stiffnessMemory = 20
    servo.integralSteps = integral_steps
    if integral_window is not None:
        servo.integralWindow = integral_window
    if max_velocity_m_s is not None:
        servo.maxVelocity = max_velocity_m_s
    return servo


def set_shear_velocity(box: ShearBox, velocity_m_s: float):
    """Move the moving half as one rigid body along +x at `velocity_m_s` (0 stops it)."""
    for i in box.moving:
        O.bodies[i].state.vel = (velocity_m_s, 0, 0)


def check_walls_hold(box: ShearBox, radius_m: float):
    """ValueError unless the walls are at least as thick as the diameter of the largest sphere
    that may touch them (radius_m [m]). A sphere whose centre passes a box's mid-plane is
    pushed out through the far face (Ig2_Box_Sphere_ScGeom takes the nearest face), so a
    wall thinner than that lets a sphere pressed into it by a deep overlap (the preparation's
    soft contacts under a load) pass through; one at least that thick holds it until the
    overlap exceeds the sphere's own diameter."""
    t = box.geometry.wall_thickness_m
    if not t >= 2 * radius_m:
        raise ValueError(f"BoxGeometry.wall_thickness_m = {t} m is invalid for spheres of radius up to {radius_m:.4g} m: "
                         f"expected at least their diameter, {2 * radius_m:.4g} m, so that no sphere can pass through a wall")


def grains_outside(box: ShearBox, clump_ids):
    """The grains (clump ids) with a member sphere whose centre lies beyond the mid-plane of a
    wall, the base or the plate - more than half the wall's thickness outside the box's inner
    volume (0 <= y <= W, 0 <= z <= the plate's lower face, along x the half's own span, the
    moving half's shifted by its displacement): such a sphere is pushed out through the far
    face (check_walls_hold), so the grain has left the box or is caught in a wall. A sphere
    overlapping a wall less deeply than that is pushed back in."""
    g = box.geometry

    def end_wall(half):   # the wall at x = L, alike in both halves (the lower's list starts with the base)
        return O.bodies[half[2] if half is box.lower else half[1]]
    shift = end_wall(box.moving).state.pos[0] - end_wall(box.fixed).state.pos[0]
    top, half, m = box.plate_bottom_z(), g.height_m / 2, g.wall_thickness_m / 2
    out = []
    for i in clump_ids:
        for k in O.bodies[i].shape.members.keys():
            x, y, z = O.bodies[k].state.pos
            x0 = shift if (z < half) == (box.moving_half == "lower") else 0.0
            if not (x0 - m <= x <= x0 + g.length_m + m and -m <= y <= g.width_m + m and -m <= z <= top + m):
                out.append(i)
                break
    return out


def horizontal_forces(box: ShearBox):
    """x-forces [N] that the sample exerts on the moving half, the fixed half's walls, the
    plate and, through the grid, on the grid's anchors (box.anchors: the secured spheres, held
    by the fixed half), from the last step's forces (O.forces). At rest the moving half's
    balances the sum of the other three: moving + fixed + plate + anchors = 0."""
    # sync: called from inside a step (a PyRunner) the per-thread force buffers are not
    # summed yet, and with several OpenMP threads unsynced reads give zeros
    def f(i):
        return O.forces.f(i, True)
    moving = sum(f(i)[0] for i in box.moving)
    fixed = sum(f(i)[0] for i in box.fixed)
    anchors = sum(f(i)[0] for i in box.anchors)
    return moving, fixed, f(box.plate)[0], anchors


def boundary_stresses(box: ShearBox):
    """Normal stresses [Pa, compression positive] the sample exerts on the boundaries, from the
    last step's forces: 'base', 'plate' (over L*W), 'x' and 'y' (mean of the two opposite
    walls of both halves over the wetted area W*h or L*h, h the sample height), and 'mean'
    (their mean (s_x + s_y + (s_base + s_plate) / 2) / 3)."""
    g = box.geometry
    f = O.forces.f
    h = box.plate_bottom_z()
    lower, upper = box.lower, box.upper
    xw = [lower[1], lower[2], upper[0], upper[1]]
    yw = [lower[3], lower[4], upper[2], upper[3]]
    # walls at the low side are pushed towards -x (-y), those at the high side towards +x (+y)
    sx = (sum(f(i)[0] for i in xw[1::2]) - sum(f(i)[0] for i in xw[0::2])) / 2 / (g.width_m * h)
    sy = (sum(f(i)[1] for i in yw[1::2]) - sum(f(i)[1] for i in yw[0::2])) / 2 / (g.length_m * h)
    base = -f(lower[0])[2] / g.area_m2
    plate = f(box.plate)[2] / g.area_m2
    return dict(base=base, plate=plate, x=sx, y=sy, mean=(sx + sy + (base + plate) / 2) / 3)


# every class the plugin registers (its YADE_PLUGIN lists in pkg/geogrid/*.cpp)
PLUGIN_CLASSES = ("ClumpInertia", "ClumpStiffnessTimeStepper", "ContactRecorder", "FabricTensorRecorder", "PolarHistogramRecorder",
                  "Ig2_Sphere_Sphere_ScGeomNoIncrement", "NormalStressServo", "ParallelBondMat", "ParallelBondPhys",
                  "Ip2_ParallelBondMat_ParallelBondMat_ParallelBondPhys", "Law2_ScGeom6D_ParallelBondPhys_ParallelBond",
                  "TrueWeight", "VerletInsertionSortCollider", "ClumpNewtonIntegrator", "PrefetchingInteractionLoop")
#: classes the plugin gained after scenes had been saved without them, in the order they were
#: added: a scene whose recorded layout is that of the classes before some of them was saved
#: by a build without those, so it holds none of them, and the layout of what it holds is the
#: one checked
ADDED_CLASSES = ("ClumpNewtonIntegrator", "PrefetchingInteractionLoop")


def readable_layouts():
    """The class layouts of the builds whose scenes this one reads: its own, and those of the
    builds before each of ADDED_CLASSES."""
    return {class_layout(tuple(c for c in PLUGIN_CLASSES if c not in ADDED_CLASSES[k:])) for k in range(len(ADDED_CLASSES) + 1)}


@functools.lru_cache(maxsize=None)
def class_layout(classes=PLUGIN_CLASSES):
    """A short digest of the plugin's classes as a saved scene holds them: each class's
    attributes, in their order, with their types. YADE's binary archives (.yade, .yade.gz)
    hold the values in that order and not by name, so a scene saved under another layout
    would be read with its values in the wrong members, without an error. (Computed once
    per process: the loaded plugin does not change.)"""
    import hashlib
    import json
    import yade.wrapper
    layout = {c: [f"{k}:{type(v).__name__}" for k, v in getattr(yade.wrapper, c)().dict().items()] for c in classes}
    return hashlib.sha256(json.dumps(layout, sort_keys=True).encode()).hexdigest()[:16]


def save_scene(box: ShearBox, path):
    """Save the scene (O.save, YADE's own format) and, beside it (path + '.json'), the box's
    ids and the plugin's class_layout()."""
    import json
    O.save(path)
    with open(path + ".json", "w") as fh:
        json.dump(dict(geometry=asdict(box.geometry), lower=box.lower, upper=box.upper, plate=box.plate,
                       moving_half=box.moving_half, anchors=box.anchors, class_layout=class_layout()), fh, indent=1)


def load_scene(path):
    """Load a scene saved by save_scene; returns its ShearBox. A scene saved by a build of the
    plugin whose classes were laid out otherwise (another class_layout(), or none recorded) is
    refused before it is read. The scene's recorders append to files named when it was saved;
    loaded from another folder (a copy of a run's checkpoint), they would append to that run's
    records, so a recorder whose file lies in another folder is pointed at the file of the
    same name beside the loaded scene."""
    import json
    for p in (path, path + ".json"):
        if not os.path.exists(p):
            raise FileNotFoundError(f"{p} not found: expected a scene written by shearbox.save_scene")
    with open(path + ".json") as fh:
        d = json.load(fh)
    saved, now = d.pop("class_layout", None), class_layout()
    if saved not in readable_layouts():
        raise RuntimeError(f"{path} was saved by a build of yade-geogrid whose classes are laid out otherwise (class layout "
                           f"{saved or 'not recorded'}, expected {now}): its values would be read into the wrong members. "
                           "Load it with the build that saved it, or run that step again (e.g. in a new output directory)")
    try:
        O.load(path)
    except RuntimeError as e:
        # YADE's archives hold each class's attributes as they were when saved: one written
        # by another build of YADE or of this plugin, whose classes changed, cannot be read
        raise RuntimeError(f"{path} could not be loaded ({e}): expected a scene saved by this build of YADE and "
                           "yade-geogrid (a scene saved by another build whose classes differ cannot be read; "
                           "run that step again, e.g. in a new output directory)") from e
    here = os.path.dirname(os.path.abspath(path))
    for e in O.engines:
        f = getattr(e, "file", None)
        if isinstance(f, str) and f and os.path.dirname(os.path.abspath(f)) != here:
            e.file = os.path.join(here, os.path.basename(f))
    d["geometry"] = BoxGeometry(**d["geometry"])
    if "anchors" not in d:   # saved before the box kept them: the bodies held horizontally only
        d["anchors"] = [b.id for b in O.bodies if b is not None and set(b.state.blockedDOFs) == {"x", "y"}]
    return ShearBox(**d)


def sphere_sample(box: ShearBox, radius_m: float, rel_fuzz: float = 0.2, params=materials.SUBBALLAST,
                  solid_fraction: float = 0.6, seed: int = 1):
    """Fill the box with a loose random cloud of spheres (radius radius_m * (1 +- rel_fuzz)),
    as many as fill the inner volume L*W*H at `solid_fraction` once compacted. The cloud
    occupies the box and its headroom. Returns the sphere ids."""
    from yade import pack
    if not radius_m > 0:
        raise ValueError(f"radius_m = {radius_m} is invalid: expected > 0")
    g = box.geometry
    mat = O.materials.append(materials.make_material(params, label="grains"))
    v_mean = 4 / 3 * math.pi * radius_m ** 3 * (1 + rel_fuzz ** 2)   # E[r^3] for uniform r, to O(fuzz^2)
    n = int(g.length_m * g.width_m * g.height_m * solid_fraction / v_mean)
    sp = pack.SpherePack()
    m = radius_m * (1 + rel_fuzz)
    got = sp.makeCloud((m, m, m), (g.length_m - m, g.width_m - m, g.height_m + g.headroom_m - m),
                       rMean=radius_m, rRelFuzz=rel_fuzz, num=n, seed=seed)
    if got < n:
        raise RuntimeError(f"only {got} of {n} spheres fit in the loose cloud; increase BoxGeometry.headroom_m")
    return sp.toSimulation(material=mat)


def engines(box: ShearBox, servo, damping=0.7, gravity=(0, 0, -materials.G), extra=(), timestep_safety=0.8,
            clump_rotation_step=True):
    """Engine list of a shear-box scene: the parallel-bond law stack, the package's
    ClumpStiffnessTimeStepper (YADE's GlobalStiffnessTimeStepper, which sees the bond and wall
    stiffnesses, with each clump's step also bounded by its rotation about its own centre;
    clump_rotation_step=False: YADE's stepper itself, whose step for a clump's rotation is too
    long: a small grain's rotation was seen to blow up to a non-finite value in a growth
    stage, and a BG1 sample never to consolidate), the servo, then
    `extra` engines, then NewtonIntegrator with local damping `damping` (PFC3D's default 0.7;
    the reproduced paper does not state its value) and `gravity` [m/s^2]. With density
    scaling, switch gravity off: scaling the density scales the self-weight too. With contact
    dashpots in the scene's materials the time-step safety is multiplied by their factor
    (bonds.dashpot_step_factor: the stepper sees the springs only)."""
    from yade.wrapper import ClumpStiffnessTimeStepper, GlobalStiffnessTimeStepper
    from ..scene import bonds
    eng = bonds.engines(damping=damping, gravity=gravity, extra=[servo, *extra])
    stepper = ClumpStiffnessTimeStepper if clump_rotation_step else GlobalStiffnessTimeStepper
    eng.insert(3, stepper(timestepSafetyCoefficient=timestep_safety * bonds.dashpot_step_factor(),
                                             timeStepUpdateInterval=50, label="timestepper"))
    return eng


def consolidate(box: ShearBox, servo, tolerance=0.01, unbalanced=0.02, check_every=200, max_steps=2_000_000,
                progress=None, unbalanced_force=None):
    """Run until the plate stress is within `tolerance` of the target and the unbalanced-
    force ratio is below `unbalanced`, both at two successive checks. Returns the steps run.
    unbalanced_force: the ratio's function (default YADE's utils.unbalancedForce, right for
    spheres; for clumps use subballast.unbalanced_force_ratio)."""
    start = O.iter
    ok = 0
    # Lower the plate to just above the highest grain rather than leave it at the top of the
    # walls (never raise it: on a packed sample it may already be in contact).
    top = max((b.state.pos[2] + b.shape.radius for b in O.bodies
               if b.shape is not None and b.shape.__class__.__name__ == "Sphere"), default=None)
    p = O.bodies[box.plate]
    if top is not None and top + p.shape.extents[2] + 1e-4 < p.state.pos[2]:
        p.state.pos = (p.state.pos[0], p.state.pos[1], top + p.shape.extents[2] + 1e-4)
    while O.iter - start < max_steps:
        O.run(check_every, True)
        err = abs(servo.measuredStress - servo.targetStress) / servo.targetStress
        ub = (unbalanced_force or utils.unbalancedForce)()
        if progress:
            progress(O.iter, servo.measuredStress, ub)
        ok = ok + 1 if (err < tolerance and ub < unbalanced) else 0
        if ok >= 2:
            return O.iter - start
    raise RuntimeError(f"sample did not consolidate within {max_steps} steps: stress error {err:.3g}, "
                       f"unbalanced force {ub:.3g}")
