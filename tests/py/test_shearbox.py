"""The split shear box, the constant-normal-stress servo and the shear record, on a small
packing of frictional spheres (661 spheres of 5 mm in a 50 x 50 x 30 mm box).

To keep CI short the sample is density-scaled (x100, dt x10) with gravity off (scaling the
density scales the self-weight too) and soft contacts (kn = 1e7 N/m: stiffness number
kn / (sigma_n d) = 1e5); the servo does not depend on the particle mass, it sets the plate
velocity kinematically.
"""
import csv
import math
import os
import subprocess

import numpy as np
import pytest
from yade import O
from yade.utils import sphere
from yade.wrapper import NormalStressServo, Sphere

from yade_geogrid.analysis import records
from yade_geogrid.scene import bonds, masks, materials
from yade_geogrid.procedures import shearbox as sb, shearing

TARGET = 20e3
# 10 mm walls: what the servo's figures below were measured in (they hold the 5 mm spheres,
# shearbox.check_walls_hold); the proportional servo's lag under the packing's creep after a
# step of the target depends on the packing's path, which another wall thickness changes
GEOM = sb.BoxGeometry(length_m=0.05, width_m=0.05, height_m=0.03, headroom_m=0.07, wall_thickness_m=0.01)
PARAMS = materials.SUBBALLAST.replace(kn_N_m=1e7, ks_N_m=5e6, density_kg_m3=2350 * 100)


@pytest.fixture(scope="module")
def consolidated(tmp_path_factory):
    O.reset()
    box = sb.build_box(GEOM)
    sb.sphere_sample(box, 2.5e-3, params=PARAMS, seed=1)
    servo = sb.normal_stress_servo(box, TARGET, max_velocity_m_s=0.5)
    O.engines = sb.engines(box, servo, damping=0.2, gravity=(0, 0, 0))
    O.dt = 1e-6
    steps = sb.consolidate(box, servo)
    path = str(tmp_path_factory.mktemp("shearbox") / "consolidated.yade.gz")
    sb.save_scene(box, path)
    return path, steps


def load(path):
    box = sb.load_scene(path)
    return box, sb.find_servo()


def test_find_servo_finds_the_one_servo_whatever_its_label(consolidated):
    box, servo = load(consolidated[0])
    servo.label = "plate_servo"
    assert sb.find_servo().label == "plate_servo"
    O.engines = [e for e in O.engines if not isinstance(e, NormalStressServo)]
    with pytest.raises(LookupError, match="0 NormalStressServo engines: expected exactly one"):
        sb.find_servo()
    O.engines = O.engines + [sb.normal_stress_servo(box, TARGET), sb.normal_stress_servo(box, TARGET)]
    with pytest.raises(LookupError, match="2 NormalStressServo engines"):
        sb.find_servo()


def plate_stress_from_forces(box, servo):
    f = O.forces.f(box.plate)
    return -f.dot(servo.axis) / servo.area


def test_plate_is_stable_from_first_contact(consolidated):
    """Lift the plate 1 mm off the packed sample and let the servo bring it back: once it
    carries half the target, the plate must never lose contact again (no bouncing), and the
    stress must not overshoot the target by more than 10 %. (A single grain standing proud
    of the surface may be touched and pushed aside first; that is not the plate bouncing.)
    The approach speed matters: at first contact one step adds v dt k / A to the stress per
    closing contact; at 5 mm/s (here 9e-8 m per step) the plate lands without rebound, at
    20 mm/s it was seen to lose contact for some 25 steps after landing. The stress held is
    the mean over the last 5,000 of the 40,000 steps: step by step it fluctuates with a
    standard deviation of about 1.6 % of the target (the grains under the plate rearrange),
    so that one step's value falls outside 2 % about one time in five, and which step does
    depends on round-off (the order in which contact forces are summed)."""
    box, servo = load(consolidated[0])
    p = O.bodies[box.plate].state
    p.pos = p.pos + (0, 0, 1e-3)
    sb.servo_for_packed_sample(servo, max_velocity_m_s=0.005)
    watch = dict(loaded=False, lost=0, peak=0.0, last=[])

    def monitor():
        watch["peak"] = max(watch["peak"], servo.measuredStress)
        if servo.measuredStress >= 0.5 * TARGET:
            watch["loaded"] = True
        if watch["loaded"] and not servo.touching:
            watch["lost"] += 1
        if O.iter >= start + 35000:
            watch["last"].append(servo.measuredStress)

    start = O.iter
    bonds.insert_before_integrator(bonds.pyrunner(monitor, 1))
    O.run(40000, True)
    held = np.mean(watch["last"])
    print(f"re-approach: peak {watch['peak'] / TARGET:.3f} x target, steps without contact once loaded: "
          f"{watch['lost']}, final {servo.measuredStress / TARGET:.3f} x target, mean of the last 5,000 steps "
          f"{held / TARGET:.4f} (sd {np.std(watch['last']) / TARGET:.4f}) x target")
    assert watch["loaded"]
    assert watch["lost"] == 0
    assert watch["peak"] <= 1.10 * TARGET
    assert held == pytest.approx(TARGET, rel=0.02)


def test_servo_reaches_target_and_measures_the_plate_force(consolidated):
    box, servo = load(consolidated[0])
    O.step()
    assert servo.measuredStress == pytest.approx(TARGET, rel=0.01)
    # measuredStress against the plate's force computed independently from O.forces
    for _ in range(5):
        O.step()
        assert servo.measuredStress == pytest.approx(plate_stress_from_forces(box, servo), rel=1e-12)
    assert servo.contactStiffness > 0


def test_servo_holds_during_shear_and_the_box_balances(consolidated, tmp_path):
    box, servo = load(consolidated[0])
    servo.maxVelocity = 0.05
    out = str(tmp_path / "shear.csv")
    run = shearing.shear(box, servo, 0.001, 1.0e-3, out, d50_m=5e-3, density_kg_m3=PARAMS.density_kg_m3,
                   record_every_m=0.25e-3, progress=False)
    rows = records.read_csv(out)
    assert len(rows) == 5 and len(run.rows) == 5
    assert [round(r["shear_displacement_mm"], 1) for r in rows] == [0.0, 0.3, 0.5, 0.8, 1.0]
    # the servo holds the target within 2 % (mean over the shear, each row a mean itself)
    mean_sigma = sum(r["normal_stress_kPa"] for r in rows[1:]) / len(rows[1:])
    assert mean_sigma == pytest.approx(TARGET / 1e3, rel=0.02)
    assert rows[-1]["stress_ratio"] > 0.1  # it does shear
    # what the progress line shows between rows is the mean so far of the next row
    rec = shearing.ShearRecorder(box=box, servo=servo, path=str(tmp_path / "running.csv"), target_stress_Pa=TARGET,
                           every_m=1.0)
    rec(force=True)         # the first row, at the start (as shear() writes it)
    for _ in range(5):
        O.step()
        rec()
    so_far = rec.running_stress_ratio()
    _, ff, fp, fa = sb.horizontal_forces(box)
    assert fa == 0 and box.anchors == []   # no grid
    sixth = (ff + fp) / GEOM.length_m / GEOM.width_m / TARGET
    row = rec(force=True)   # samples the same forces once more: the row is the mean of six
    assert row["stress_ratio"] == pytest.approx((5 * so_far + sixth) / 6, rel=1e-12)
    assert rec.running_stress_ratio() == row["stress_ratio"]
    # Quasi-static equilibrium: stop the box, let the sample come to rest under the servo;
    # then the drive force on the moving half balances the fixed half plus the plate.
    sb.set_shear_velocity(box, 0.0)
    sb.consolidate(box, servo, tolerance=0.02, unbalanced=0.005)
    drive = carried = 0.0
    for _ in range(100):
        O.run(20, True)
        fm, ff, fp, _ = sb.horizontal_forces(box)
        drive += -fm
        carried += ff + fp
    print(f"shear 1 mm: mean plate stress {mean_sigma:.3f} kPa (target {TARGET / 1e3:g}); at rest: drive "
          f"{drive / 100:.2f} N, fixed half + plate {carried / 100:.2f} N ({drive / carried - 1:+.2%})")
    assert carried > 0
    assert drive == pytest.approx(carried, rel=0.02)
    assert servo.measuredStress == pytest.approx(TARGET, rel=0.02)


@pytest.mark.parametrize("integral_steps", [0, 400])
def test_step_change_of_target_converges_without_large_overshoot(consolidated, integral_steps):
    """Target 20 -> 30 kPa, with the proportional (PFC) servo and with the settings used while
    shearing. Overshoot is measured on 100-step means (the stress of the packing, not of
    single contacts) as a fraction of the step."""
    box, servo = load(consolidated[0])
    new = 1.5 * TARGET
    servo.targetStress = new
    if integral_steps:
        sb.servo_for_packed_sample(servo, integral_steps=integral_steps)
    window, history = [], []
    for _ in range(30000):
        O.step()
        window.append(servo.measuredStress)
        if len(window) == 100:
            history.append(sum(window) / 100)
            window = []
    overshoot = (max(history) - new) / (new - TARGET)
    print(f"step change {TARGET:g} -> {new:g} Pa, integralSteps {integral_steps}: overshoot {overshoot:.1%} "
          f"of the step, final {history[-1]:.0f} Pa, mean of the last 3,000 steps {sum(history[-30:]) / 30:.0f} Pa")
    assert overshoot <= 0.10
    # converged: the mean over the last 3,000 steps (a tenth of the run) within 1 % of the
    # target. (A single 100-step window can land on a rearrangement of the packing, during
    # which the proportional servo lags by v / G: one such window read 1.04 % low.)
    assert sum(history[-30:]) / 30 == pytest.approx(new, rel=0.01)


def test_record_csv_has_units_and_appends(consolidated, tmp_path):
    box, servo = load(consolidated[0])
    out = str(tmp_path / "rec.csv")
    rec = shearing.ShearRecorder(box=box, servo=servo, path=out, target_stress_Pa=TARGET, every_m=1e-3)
    O.step()
    rec(force=True)
    # a second recorder on the same file (a resumed run) appends rows, not a second header
    rec2 = shearing.ShearRecorder(box=box, servo=servo, path=out, target_stress_Pa=TARGET, every_m=1e-3)
    O.step()
    rec2(force=True)
    with open(out) as fh:
        lines = fh.read().splitlines()
    assert lines[0].startswith("# shear_displacement_mm: horizontal displacement of the moving half, mm")
    assert "normal_strain: plate displacement / initial sample height, compression positive" in lines[0]
    header = next(csv.reader([lines[1]]))
    assert header == [n for n, _ in shearing.RECORD_COLUMNS]
    assert len(lines) == 4
    assert len(records.read_csv(out)) == 2
    with open(out, "rb") as fh:
        raw = fh.read()
    assert b"\r" not in raw and raw.count(b"\n") == 4     # one line ending (LF) for header and rows alike
    # a record with other columns (another version's) is refused, not appended to
    lines[1] = lines[1].replace(",anchor_force_N", "")
    with open(out, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match="has the columns .* expected .*anchor_force_N to append to it"):
        shearing.ShearRecorder(box=box, servo=servo, path=out, target_stress_Pa=TARGET, every_m=1e-3)


def test_inertial_number_formula_and_warning(capsys):
    # I = (v / (10 d50)) d50 sqrt(rho / sigma)
    assert shearing.inertial_number(0.02, 3.3e-3, 2350, 6.7e3) == pytest.approx(0.02 / 10 * math.sqrt(2350 / 6.7e3))
    assert shearing.inertial_number(0.02, 3.3e-3, 2350, 6.7e3, band_thickness_d50=20) == pytest.approx(
        0.02 / 20 * math.sqrt(2350 / 6.7e3))


@pytest.mark.parametrize("kwargs, name", [
    (dict(targetStress=-6.7e3), "targetStress"), (dict(targetStress=0.0), "targetStress"),
    (dict(area=0.0), "area"), (dict(area=-0.09), "area"), (dict(gain=1.5), "gain"), (dict(gain=0.0), "gain"),
    (dict(maxVelocity=0.0), "maxVelocity"), (dict(stiffnessInterval=0), "stiffnessInterval"),
    (dict(integralSteps=-1.0), "integralSteps"),
])
def test_bad_servo_settings_rejected_when_set(kwargs, name):
    with pytest.raises(ValueError, match=name + " = "):
        NormalStressServo(**kwargs)


def test_bad_plate_rejected_before_any_step():
    box = sb.build_box(GEOM)
    for ids, msg in (([], "ids is empty"), ([999], "999, which is not a body")):
        servo = NormalStressServo(ids=ids, targetStress=TARGET, area=GEOM.area_m2)
        O.engines = sb.engines(box, servo)
        O.dt = 1e-6
        with pytest.raises(Exception, match=msg):
            O.step()
        assert O.iter == 0
    O.bodies[box.plate].state.blockedDOFs = "XYZ"
    servo = NormalStressServo(ids=[box.plate], targetStress=TARGET, area=GEOM.area_m2)
    O.engines = sb.engines(box, servo)
    with pytest.raises(Exception, match="must have its translations blocked"):
        O.step()
    with pytest.raises(ValueError, match="normal stress = -6700"):
        sb.normal_stress_servo(box, -6.7e3)
    with pytest.raises(ValueError, match="length_m = -0.3"):
        sb.BoxGeometry(length_m=-0.3)
    with pytest.raises(ValueError, match="moving = 'middle'"):
        sb.build_box(GEOM, moving="middle")


def test_parallel_servo_without_mpi_is_refused_at_its_first_step():
    # parallelMode sums the plate's force and stiffness over MPI ranks: in a YADE built
    # without MPI (CI's) it is an error naming the setting, before the plate moves
    import yade.config
    if "MPI" in yade.config.features:
        pytest.skip("this YADE has MPI: parallelMode is valid here (benchmarks/mpi_probe.py servo)")
    box = sb.build_box(GEOM)
    servo = NormalStressServo(ids=[box.plate], targetStress=TARGET, area=GEOM.area_m2, parallelMode=True)
    O.engines = sb.engines(box, servo)
    O.dt = 1e-6
    z0 = O.bodies[box.plate].state.pos[2]
    with pytest.raises(RuntimeError, match="parallelMode is True, but this YADE is built without MPI"):
        O.step()
    assert O.bodies[box.plate].state.pos[2] == z0 and servo.velocity == 0


def test_load_scene_names_a_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="nothing-here.yade.gz not found"):
        sb.load_scene(str(tmp_path / "nothing-here.yade.gz"))


def test_load_scene_explains_a_scene_whose_classes_changed(tmp_path):
    # A scene saved while a class had other attributes (here: one renamed in the archive,
    # which XML makes editable) cannot be read; the message says why and what to do. (Its
    # sidecar names the present class layout, so that O.load itself meets the change.)
    import json
    O.reset()
    O.materials.append(materials.make_material(materials.GEOGRID))
    path = str(tmp_path / "old.yade.xml")
    O.save(path)
    with open(path + ".json", "w") as fh:
        json.dump({"class_layout": sb.class_layout()}, fh)
    with open(path) as fh:
        text = fh.read()
    assert "<pbKn>" in text
    with open(path, "w") as fh:
        fh.write(text.replace("<pbKn>", "<pbKnOfAnOlderBuild>").replace("</pbKn>", "</pbKnOfAnOlderBuild>"))
    with pytest.raises(RuntimeError, match="old.yade.xml could not be loaded .*saved by another build"):
        sb.load_scene(path)
    O.reset()


@pytest.mark.skipif(not os.path.exists(os.path.join(os.path.dirname(__file__), "..", "..", "build", "yade.env")),
                    reason="needs the set-up of scripts/bootstrap")
def test_shear_record_sees_the_forces_with_two_threads(consolidated, tmp_path):
    # The recorder runs inside a step (a PyRunner): with several OpenMP threads the force
    # container must be synchronised before it is read, or every force reads zero.
    script = tmp_path / "shear2.py"
    script.write_text(
        "import os, sys\nfrom yade import O\nfrom yade_geogrid.procedures import shearbox as sb, shearing\n"
        f"box = sb.load_scene({consolidated[0]!r})\n"
        "servo = sb.find_servo()\n"
        "servo.maxVelocity = 0.05\nassert O.numThreads == 2, O.numThreads\n"
        f"run = shearing.shear(box, servo, 0.001, 0.5e-3, {str(tmp_path / 'shear.csv')!r}, d50_m=5e-3, "
        f"density_kg_m3={PARAMS.density_kg_m3}, record_every_m=0.25e-3, progress=False)\n"
        "sys.stdout.flush()\nos._exit(0)\n")
    yade = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "yade")
    r = subprocess.run([yade, "-j2", "-n", "-x", str(script)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    rows = records.read_csv(str(tmp_path / "shear.csv"))
    assert len(rows) == 3 and rows[-1]["stress_ratio"] > 0.1
    assert all(r["shear_force_N"] != 0 and r["moving_half_force_N"] != 0 for r in rows[1:])


@pytest.mark.parametrize("thickness", [0.01, sb.BoxGeometry().wall_thickness_m])
@pytest.mark.parametrize("moving", ["lower", "upper"])
def test_the_other_half_stays_closed_at_the_shear_plane_over_the_whole_travel(moving, thickness):
    # After the moving half has travelled 30 mm (the lab test) and 60 mm (the walls' travel
    # allowance), every point of the fixed half's footprint at the shear plane lies either
    # over the moving half's interior or on a face of one of its walls: no grain can leave
    # the fixed half through the strip the moving half uncovers, whether the walls are thinner
    # than the travel (10 mm) or not (the default).
    O.reset()
    g = sb.BoxGeometry(wall_thickness_m=thickness)
    box = sb.build_box(g, moving=moving)
    half = g.shear_plane_z_m
    for d in (0.03, 0.2 * g.length_m):
        for i in box.moving:
            O.bodies[i].state.pos += (d, 0, 0)

        def closed(x, y):
            if d < x < g.length_m + d:           # over the moved half's grains
                return True
            for i in box.moving:
                b = O.bodies[i]
                c, e = b.state.pos, b.shape.extents
                face = c[2] + e[2] if moving == "lower" else c[2] - e[2]
                if abs(face - half) < 1e-9 and abs(x - c[0]) <= e[0] + 1e-12 and abs(y - c[1]) <= e[1] + 1e-12:
                    return True
            return False
        for x in [k * g.length_m / 60 for k in range(61)]:
            for y in (0.001, g.width_m / 2, g.width_m - 0.001):
                assert closed(x, y), (moving, d, x, y)
        for i in box.moving:
            O.bodies[i].state.pos -= (d, 0, 0)
    O.reset()


def test_the_start_ramp_accelerates_uniformly_from_rest(consolidated, tmp_path):
    # Over the ramp the velocity is V sqrt(d / ramp): uniform acceleration V^2 / (2 ramp) from
    # rest, the ramp taking 2 ramp / V of simulated time (against ramp / V at full speed).
    # It is updated every 1 % of that time, over which the acceleration adds 1 % of V: the
    # velocity lags the law by at most that (1.2 % allowed: the time stepper may lengthen
    # the step within an update). Beyond the ramp (and the update that crosses it) it is V.
    box, servo = load(consolidated[0])
    v, ramp = 0.001, 0.2e-3
    x0, t0 = O.bodies[box.moving[0]].state.pos[0], O.time
    seen = []
    bonds.insert_before_integrator(bonds.pyrunner(
        lambda: seen.append((O.bodies[box.moving[0]].state.pos[0] - x0, O.bodies[box.moving[0]].state.vel[0], O.time)),
        5, label="rampProbe"))
    shearing.shear(box, servo, v, 0.3e-3, str(tmp_path / "ramp.csv"), d50_m=5e-3, density_kg_m3=PARAMS.density_kg_m3,
             progress=False, ramp_m=ramp)
    on_ramp = [(d, u) for d, u, _ in seen if d < ramp - 1e-12]
    assert len(on_ramp) > 100
    for d, u in on_ramp:
        law = v * max(0.02, math.sqrt(d / ramp))
        assert law - 0.012 * v <= u <= law + 1e-12
    assert all(u == v for d, u, _ in seen if d > ramp * 1.03)
    t_ramp = next(t for d, _, t in seen if d >= ramp) - t0
    # starting at 2 % of V shortens it by up to 2 %, the 1 % lag lengthens it by up to 1 %
    assert t_ramp == pytest.approx(2 * ramp / v, rel=0.03)


@pytest.mark.parametrize("kwargs, value", [(dict(velocity_m_s=0.0), "shear velocity = 0.0"),
                                           (dict(distance_m=-1e-3), "shear distance = -0.001"),
                                           (dict(damping=1.5), "shear damping = 1.5"),
                                           (dict(ramp_m=-1e-4), "shear start ramp = -0.0001 m")])
def test_bad_shear_arguments_are_refused_before_any_step(consolidated, tmp_path, kwargs, value):
    box, servo = load(consolidated[0])
    it = O.iter
    args = dict(velocity_m_s=0.001, distance_m=1e-3)
    args.update({k: v for k, v in kwargs.items() if k in args})
    with pytest.raises(ValueError, match=value):
        shearing.shear(box, servo, args["velocity_m_s"], args["distance_m"], str(tmp_path / "s.csv"), d50_m=5e-3,
                 density_kg_m3=PARAMS.density_kg_m3, progress=False, damping=kwargs.get("damping"),
                 ramp_m=kwargs.get("ramp_m", 0.0))
    assert O.iter == it and not (tmp_path / "s.csv").exists()


def test_shear_engines_set_servo_and_damping_and_refuse_bad_values(consolidated):
    box, servo = load(consolidated[0])
    newton = bonds.labelled("newton")
    before = (servo.maxVelocity, newton.damping)
    assert before == (0.5, 0.2)   # the fixture's
    for kwargs, msg in ((dict(velocity_m_s=-0.01), "shear velocity = -0.01 m/s"),
                        (dict(velocity_m_s=0.01, damping=1.0), "shear damping = 1.0")):
        with pytest.raises(ValueError, match=msg):
            shearing.shear_engines(servo, **kwargs)
        assert (servo.maxVelocity, newton.damping) == before
    # the plate free to rise up to the shear velocity, and the damping asked for
    shearing.shear_engines(servo, 2.0, damping=0.0)
    assert (servo.maxVelocity, newton.damping) == (2.0, 0.0)
    # the collider's distance: a fraction of the grains' smallest radius, whatever a grid's spheres
    grains = [b.shape.radius for b in O.bodies if isinstance(b.shape, Sphere)]
    collider = bonds.labelled("collider")
    assert collider.verletDist == pytest.approx(shearing.SHEAR_VERLET_FRACTION * min(grains), rel=1e-12)
    O.bodies.append(sphere((0, 0, 10), min(grains) / 4, fixed=True, mask=masks.GRID_GROUP_MASK))
    shearing.shear_engines(servo, 2.0)
    assert collider.verletDist == pytest.approx(shearing.SHEAR_VERLET_FRACTION * min(grains), rel=1e-12)
    O.bodies.append(sphere((0, 0, 11), min(grains) / 2, fixed=True))   # a grain smaller than the others
    shearing.shear_engines(servo, 2.0)
    assert collider.verletDist == pytest.approx(shearing.SHEAR_VERLET_FRACTION * min(grains) / 2, rel=1e-12)


def test_the_plugin_classes_listed_are_those_it_registers():
    # the layout digest covers every class of the plugin: the YADE_PLUGIN lists of its sources
    import glob
    import re
    src = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "pkg", "geogrid")
    registered = set()
    for f in glob.glob(os.path.join(src, "*.cpp")):
        for m in re.finditer(r"YADE_PLUGIN\(\((.*?)\)\);", open(f).read()):
            registered |= set(m.group(1).split(")("))
    assert registered and registered == set(sb.PLUGIN_CLASSES)


def test_a_scene_of_another_class_layout_is_refused_before_it_is_read(consolidated, tmp_path):
    import json
    import shutil
    path, _ = consolidated
    with open(path + ".json") as fh:
        d = json.load(fh)
    assert d["class_layout"] == sb.class_layout() and len(d["class_layout"]) == 16
    for saved in ("0123456789abcdef", None):   # another build's, and a scene from before the digest
        other = str(tmp_path / f"other_{saved}.yade.gz")
        shutil.copy(path, other)
        with open(other + ".json", "w") as fh:
            json.dump({**d, "class_layout": saved} if saved else {k: v for k, v in d.items() if k != "class_layout"}, fh)
        O.reset()
        with pytest.raises(RuntimeError, match=f"class layout {saved or 'not recorded'}, expected {d['class_layout']}"):
            sb.load_scene(other)
        assert len(O.bodies) == 0   # refused before O.load
    # a scene saved by a build before one of the plugin's ADDED_CLASSES (and so before those
    # added after it), whose layout of the others is this one's, is read
    for k, added in enumerate(sb.ADDED_CLASSES):
        older = str(tmp_path / f"older_{added}.yade.gz")
        shutil.copy(path, older)
        without = sb.class_layout(tuple(c for c in sb.PLUGIN_CLASSES if c not in sb.ADDED_CLASSES[k:]))
        assert without != d["class_layout"]
        with open(older + ".json", "w") as fh:
            json.dump({**d, "class_layout": without}, fh)
        O.reset()
        sb.load_scene(older)
        assert len(O.bodies) > 0


def test_a_copied_scene_does_not_write_into_the_records_it_was_copied_from(tmp_path):
    # a run's recorders name files of the run's folder; a copy of its scene loaded elsewhere
    # (a benchmark, a user's experiment) must not append to them
    from yade.wrapper import FabricTensorRecorder
    O.reset()
    box = sb.build_box(GEOM)
    run, copy = tmp_path / "run", tmp_path / "copy"
    run.mkdir()
    copy.mkdir()
    O.engines = O.engines + [FabricTensorRecorder(file=str(run / "fabric.csv"), iterPeriod=1, label="fabric")]
    sb.save_scene(box, str(run / "checkpoint.yade.gz"))
    for f in ("checkpoint.yade.gz", "checkpoint.yade.gz.json"):
        (copy / f).write_bytes((run / f).read_bytes())
    sb.load_scene(str(copy / "checkpoint.yade.gz"))
    assert bonds.labelled("fabric").file == str(copy / "fabric.csv")
    sb.load_scene(str(run / "checkpoint.yade.gz"))   # where it was saved: its own records
    assert bonds.labelled("fabric").file == str(run / "fabric.csv")
