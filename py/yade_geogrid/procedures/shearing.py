"""Shearing the box: the shear velocity and its inertial number, the shear-test record
(ShearRecorder, one row per mm), the servo's settings while shearing and the shear itself.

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
from dataclasses import dataclass, field

from yade import O

from .shearbox import ShearBox, horizontal_forces, servo_for_packed_sample, set_shear_velocity

INERTIAL_NUMBER_LIMIT = 1e-3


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
    ("shear_force_N", "horizontal force the sample exerts on the fixed half, the plate and the grid's anchors (the lab's load cell), N"),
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
    ("anchor_force_N", "horizontal force the grid carries to its spheres secured to the fixed half (part of shear_force_N; 0 without a grid), N"),
]


@dataclass
class ShearRecorder:
    """Writes one row of RECORD_COLUMNS each time the moving half has travelled another
    `every_m` (1 mm by default), appending to `path` and flushing every row, so that an
    interrupted run keeps what it recorded. Call it from a PyRunner: each call samples the
    forces and the plate stress, and a row holds their means over the calls since the
    previous row (displacements and strains are the values at the row).

    The shear force is the horizontal reaction of the fixed half plus the plate, as a lab
    load cell on the fixed half measures it; a grid secured to the walls is held by the fixed
    half, so its anchors' reaction (box.anchors) is part of it, and recorded beside it too, as
    is the force driving the moving half. (NewtonIntegrator's local damping opposes the
    velocity of every grain, so on grains carried by the moving half it acts as a drag: the
    drive force then exceeds what the sample carries by that drag, while the fixed-half
    reaction does not include it.)"""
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
    _sums: list = field(default_factory=lambda: [0.0, 0.0, 0.0, 0.0, 0.0, 0])
    fresh: bool = True    # False: continue a record from a saved state() (start_x ... next_m given)

    def __post_init__(self):
        if not self.every_m > 0:
            raise ValueError(f"record interval = {self.every_m} m is invalid: expected > 0")
        self._check_columns()
        if self.fresh:
            self.start()
        elif not all(math.isfinite(v) for v in (self.start_x, self.start_plate, self.height0_m)):
            raise ValueError("a continued ShearRecorder needs start_x, start_plate and height0_m from state()")

    def _check_columns(self):
        """A record to append to must have this recorder's columns (one written by another
        version of the package cannot be continued: its rows would not line up)."""
        if not os.path.exists(self.path) or os.path.getsize(self.path) == 0:
            return
        with open(self.path) as fh:
            names = next((ln for ln in fh if not ln.startswith("#")), "").strip().split(",")
        if names != [n for n, _ in RECORD_COLUMNS]:
            raise ValueError(f"{self.path} has the columns {','.join(names)}: expected "
                             f"{','.join(n for n, _ in RECORD_COLUMNS)} to append to it (a record written by "
                             "another version of yade-geogrid; shear in a new output directory)")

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
        if self._sums[5] == 0:
            return self.rows[-1]["stress_ratio"] if self.rows else float("nan")
        return self._stress_ratio(self._sums[1] / self._sums[5])

    def _stress_ratio(self, shear_force_N):
        """Nominal shear stress over the target normal stress [-] for a mean shear force [N]."""
        return shear_force_N / self.box.geometry.area_m2 / self.target_stress_Pa

    def __call__(self, force=False):
        fm, ff, fp, fa = horizontal_forces(self.box)
        sums = self._sums
        sums[0] += -fm
        sums[1] += ff + fp + fa
        sums[2] += fp
        sums[3] += self.servo.measuredStress
        sums[4] += fa
        sums[5] += 1
        dh = self.displacement_m()
        if not force and dh < self.next_m - 1e-12:
            return None
        g = self.box.geometry
        k = sums[5]
        drive, shear, plate, sigma, anchors = (v / k for v in sums[:5])
        self._sums = [0.0] * 5 + [0]
        dplate = self.servo.displacement - self.start_plate
        row = dict(shear_displacement_mm=dh * 1e3, shear_strain=dh / g.length_m, shear_force_N=shear,
                   shear_stress_kPa=shear / g.area_m2 / 1e3,
                   shear_stress_corrected_kPa=shear / (g.width_m * (g.length_m - dh)) / 1e3,
                   normal_stress_kPa=sigma / 1e3,
                   stress_ratio=self._stress_ratio(shear),
                   plate_displacement_mm=dplate * 1e3, normal_strain=dplate / self.height0_m,
                   moving_half_force_N=drive, plate_force_N=plate, iteration=O.iter, time_s=O.time,
                   anchor_force_N=anchors)
        with open(self.path, "a", newline="") as fh:
            csv.writer(fh, lineterminator="\n").writerow(f"{row[n]:.9g}" for n, _ in RECORD_COLUMNS)
            fh.flush()
        self.rows.append(row)
        self.last_m = dh
        while self.next_m <= dh + 1e-12:
            self.next_m += self.every_m
        return row


#: integral window of the servo while shearing (NormalStressServo.integralWindow): a dense
#: sample dilating at a large fraction of the shear velocity needs the plate to rise at that
#: speed v, for which the proportional servo lags by v / G = v Σkn dt / (α A) - several
#: times the target stress with stiff plate contacts -, a lag that the default window of
#: 10 % never lets the integral part remove.
SHEAR_INTEGRAL_WINDOW = 10.0

#: the collider's verletDist while shearing, as a fraction of the smallest grain sphere's radius
#: (VerletInsertionSortCollider.verletDist, set as a length by shear_engines): the package's
#: collider keeps a pair only while its spheres come within r1 + r2 + 2 verletDist, so a
#: smaller distance keeps fewer pairs for the interaction loop to visit, for more frequent
#: collider runs. The contacts are the same at any setting (its stride logic). On the quick
#: unreinforced sample 0.05 takes about 15 % off a shear step against YADE's default 0.5
#: (benchmarks/results/verlet_dist/). The grains' radius, not the smallest sphere's: a grid's
#: spheres (0.4 of the grains' smallest radius on the quick samples) would set a distance at
#: which the collider runs every fourth step or so (quick TG3 sample: 7-10 % more time per
#: step than at the grains' radius).
SHEAR_VERLET_FRACTION = 0.05


def smallest_grain_radius():
    """The smallest radius [m] of the scene's grain spheres (spheres without the grid's mask
    bit, masks.GRID_MASK); None when there are none."""
    from yade.wrapper import Sphere
    from ..scene.masks import GRID_MASK
    radii = [b.shape.radius for b in O.bodies if isinstance(b.shape, Sphere) and not b.groupMask & GRID_MASK]
    return min(radii) if radii else None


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
    velocity; NewtonIntegrator's local damping set to `damping` (None: left as it is); the
    collider's verletDist SHEAR_VERLET_FRACTION x the smallest grain radius (in a scene
    without grains, that fraction of the smallest sphere's: YADE's negative setting).
    shear() applies them; so does anything that
    times steps of a shear test (benchmarks)."""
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
    r = smallest_grain_radius()
    bonds.labelled("collider").verletDist = SHEAR_VERLET_FRACTION * r if r else -SHEAR_VERLET_FRACTION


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

    bonds.insert_before_integrator(bonds.pyrunner(rec, check_every, label="shearRecorder"))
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
        bonds.remove_labelled("shearRecorder")
    return ShearRun(rows=rec.rows, seconds=time.time() - t0, steps=O.iter - it0, inertial_number=inum)
