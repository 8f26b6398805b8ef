"""The shear test end to end on a tiny reinforced sample, interrupted and resumed; the
campaign's table and report."""
import dataclasses
import math
import os

import pytest

from yade_geogrid.analysis import records, report
from yade_geogrid.scene import masks
from yade_geogrid.procedures import shearbox as sb, shearing
from yade_geogrid.runs import campaign, direct_shear
from yade_geogrid.analysis.run_folder import PREPARED_FIELDS, RunFolder

from test_subballast import SMALL, SMALL_BOX

CASE = direct_shear.ShearCase(grid="TG3", normal_stress_Pa=6.7e3, preset="quick", seed=2, distance_m=0.003,
                          velocity_m_s=0.2, checkpoint_mm=1.0, servo_integral_steps=100)


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    root = str(tmp_path_factory.mktemp("campaign"))
    out = os.path.join(root, "TG3_6.7kPa_s2")      # a campaign run's directory name: <group>_s<seed>
    first = direct_shear.run_shear(CASE, out, preset=SMALL, geometry=SMALL_BOX, progress=False, stop_after_m=0.001)
    interrupted = RunFolder(out).read_state()
    summary = direct_shear.run_shear(CASE, out, preset=SMALL, geometry=SMALL_BOX, progress=False)
    return root, out, first, interrupted, summary


def test_interrupted_run_stops_at_a_checkpoint_and_resumes(tiny_run):
    root, out, first, interrupted, summary = tiny_run
    assert first is None
    assert interrupted.checkpoint and 0.9e-3 <= interrupted.recorder["next_m"] - 1e-3 <= 1.1e-3
    rows = records.read_csv(os.path.join(out, "results.csv"))
    mm = [r["shear_displacement_mm"] for r in rows]
    assert mm == sorted(mm) and len(set(round(m) for m in mm)) == len(mm)        # no row twice
    assert mm[0] == pytest.approx(0.0, abs=1e-9) and mm[-1] == pytest.approx(3.0, abs=0.05)


def test_summary_keys_ranges_and_files(tiny_run):
    root, out, first, interrupted, summary = tiny_run
    for k in ("peak_stress_ratio", "shear_strain_at_peak", "normal_strain_at_10pct", "max_inertial_number",
              "n_clumps", "n_grid_spheres", "seconds"):
        assert k in summary
    assert 0 < summary["peak_stress_ratio"] < math.inf
    rows = records.read_csv(os.path.join(out, "results.csv"))
    assert summary["shear_strain_at_peak"] in [r["shear_strain"] for r in rows]     # the peak is a recorded row
    assert summary["peak_stress_ratio"] == max(r["stress_ratio"] for r in rows)     # ... and the column's maximum
    assert len(rows) == 4 and all(r["iteration"] < q["iteration"] for r, q in zip(rows, rows[1:]))   # 0, 1, 2, 3 mm
    fabric = records.read_csv(os.path.join(out, "fabric.csv"))
    eps = [r["shear_strain"] for r in fabric]
    assert len(fabric) >= 4 and eps == sorted(eps) and eps[-1] <= 0.003 / SMALL_BOX.length_m + 1e-3
    assert all(r["n_contacts"] > 0 and r["F11"] >= r["F22"] >= r["F33"] > 0 for r in fabric)
    assert all(abs(r["F11"] + r["F22"] + r["F33"] - 1) < 1e-9 for r in fabric)     # a fabric tensor's trace is 1
    assert abs(summary["normal_strain_at_10pct"]) < 0.1
    assert summary["n_clumps"] > 100 and summary["n_grid_spheres"] > 100
    d50 = SMALL.curve.size_at(50) / 1e3
    assert summary["max_inertial_number"] == pytest.approx(
        shearing.inertial_number(0.2, d50, SMALL.params.density_kg_m3, 6.7e3, band_thickness_d50=summary["shear_band_m"] / d50),
        rel=1e-6)
    assert summary["seconds"] > 0
    assert summary["geometry"] == dataclasses.asdict(SMALL_BOX)    # the box it ran in, for the report's settings check
    s = summary["sample"]
    assert s["grid_mass_scale"] >= 1 and s["timestep_after_release_s"] <= s["grains_timestep_s"] * (1 + 1e-9)
    assert s["relaxed_plate_stress_kPa"] == pytest.approx(SMALL.compaction_stress_Pa / 1e3, rel=0.02)
    # the plate's load passes through the grid into the lower layer: with frictionless side
    # walls the base carries the plate's stress plus the sample's weight (a grid carrying the
    # upper layer as a drum left the base with the lower layer's weight alone, 2 % of it)
    assert SMALL_BOX.wall_friction == 0
    assert s["relaxed_base_stress_kPa"] >= s["relaxed_plate_stress_kPa"]
    for f in ("results.csv", "fabric.csv", "polar.csv", "force_profile_0.csv", "grid_strain_0.csv.gz", "summary.json",
              "shear.png", "fabric.png", "prepared.yade.gz", "checkpoint.yade.gz"):
        assert os.path.getsize(os.path.join(out, f)) > 0, f
    assert rows[0]["normal_stress_kPa"] == pytest.approx(6.7, rel=0.02)    # consolidated before shearing
    # consolidated with the preparation's damping, sheared (and checkpointed) with the shear's
    from yade_geogrid.scene import bonds
    sb.load_scene(os.path.join(out, "checkpoint.yade.gz"))
    assert SMALL.shear_damping != SMALL.damping
    assert bonds.labelled("newton").damping == summary["shear_damping"] == SMALL.shear_damping
    # consolidated and sheared with the clump stepper
    assert type(bonds.labelled("timestepper")).__name__ == summary["levers"]["time_stepper"] == "ClumpStiffnessTimeStepper"


def test_the_shear_force_counts_what_the_grid_carries_to_the_fixed_half(tiny_run):
    """The grid's secured spheres are held by the fixed half: the force the grid carries to
    them is part of the fixed half's reaction, and with it the shear force balances the force
    driving the moving half. What is left between the two is the rate of change of the
    sample's momentum (the tiny run shears undamped). Over the first millimetre that is the
    momentum the grains take up as the moving half sets them going: at most the whole
    sample's mass times the shear velocity, over the row's duration (the lower layer's
    alone would give 6.1 N against a residual of 4.5 N in one run). From then on the velocity
    is steady and the residual was 0.3-0.4 % of the drive at the 2 and 3 mm rows; 2 % is the
    bound there. The anchors carry over 5 % of the drive at every row (over half of it in that
    run), so that leaving them out fails."""
    from yade import O
    out = tiny_run[1]
    rows = records.read_csv(os.path.join(out, "results.csv"))
    box = sb.load_scene(os.path.join(out, "checkpoint.yade.gz"))
    mass = sum(b.state.mass for b in O.bodies if b is not None and b.isClump)
    assert len(rows) == 4
    first = rows[1]
    momentum_rate = mass * CASE.velocity_m_s / (first["time_s"] - rows[0]["time_s"])
    assert 0 < first["moving_half_force_N"] - first["shear_force_N"] < momentum_rate
    for r in rows[1:]:
        drive, shear, anchors = r["moving_half_force_N"], r["shear_force_N"], r["anchor_force_N"]
        if r is not first:
            assert shear == pytest.approx(drive, rel=0.02)
        assert anchors > 0.05 * drive
    grid = {b.id for b in O.bodies if b.groupMask & masks.GRID_MASK}
    assert box.anchors and set(box.anchors) <= grid
    assert all(O.bodies[i].state.blockedDOFs == "xy" for i in box.anchors)


def test_a_stored_sample_of_another_box_is_refused(tiny_run, tmp_path):
    """A sample store made by a version whose box differed (thinner walls) must not be sheared
    as if it were this box's sample."""
    import json
    import shutil
    from yade import O
    out = tiny_run[1]
    key = direct_shear.sample_key(CASE, SMALL)
    store = tmp_path / "store" / key
    store.mkdir(parents=True)
    for f in ("prepared.yade.gz", "prepared.yade.gz.json"):
        shutil.copy(os.path.join(out, f), store / f)
    side = json.loads((store / "prepared.yade.gz.json").read_text())
    side["geometry"]["wall_thickness_m"] = 0.01
    (store / "prepared.yade.gz.json").write_text(json.dumps(side))
    state = RunFolder(out).read_state()
    (store / "prepared.json").write_text(json.dumps({k: getattr(state, k) for k in PREPARED_FIELDS}))
    with pytest.raises(ValueError, match=r"prepared in another box: wall_thickness_m 0.01 \(expected 0.05\)"):
        direct_shear.run_shear(CASE, str(tmp_path / "run"), preset=SMALL, geometry=SMALL_BOX, progress=False,
                               samples_dir=str(tmp_path / "store"))
    assert O.iter == 0


def test_summary_micromechanics_at_the_snapshots(tiny_run):
    # 3 mm of the 60 mm box: the snapshots at eps_s = 0 and 5 %, not the one at 10 %
    root, out, first, interrupted, summary = tiny_run
    assert sorted(summary["force_principal_direction_deg"]) == ["0", "5"]
    snaps = records.read_polar(os.path.join(out, "polar.csv"))
    assert summary["force_principal_direction_deg"]["5"] == snaps[1]["force_principal_direction_deg"]
    assert all(-90 <= t <= 180 for t in summary["force_principal_direction_deg"].values())
    layers = summary["layer_mean_contact_force_N"]
    assert sorted(layers) == ["0", "5"] and all(sorted(v) == ["bottom", "shear_plane", "top"] for v in layers.values())
    # the run's last checkpoint is the scene of its 5 % snapshot: each layer's figure is the
    # mean |Fn + Fs| of the sphere-sphere contacts carrying a normal force (not within one
    # clump, not between two grid spheres) whose contact point lies in the layer, counted
    # here from the interactions themselves
    from yade import O
    box = sb.load_scene(os.path.join(out, "checkpoint.yade.gz"))
    zc, top = box.geometry.shear_plane_z_m, box.plate_bottom_z()
    spheres = {b.id for b in O.bodies if b.shape.__class__.__name__ == "Sphere"}
    grid = {b.id for b in O.bodies if b.groupMask & masks.GRID_MASK}

    def counted(i):
        return (i.isReal and i.id1 in spheres and i.id2 in spheres and i.phys.normalForce.norm() > 0
                and not (i.id1 in grid and i.id2 in grid)
                and not (O.bodies[i.id1].isClumpMember and O.bodies[i.id1].clumpId == O.bodies[i.id2].clumpId))
    for name, (lo, hi) in (("shear_plane", (zc - 0.01, zc + 0.01)), ("top", (top - 0.02, top)), ("bottom", (0, 0.02))):
        f = [(i.phys.normalForce + i.phys.shearForce).norm() for i in O.interactions
             if counted(i) and lo <= i.geom.contactPoint[2] <= hi]
        assert f and layers["5"][name] == pytest.approx(sum(f) / len(f), rel=1e-9), name
    strains = summary["grid_strain_pct"]
    assert sorted(strains) == ["5"]
    b = records.BondStrains.read_csv(os.path.join(out, "grid_strain_5.csv.gz"))
    assert strains["5"]["max"] == pytest.approx(100 * b.strain.max()) and strains["5"]["max"] >= strains["5"]["mean"]


def test_paraview_files_of_the_first_snapshot(tiny_run):
    out, summary = tiny_run[1], tiny_run[4]
    import numpy as np
    import vtk_legacy
    grains = vtk_legacy.read(os.path.join(out, "paraview_0_grains.vtk"))
    assert len(grains["POINTS"]) == summary["n_spheres"] - summary["n_grid_spheres"]
    grid = vtk_legacy.read(os.path.join(out, "paraview_0_grid.vtk"))
    assert len(grid["POINTS"]) == summary["n_grid_spheres"]
    strains = records.BondStrains.read_csv(os.path.join(out, "grid_strain_0.csv.gz"))
    assert len(grid["LINES"]) == len(strains.strain) > 0
    assert np.allclose(grid["cell"]["axial_strain"], strains.strain, rtol=1e-6, atol=1e-12)
    walls = vtk_legacy.read(os.path.join(out, "paraview_0_walls.vtk"))
    # the box's 9 walls and the plate; the guard walls were removed before the shear
    assert len(walls["CELLS"]) == 10
    lo, hi = walls["POINTS"].min(axis=0), walls["POINTS"].max(axis=0)
    assert np.all(lo < 0) and hi[0] > SMALL_BOX.length_m and hi[1] > SMALL_BOX.width_m and hi[2] > SMALL_BOX.height_m


def test_report_from_the_csvs(tiny_run):
    root, out = tiny_run[:2]
    table = report.report(root)
    assert list(table) == ["TG3_6.7kPa"]
    r = table["TG3_6.7kPa"]
    figs = report.case_figures(os.path.join(out, "results.csv"))
    assert r["seeds"] == [2] and r["peak_stress_ratio"] == figs["peak_stress_ratio"]
    assert r["peak_stress_ratio"] == pytest.approx(tiny_run[4]["peak_stress_ratio"], rel=1e-6)
    assert not r["all_reached_10pct"]
    text = open(os.path.join(root, "REPORT.md")).read()
    assert "| TG3_6.7kPa | 1 |" in text
    for png in ("shear_reinforced_6.7kPa.png", "polar_TG3_6.7kPa.png", "force_profile_6.7kPa_5pct.png",
                "grid_strain_TG3_6.7kPa_5pct.png"):
        assert os.path.getsize(os.path.join(root, png)) > 0
    assert not os.path.exists(os.path.join(root, "grid_strain_TG3_6.7kPa_10pct.png"))   # 3 mm: short of 10 %
    # the micromechanics table: the one run's summary figures (no spread), none at 10 %
    micro = r["micromechanics"]
    s = tiny_run[4]
    assert micro["theta_r 5 %"][0] == s["force_principal_direction_deg"]["5"] and math.isnan(micro["theta_r 5 %"][1])
    assert micro["F shear_plane 5 %"][0] == s["layer_mean_contact_force_N"]["5"]["shear_plane"]
    assert micro["grid max 5 %"][0] == s["grid_strain_pct"]["5"]["max"]
    assert micro["theta_r 10 %"] is None and micro["grid mean 10 %"] is None
    assert "## Micromechanics" in text and r["mean_stress_ratio_2_10"] == pytest.approx(s["mean_stress_ratio_2_10"])


def test_another_case_in_the_same_directory_is_refused(tiny_run):
    out = tiny_run[1]
    with pytest.raises(ValueError, match="another case"):
        direct_shear.run_shear(direct_shear.ShearCase(grid="none", distance_m=0.002), out, preset=SMALL, geometry=SMALL_BOX,
                           progress=False)


def test_the_servo_integral_window_reaches_the_shear_and_old_runs_read_as_the_default(tiny_run, tmp_path):
    out = tiny_run[1]
    sb.load_scene(os.path.join(out, "checkpoint.yade.gz"))
    servo = sb.find_servo()
    assert servo.integralSteps == CASE.servo_integral_steps == 100
    # a state saved before the field existed is read with its default (400), so it is not
    # taken for this case's run (100): refused before any step
    state = RunFolder(out).read_state()
    del state.case["servo_integral_steps"]
    old = tmp_path / "old"
    old.mkdir()
    RunFolder(str(old)).save_state(state)
    with pytest.raises(ValueError, match="'servo_integral_steps': 400"):
        direct_shear.run_shear(CASE, str(old), preset=SMALL, geometry=SMALL_BOX, progress=False)


def test_a_resumed_checkpoint_records_its_fabric_where_it_is_resumed(tiny_run, tmp_path):
    """A checkpoint copied to another directory and resumed there must append its fabric rows
    there, not to the file of the directory it was saved in."""
    from yade import O
    out = tiny_run[1]
    box = sb.load_scene(os.path.join(out, "checkpoint.yade.gz"))
    saved = [e for e in O.engines if getattr(e, "label", "") == "fabric"]
    assert len(saved) == 1 and os.path.dirname(os.path.abspath(saved[0].file)) == os.path.abspath(out)
    moved = str(tmp_path / "fabric.csv")
    direct_shear.add_fabric_recorder(box, moved, 0.01)
    fabric = [e for e in O.engines if getattr(e, "label", "") == "fabric"]
    assert len(fabric) == 1 and fabric[0].file == moved
    before = open(os.path.join(out, "fabric.csv")).read()
    fabric[0]()
    assert open(os.path.join(out, "fabric.csv")).read() == before
    assert len(open(moved).read().splitlines()) == 2   # its header and one row


def test_paper_cases_and_their_batch_table(tmp_path):
    levers = dict(inertial_number=2e-3, stiffness_number=1e4, contact_damping_ratio=0.5, mass_scaling=True,
                  servo_integral_steps=25.0, checkpoint_mm=2.0)
    cases = campaign.paper_cases("quick", 3, **levers)
    assert all(getattr(c.case, k) == v for c in cases for k, v in levers.items())   # every case the same
    assert len(cases) == 30 and len({c.name for c in cases}) == 30
    groups = {c.group for c in cases}
    assert groups == {"none_6.7kPa", "none_20.5kPa", "none_45kPa", "none_35kPa_mu0.5", "none_35kPa_mu0.7",
                      "none_35kPa_mu0.85", "none_35kPa_mu1", "BG1_6.7kPa", "BG2_6.7kPa", "TG3_6.7kPa"}
    done = tmp_path / cases[0].name
    done.mkdir()
    (done / "summary.json").write_text("{}")
    table = str(tmp_path / "campaign.table")
    store = str(tmp_path / "samples")
    rows = campaign.write_table(cases, str(tmp_path), table, samples_dir=store)
    assert len(rows) == 29                           # the finished run is left out
    from yade import utils
    for line in (4, 12, 32):                         # two comment lines, the header, then 29 runs
        utils.readParamsFromTable(tableFileLine=f"{table}:{line}", noTableOk=False, **campaign.table_defaults())
        from yade.params import table as p
        c = campaign.case_from_table_params(p)
        match = [k for k in cases if k.name == os.path.basename(p.out)]
        assert match and match[0].case == c and p.samples == store
    assert sorted(campaign.table_defaults()) == sorted(campaign.TABLE_COLUMNS[1:])   # a default for every column
    with pytest.raises(ValueError, match="seeds"):
        campaign.paper_cases("quick", 0)
    four = campaign.paper_cases("interface", 2, groups=["none_6.7kPa", "BG1_6.7kPa", "BG2_6.7kPa", "TG3_6.7kPa"])
    assert [c.name for c in four[:5]] == ["none_6.7kPa_s1", "BG1_6.7kPa_s1", "BG2_6.7kPa_s1", "TG3_6.7kPa_s1",
                                          "none_6.7kPa_s2"] and len(four) == 8   # one seed of every case first
    with pytest.raises(ValueError, match=r"case groups \['TG4_6.7kPa'\] are invalid: expected some of none_6.7kPa"):
        campaign.paper_cases("quick", 1, groups=["TG4_6.7kPa"])
    with pytest.raises(ValueError, match="settings grid are not a campaign's"):
        campaign.paper_cases("quick", 1, grid="BG1")


def test_shear_velocity_is_the_cases_or_the_presets_inertial_numbers():
    assert direct_shear.shear_velocity(direct_shear.ShearCase(velocity_m_s=0.2), 2350.0) == 0.2
    i = direct_shear.subballast.preset("quick").shear_inertial_number
    v = direct_shear.shear_velocity(direct_shear.ShearCase(), 2350.0)
    assert shearing.inertial_number(v, 0.02, 2350.0, 6.7e3) == pytest.approx(i, rel=1e-12)   # any d50: band of 10 d50
    assert direct_shear.shear_velocity(direct_shear.ShearCase(), 2350.0, preset=SMALL) == pytest.approx(
        shearing.quasi_static_velocity(2350.0, 6.7e3, SMALL.shear_inertial_number), rel=1e-12)
    # over a band capped at the sample's height: I of the velocity over that band is the preset's
    v = direct_shear.shear_velocity(direct_shear.ShearCase(), 2350.0, d50_m=0.024, sample_height_m=0.186)
    assert direct_shear.shear_band_m(0.024, 0.186) == 0.186 and direct_shear.shear_band_m(0.01, 0.186) == pytest.approx(0.1)
    assert shearing.inertial_number(v, 0.024, 2350.0, 6.7e3, band_thickness_d50=0.186 / 0.024) == pytest.approx(i, rel=1e-12)
    # a case's own inertial number
    v = direct_shear.shear_velocity(direct_shear.ShearCase(inertial_number=4e-3), 2350.0)
    assert shearing.inertial_number(v, 0.02, 2350.0, 6.7e3) == pytest.approx(4e-3, rel=1e-12)


def test_bad_cases_are_refused():
    with pytest.raises(ValueError, match="'BG9'"):
        direct_shear.ShearCase(grid="BG9")
    with pytest.raises(ValueError, match="-6700"):
        direct_shear.ShearCase(normal_stress_Pa=-6700)
    with pytest.raises(ValueError, match="'huge'"):
        direct_shear.ShearCase(preset="huge")
    with pytest.raises(ValueError, match="servo_integral_steps = -25"):
        direct_shear.ShearCase(servo_integral_steps=-25)
