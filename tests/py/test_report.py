"""The campaign's report from a committed fixture of small run folders (tests/data/report_runs:
three unreinforced quick tests and the suite's tiny TG3 test), run as a user would with plain
Python: no YADE on the path."""
import csv
import json
import math
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
FIXTURE = os.path.join(HERE, "..", "data", "report_runs")
PY = os.path.join(HERE, "..", "..", "py")


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    runs = str(tmp_path_factory.mktemp("report") / "runs")
    shutil.copytree(FIXTURE, runs)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = os.path.abspath(PY)          # the package alone: no YADE
    done = subprocess.run([sys.executable, "-c", "import sys, yade_geogrid.analysis.report as r; r.main(sys.argv[1:]); "
                           "print(sorted(m for m in sys.modules if m.split('.')[0] == 'yade'))", runs],
                          env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    with open(os.path.join(runs, "report.json")) as fh:
        table = json.load(fh)
    return runs, table, done.stdout


def rows(path):
    with open(path) as fh:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(ln for ln in fh if not ln.startswith("#"))]


def test_it_runs_without_yade_and_writes_its_files(built):
    runs, table, out = built
    assert out.strip().endswith("[]")                    # no module of YADE was imported
    assert sorted(table) == ["TG3_6.7kPa", "none_6.7kPa"]
    for png in ("shear_unreinforced.png", "shear_reinforced_6.7kPa.png", "fabric_6.7kPa.png", "polar_none_6.7kPa.png",
                "polar_TG3_6.7kPa.png", "force_profile_6.7kPa_5pct.png", "grid_strain_TG3_6.7kPa_5pct.png"):
        assert os.path.getsize(os.path.join(runs, png)) > 0, png


def test_replicate_statistics_are_those_of_the_records(built):
    # counted here from the CSV columns: the peak row, and the rows of eps_s = 2-10 %
    runs, table, out = built
    peaks, windows, dilation = [], [], []
    for s in (1, 2, 3):
        r = rows(os.path.join(runs, f"none_6.7kPa_s{s}", "results.csv"))
        peaks.append(max(x["stress_ratio"] for x in r))
        windows.append(np.mean([x["stress_ratio"] for x in r if 0.02 - 1e-6 <= x["shear_strain"] <= 0.10 + 1e-6]))
        # eps_n at eps_s = 10 %: these records end just past it (30 mm), so between their last two rows
        es, en = [x["shear_strain"] for x in r], [x["normal_strain"] for x in r]
        assert es[-2] < 0.10 <= es[-1]
        dilation.append(en[-2] + (en[-1] - en[-2]) * (0.10 - es[-2]) / (es[-1] - es[-2]))
    g = table["none_6.7kPa"]
    assert g["seeds"] == [1, 2, 3] and g["all_reached_10pct"]
    assert g["peak_stress_ratio"] == pytest.approx(np.mean(peaks), rel=1e-12)
    assert g["peak_stress_ratio_sd"] == pytest.approx(np.std(peaks, ddof=1), rel=1e-9)
    assert g["mean_stress_ratio_2_10"] == pytest.approx(np.mean(windows), rel=1e-12)
    assert g["normal_strain_at_10pct"] == pytest.approx(np.mean(dilation), rel=1e-12)
    assert not table["TG3_6.7kPa"]["all_reached_10pct"]  # the tiny test stops at 5 %
    # the prepared samples' unit weight, from their summaries
    gammas = []
    for s in (1, 2, 3):
        with open(os.path.join(runs, f"none_6.7kPa_s{s}", "summary.json")) as fh:
            gammas.append(json.load(fh)["sample"]["unit_weight_kN_per_m3"])
    assert g["unit_weight_kN_m3"] == pytest.approx(np.mean(gammas), rel=1e-12)
    assert g["unit_weight_kN_m3_sd"] == pytest.approx(np.std(gammas, ddof=1), rel=1e-9)
    assert f"| {np.mean(gammas):.2f} +- " in open(os.path.join(runs, "REPORT.md")).read()


def test_micromechanics_table_from_the_summaries(built):
    runs, table, out = built
    with open(os.path.join(runs, "TG3_6.7kPa_s2", "summary.json")) as fh:
        s = json.load(fh)
    m = table["TG3_6.7kPa"]["micromechanics"]
    assert m["theta_r 5 %"][0] == s["force_principal_direction_deg"]["5"]
    assert m["F top 5 %"][0] == s["layer_mean_contact_force_N"]["5"]["top"]
    assert m["grid mean 5 %"][0] == s["grid_strain_pct"]["5"]["mean"] and m["grid max 10 %"] is None
    # summaries written before the micromechanics keys: every cell empty, shown as '-'
    assert all(v is None for v in table["none_6.7kPa"]["micromechanics"].values())
    text = open(os.path.join(runs, "REPORT.md")).read()
    assert "## Micromechanics" in text and "| none_6.7kPa | - | - |" in text


def test_the_report_gives_each_runs_wall_time_from_its_summary(built):
    runs, _, _ = built
    text = open(os.path.join(runs, "REPORT.md")).read()
    assert "## Runs" in text
    for name in ("TG3_6.7kPa_s2", "none_6.7kPa_s1", "none_6.7kPa_s3"):
        with open(os.path.join(runs, name, "summary.json")) as fh:
            s = json.load(fh)
        group, seed = name.rsplit("_s", 1)
        # the fixture's runs have no state.json (the split is not known), and their summaries
        # were written before the time stepper was recorded: they ran under YADE's
        row = (f"| {group} | {seed} | {s['n_spheres']} | {s['sample']['seconds']:.0f} | {s['seconds']:.0f} (run total) | "
               "GlobalStiffnessTimeStepper |")
        assert row in text, row


def test_a_runs_test_time_leaves_out_the_preparation_it_paid_for(tmp_path):
    import yade_geogrid.analysis.report as rep
    for name, stored in (("none_6.7kPa_s1", None), ("none_45kPa_s1", "/samples/quick_none_s1")):
        d = tmp_path / name
        d.mkdir()
        (d / "summary.json").write_text(json.dumps({"seconds": 700.0, "n_spheres": 10, "sample": {"seconds": 150.0}}))
        (d / "state.json").write_text(json.dumps({"sample_from_store": stored}))
    rows = rep.runs_table({"none_6.7kPa": [(1, str(tmp_path / "none_6.7kPa_s1"))],
                           "none_45kPa": [(1, str(tmp_path / "none_45kPa_s1"))]})
    assert rows == ["| none_6.7kPa | 1 | 10 | 150 | 550 | GlobalStiffnessTimeStepper |",
                    "| none_45kPa | 1 | 10 | 150 (store) | 700 | GlobalStiffnessTimeStepper |"]


def test_the_report_states_what_the_figures_show(built):
    # one TG3 seed against three unreinforced ones: rankings without a verdict, and one seed's
    # figures without a spread (no 'nan' anywhere)
    runs, table, out = built
    text = open(os.path.join(runs, "REPORT.md")).read()
    section = text.split("## What the figures show", 1)[1].split("## Micromechanics", 1)[0]
    assert "mean tau/sigma_n over eps_s = 2-10 %, highest first:" in section
    assert "with one seed the spread is not known" in section
    assert "a run stopped before 10 %" in section        # the tiny TG3 test stops at 5 %
    assert section.count("(first seed, eps_s = 5 %)") == 2
    assert "nan" not in text


def test_principal_directions_are_averaged_as_axes(tmp_path):
    # two seeds whose contact forces point 1 and 179 degrees from x: the same axis, so the mean
    # is 0 degrees (not 90) and the spread that of -1 and 1
    import yade_geogrid.analysis.report as r
    runs = []
    for seed, theta in ((1, 1.0), (2, 179.0)):
        d = tmp_path / f"BG1_6.7kPa_s{seed}"
        d.mkdir()
        (d / "summary.json").write_text(json.dumps({"force_principal_direction_deg": {"0": theta, "5": 45.0, "10": 50.0}}))
        runs.append((seed, str(d)))
    m = r.micromechanics_table({"BG1_6.7kPa": runs})["BG1_6.7kPa"]
    assert m["theta_r 0 %"] == pytest.approx((0.0, math.sqrt(2.0)), abs=1e-12)
    assert m["theta_r 5 %"] == pytest.approx((45.0, 0.0), abs=1e-12)
    assert r.fold_axis_deg(90.0) == -90.0 and r.fold_axis_deg(-91.0) == 89.0


def test_runs_that_do_not_share_their_settings_are_named(tmp_path):
    import yade_geogrid.analysis.report as r
    case = dict(preset="quick", inertial_number=2e-3, stiffness_number=1e4, contact_damping_ratio=0.2,
                mass_scaling=True, servo_integral_steps=25.0, velocity_m_s=None, distance_m=0.03)
    new = dict(case=case, shear_damping=0.0, levers={"time_stepper": "ClumpStiffnessTimeStepper"},
               geometry={"wall_thickness_m": 0.05})
    old = dict(case=case, shear_damping=0.0, levers={})    # written before the stepper and the box were recorded
    runs = {}
    for name, seed, summary in (("none_6.7kPa", 1, old), ("none_6.7kPa", 2, new), ("BG1_6.7kPa", 1, new)):
        d = tmp_path / f"{name}_s{seed}"
        d.mkdir()
        (d / "summary.json").write_text(json.dumps(summary))
        runs.setdefault(name, []).append((seed, str(d)))
    assert r.run_settings(old)["time_stepper"] == "GlobalStiffnessTimeStepper"
    assert r.run_settings(old)["wall_thickness_m"] == "not recorded"
    differ = r.settings_differences(runs)
    assert set(differ) == {"time_stepper", "wall_thickness_m"}
    assert differ["time_stepper"] == {"'GlobalStiffnessTimeStepper'": ["none_6.7kPa_s1"],
                                      "'ClumpStiffnessTimeStepper'": ["none_6.7kPa_s2", "BG1_6.7kPa_s1"]}
    assert r.settings_differences({"BG1_6.7kPa": runs["BG1_6.7kPa"]}) == {}
