"""The split direct shear box: walls, loading plate, constant-normal-stress servo, shearing
and the shear-test record.

Geometry (the paper's lab box by default, §2 of the methods brief): inner length L along x
(the shear direction), width W along y, height H along z, split at mid-height into two
halves; the lower half is moved along +x at constant velocity, the upper half is fixed
(``moving="upper"`` swaps the roles); a loading plate on top is held at constant normal
stress by :yref:`NormalStressServo`. All walls are rigid boxes of this package's
ParallelBondMat (linear contact, never bonded) with the wall stiffness of Tables 2-3.

Sign conventions of the record:
- shear force / stress: the horizontal force the sample exerts against the motion of the
  moving half, i.e. the force needed to drive it (positive while shearing);
- normal strain eps_n = plate displacement towards the sample / initial sample height:
  positive in compression, negative when the sample dilates.
"""
import csv
import math
import os
import time
from dataclasses import dataclass, field, asdict
from typing import List, Optional

from yade import O, utils
from yade.wrapper import NormalStressServo, PyRunner

from ..scene import materials

INERTIAL_NUMBER_LIMIT = 1e-3


@dataclass(frozen=True)
class BoxGeometry:
    """Inner dimensions of the split box [m] and its walls."""
    length_m: float = 0.300          # along x, the shear direction
    width_m: float = 0.300           # along y
    height_m: float = 0.200          # both halves together
    gap_m: float = 0.0               # opening between the two halves
    wall_thickness_m: float = 0.010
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
    """Body ids of a built box."""
    geometry: BoxGeometry
    lower: List[int]
    upper: List[int]
    plate: int
    moving_half: str = "lower"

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
        # thickness (10 mm): the fixed half's grains could pour out through it.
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


#: integral window of the servo while shearing (NormalStressServo.integralWindow): a dense
#: sample dilating at a large fraction of the shear velocity needs the plate to rise at that
#: speed v, for which the proportional servo lags by v / G = v Σkn dt / (α A) - several
#: times the target stress with stiff plate contacts -, a lag that the default window of
#: 10 % never lets the integral part remove.
SHEAR_INTEGRAL_WINDOW = 10.0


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


def horizontal_forces(box: ShearBox):
    """x-forces [N] that the sample exerts on the moving half, the fixed half and the plate,
    from the last step's contact forces (O.forces)."""
    # sync: called from inside a step (a PyRunner) the per-thread force buffers are not
    # summed yet, and with several OpenMP threads unsynced reads give zeros
    def f(i):
        return O.forces.f(i, True)
    moving = sum(f(i)[0] for i in box.moving)
    fixed = sum(f(i)[0] for i in box.fixed)
    return moving, fixed, f(box.plate)[0]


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


def inertial_number(shear_velocity_m_s, d50_m, density_kg_m3, normal_stress_Pa, band_thickness_d50=10.0):
    """I = gamma_dot d50 sqrt(rho / sigma_n), with gamma_dot = v / (band_thickness_d50 * d50),
    the shear rate across a shear band of that many grain diameters (default 10)."""
    gamma_dot = shear_velocity_m_s / (band_thickness_d50 * d50_m)
    return gamma_dot * d50_m * math.sqrt(density_kg_m3 / normal_stress_Pa)


def quasi_static_velocity(density_kg_m3, normal_stress_Pa, inertial_number=INERTIAL_NUMBER_LIMIT,
                          band_thickness_d50=10.0):
    """The shear velocity [m/s] at which inertial_number() equals `inertial_number`:
    v = I x band x sqrt(sigma_n / rho) (independent of d50 for a band of so many d50)."""
    return inertial_number * band_thickness_d50 * math.sqrt(normal_stress_Pa / density_kg_m3)


RECORD_COLUMNS = [
    ("shear_displacement_mm", "horizontal displacement of the moving half, mm"),
    ("shear_strain", "eps_s = displacement / box length, -"),
    ("shear_force_N", "horizontal force the sample exerts on the fixed half and the plate (the lab's load cell), N"),
    ("shear_stress_kPa", "shear force / nominal area L*W, kPa"),
    ("shear_stress_corrected_kPa", "shear force / corrected area W*(L - displacement), kPa"),
    ("normal_stress_kPa", "stress measured on the plate by the servo, kPa"),
    ("stress_ratio", "shear stress (nominal) / target normal stress, -"),
    ("plate_displacement_mm", "plate displacement towards the sample since shearing started, mm"),
    ("normal_strain", "plate displacement / initial sample height, compression positive (dilation negative), -"),
    ("moving_half_force_N", "horizontal force needed to drive the moving half (balances shear_force_N at equilibrium), N"),
    ("plate_force_N", "horizontal force the sample exerts on the plate (part of shear_force_N), N"),
    ("iteration", "DEM iteration, -"),
    ("time_s", "simulated time, s"),
]


@dataclass
class ShearRecorder:
    """Writes one row of RECORD_COLUMNS each time the moving half has travelled another
    `every_m` (1 mm by default), appending to `path` and flushing every row, so that an
    interrupted run keeps what it recorded. Call it from a PyRunner: each call samples the
    forces and the plate stress, and a row holds their means over the calls since the
    previous row (displacements and strains are the values at the row).

    The shear force is the horizontal reaction of the fixed half plus the plate, as a lab
    load cell on the fixed half measures it; the force driving the moving half is recorded
    beside it. (NewtonIntegrator's local damping opposes the velocity of every grain, so on
    grains carried by the moving half it acts as a drag: the drive force then exceeds what
    the sample carries by that drag, while the fixed-half reaction does not include it.)"""
    box: ShearBox
    servo: object
    path: str
    target_stress_Pa: float
    every_m: float = 1e-3
    start_x: float = float("nan")
    start_plate: float = float("nan")
    height0_m: float = float("nan")
    next_m: float = 0.0
    last_m: float = -math.inf   # displacement of the last row written [m]
    rows: list = field(default_factory=list)
    _sums: list = field(default_factory=lambda: [0.0, 0.0, 0.0, 0.0, 0])
    fresh: bool = True    # False: continue a record from a saved state() (start_x ... next_m given)

    def __post_init__(self):
        if not self.every_m > 0:
            raise ValueError(f"record interval = {self.every_m} m is invalid: expected > 0")
        if self.fresh:
            self.start()
        elif not all(math.isfinite(v) for v in (self.start_x, self.start_plate, self.height0_m)):
            raise ValueError("a continued ShearRecorder needs start_x, start_plate and height0_m from state()")

    def state(self):
        """What a continued recorder needs (ShearRecorder(..., fresh=False, **state()))."""
        return dict(every_m=self.every_m, start_x=self.start_x, start_plate=self.start_plate,
                    height0_m=self.height0_m, next_m=self.next_m, last_m=self.last_m)

    def start(self):
        """Take the current state as the start of shearing (displacements are relative to it)."""
        self.start_x = O.bodies[self.box.moving[0]].state.pos[0]
        self.start_plate = self.servo.displacement
        self.height0_m = self.box.plate_bottom_z()
        self.next_m = 0.0
        new = not os.path.exists(self.path) or os.path.getsize(self.path) == 0
        with open(self.path, "a", newline="") as fh:
            if new:
                fh.write("# " + "; ".join(f"{n}: {d}" for n, d in RECORD_COLUMNS) + "\n")
                fh.write(",".join(n for n, _ in RECORD_COLUMNS) + "\n")

    def displacement_m(self):
        return O.bodies[self.box.moving[0]].state.pos[0] - self.start_x

    def running_stress_ratio(self):
        """tau / sigma_n [-] averaged over the calls since the last row (what the next row
        will hold so far); the last row's value if there has been no call since."""
        if self._sums[4] == 0:
            return self.rows[-1]["stress_ratio"] if self.rows else float("nan")
        return self._stress_ratio(self._sums[1] / self._sums[4])

    def _stress_ratio(self, shear_force_N):
        """Nominal shear stress over the target normal stress [-] for a mean shear force [N]."""
        return shear_force_N / self.box.geometry.area_m2 / self.target_stress_Pa

    def __call__(self, force=False):
        fm, ff, fp = horizontal_forces(self.box)
        sums = self._sums
        sums[0] += -fm
        sums[1] += ff + fp
        sums[2] += fp
        sums[3] += self.servo.measuredStress
        sums[4] += 1
        dh = self.displacement_m()
        if not force and dh < self.next_m - 1e-12:
            return None
        g = self.box.geometry
        k = sums[4]
        drive, shear, plate, sigma = sums[0] / k, sums[1] / k, sums[2] / k, sums[3] / k
        self._sums = [0.0, 0.0, 0.0, 0.0, 0]
        dplate = self.servo.displacement - self.start_plate
        row = dict(shear_displacement_mm=dh * 1e3, shear_strain=dh / g.length_m, shear_force_N=shear,
                   shear_stress_kPa=shear / g.area_m2 / 1e3,
                   shear_stress_corrected_kPa=shear / (g.width_m * (g.length_m - dh)) / 1e3,
                   normal_stress_kPa=sigma / 1e3,
                   stress_ratio=self._stress_ratio(shear),
                   plate_displacement_mm=dplate * 1e3, normal_strain=dplate / self.height0_m,
                   moving_half_force_N=drive, plate_force_N=plate, iteration=O.iter, time_s=O.time)
        with open(self.path, "a", newline="") as fh:
            csv.writer(fh, lineterminator="\n").writerow(f"{row[n]:.9g}" for n, _ in RECORD_COLUMNS)
            fh.flush()
        self.rows.append(row)
        self.last_m = dh
        while self.next_m <= dh + 1e-12:
            self.next_m += self.every_m
        return row


def save_scene(box: ShearBox, path):
    """Save the scene (O.save, YADE's own format) and the box's ids beside it (path + '.json')."""
    import json
    O.save(path)
    with open(path + ".json", "w") as fh:
        json.dump(dict(geometry=asdict(box.geometry), lower=box.lower, upper=box.upper, plate=box.plate,
                       moving_half=box.moving_half), fh, indent=1)


def load_scene(path):
    """Load a scene saved by save_scene; returns its ShearBox."""
    import json
    for p in (path, path + ".json"):
        if not os.path.exists(p):
            raise FileNotFoundError(f"{p} not found: expected a scene written by shearbox.save_scene")
    try:
        O.load(path)
    except RuntimeError as e:
        # YADE's archives hold each class's attributes as they were when saved: one written
        # by another build of YADE or of this plugin, whose classes changed, cannot be read
        raise RuntimeError(f"{path} could not be loaded ({e}): expected a scene saved by this build of YADE and "
                           "yade-geogrid (a scene saved by another build whose classes differ cannot be read; "
                           "run that step again, e.g. in a new output directory)") from e
    with open(path + ".json") as fh:
        d = json.load(fh)
    d["geometry"] = BoxGeometry(**d["geometry"])
    return ShearBox(**d)


def read_record(path):
    """Rows of a shear-test CSV as a list of dicts of floats (records.read_csv)."""
    from ..analysis import records
    return records.read_csv(path)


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


def pyrunner(fn, iter_period, label=None, initial_run=False):
    """A PyRunner calling the Python callable `fn` every `iter_period` steps.

    PyRunner runs a command string in YADE's namespace, so `fn` is published in builtins
    under a private name. The label must differ from that name: YADE publishes labelled
    engines in builtins too, and the engine would then call itself."""
    import builtins
    name = f"_geogrid_fn_{id(fn)}"
    setattr(builtins, name, fn)
    extra = {} if label is None else {"label": label}
    if label == name:
        raise ValueError(f"label {label!r} is invalid: expected a name other than the callable's")
    return PyRunner(command=f"{name}()", iterPeriod=iter_period, initRun=initial_run, **extra)


def engines(box: ShearBox, servo, damping=0.7, gravity=(0, 0, -9.81), extra=(), timestep_safety=0.8):
    """Engine list of a shear-box scene: the parallel-bond law stack, YADE's
    GlobalStiffnessTimeStepper (which sees the bond and wall stiffnesses), the servo, then
    `extra` engines, then NewtonIntegrator with local damping `damping` (PFC3D's default 0.7;
    the reproduced paper does not state its value) and `gravity` [m/s^2]. With density
    scaling, switch gravity off: scaling the density scales the self-weight too. With contact
    dashpots in the scene's materials the time-step safety is multiplied by their factor
    (bonds.dashpot_step_factor: the stepper sees the springs only)."""
    from yade.wrapper import GlobalStiffnessTimeStepper
    from ..scene import bonds
    eng = bonds.engines(damping=damping, gravity=gravity, extra=[servo, *extra])
    eng.insert(3, GlobalStiffnessTimeStepper(timestepSafetyCoefficient=timestep_safety * bonds.dashpot_step_factor(),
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


@dataclass
class ShearRun:
    """Result of shear(): the recorded rows and run figures."""
    rows: list
    seconds: float
    steps: int
    inertial_number: float


def shear_engines(servo, velocity_m_s: float, integral_steps: float = 400, damping=None):
    """The engines' settings for shearing at `velocity_m_s` [m/s]: the servo with
    servo_for_packed_sample() settings over `integral_steps` steps, its integral window
    widened to SHEAR_INTEGRAL_WINDOW x the target and its plate free to rise up to the shear
    velocity; NewtonIntegrator's local damping set to `damping` (None: left as it is).
    shear() applies them; so does anything that times steps of a shear test (benchmarks)."""
    if not velocity_m_s > 0:
        raise ValueError(f"shear velocity = {velocity_m_s} m/s is invalid: expected > 0")
    if damping is not None and not 0 <= damping < 1:
        raise ValueError(f"shear damping = {damping} is invalid: expected 0 <= damping < 1")
    from ..scene import bonds
    # the plate must be free to rise as fast as the sample dilates, up to the shear velocity
    # itself (a dilatancy angle below 45 degrees): a slower cap turns shearing into
    # constant-volume loading, and the normal stress climbs without bound
    servo_for_packed_sample(servo, integral_steps, max_velocity_m_s=max(servo.maxVelocity, velocity_m_s),
                            integral_window=SHEAR_INTEGRAL_WINDOW)
    if damping is not None:
        bonds.labelled("newton").damping = damping


def shear(box: ShearBox, servo, velocity_m_s: float, distance_m: float, csv_path: str, d50_m: float,
          density_kg_m3: float, record_every_m: float = 1e-3, check_every: int = 20, integral_steps: float = 400,
          progress=True, recorder=None, inertial_limit=INERTIAL_NUMBER_LIMIT, total_m=None, damping=None,
          ramp_m=0.0, band_m=None):
    """Drive the moving half along +x at `velocity_m_s` until it has travelled `distance_m`,
    recording every `record_every_m` (see ShearRecorder) to `csv_path`. Reports the inertial
    number (see inertial_number) and warns when it exceeds inertial_limit (1e-3: not quasi-static).

    While shearing, the servo runs with servo_for_packed_sample() settings (see
    shear_engines), among them an integral part over `integral_steps` steps (see NormalStressServo.integralSteps): the
    sample contracts and dilates at a rate set by the shear velocity, and the proportional
    servo alone would lag by that rate over its gain; the integral window is widened to
    SHEAR_INTEGRAL_WINDOW x the target so that the integral part removes lags larger than the
    target itself.

    damping: NewtonIntegrator's local damping while shearing (None: leave it as it is). The
    local damping opposes each body's absolute velocity, so on the grains carried by the
    moving half it is a drag that stiffens the test more the faster it shears (see the
    subballast module doc, "Shear damping"); the campaign shears undamped.

    recorder: a ShearRecorder to go on with (a test sheared in segments, or resumed from a
    checkpoint); distance_m is then counted from its start and no first row is forced.
    total_m: the whole test's distance, when this call shears one segment of it (the
    progress line's time left is then that of the whole test).
    ramp_m: the moving half starts smoothly: over its first ramp_m [m] of travel (counted
    from the recorder's start, so a resumed test goes on where it was) its velocity is
    velocity_m_s * sqrt(displacement / ramp_m), at least 2 % of it - constant acceleration
    from rest - instead of a jump. 0 (default): the full velocity from the first step.
    band_m: the shear band's height for the inertial number [m] (None: 10 d50)."""
    if not distance_m > 0:
        raise ValueError(f"shear distance = {distance_m} m is invalid: expected > 0")
    if not ramp_m >= 0:
        raise ValueError(f"shear start ramp = {ramp_m} m is invalid: expected >= 0 m")
    shear_engines(servo, velocity_m_s, integral_steps, damping)   # (checks the velocity and the damping)
    from ..scene import bonds
    inum = inertial_number(velocity_m_s, d50_m, density_kg_m3, servo.targetStress,
                           band_thickness_d50=10.0 if band_m is None else band_m / d50_m)
    msg = f"shear: v = {velocity_m_s:g} m/s, inertial number I = {inum:.2e}"
    if inum > inertial_limit:
        msg += f"  WARNING: I > {inertial_limit:g}, the test is not quasi-static"
    print(msg, flush=True)
    if recorder is None:
        rec = ShearRecorder(box=box, servo=servo, path=csv_path, target_stress_Pa=servo.targetStress,
                            every_m=record_every_m)
        rec(force=True)
    else:   # go on with a record: distance_m is counted from its start
        rec = recorder
    def velocity_now():
        d = rec.displacement_m()
        return velocity_m_s if d >= ramp_m else velocity_m_s * max(0.02, math.sqrt(d / ramp_m))

    bonds.insert_before_integrator(pyrunner(rec, check_every, label="shearRecorder"))
    t0, it0 = time.time(), O.iter
    last_print, dh0 = t0, rec.displacement_m()
    block = 100       # steps per O.run, adapted to about 5 s of wall time (progress lines)
    try:
        while rec.displacement_m() < distance_m - 1e-12:
            v = velocity_now()
            set_shear_velocity(box, v)
            remaining = distance_m - rec.displacement_m()
            steps = max(1, min(block, int(math.ceil(remaining / (v * O.dt)))))
            if v < velocity_m_s:   # on the ramp: updated every 1 % of its duration 2 ramp / V
                steps = max(1, min(steps, int(0.02 * ramp_m / (velocity_m_s * O.dt))))
            tb = time.time()
            O.run(steps, True)
            now = time.time()
            if steps == block:
                block = max(20, min(5000, int(block * 5.0 / max(now - tb, 1e-3))))
            if progress and (now - last_print > 10 or rec.displacement_m() >= distance_m - 1e-12):
                dh = rec.displacement_m()
                rate = (dh - dh0) / (now - t0) if now > t0 else 0.0
                left = max(0.0, (total_m or distance_m) - dh) / rate if rate > 0 else float("nan")
                print(f"  step {O.iter}  shear {dh * 1e3:6.2f} mm  eps_s {dh / box.geometry.length_m:6.2%}  "
                      f"tau/sigma {rec.running_stress_ratio():.3f}  "
                      f"{rate * 1e3 * 60:.2f} mm/min  time left {left:.0f} s", flush=True)
                last_print = now
        if rec.last_m < distance_m - 1e-9:
            rec(force=True)  # the final row, at the full distance
    finally:
        set_shear_velocity(box, 0.0)
        O.engines = [e for e in O.engines if getattr(e, "label", "") != "shearRecorder"]
    return ShearRun(rows=rec.rows, seconds=time.time() - t0, steps=O.iter - it0, inertial_number=inum)
