"""The command line: argument errors are reported before any simulation, and the launcher
runs in YADE and passes the exit status on."""
import os
import subprocess

import pytest

from yade_geogrid.scene import materials

from yade_geogrid.runs import cli

HERE = os.path.dirname(os.path.abspath(__file__))
GEOGRID = os.path.join(HERE, "..", "..", "scripts", "geogrid")
needs_setup = pytest.mark.skipif(not os.path.exists(os.path.join(HERE, "..", "..", "build", "yade.env")),
                                 reason="needs the set-up of scripts/bootstrap")


def test_unknown_preset_lists_the_valid_ones(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["sample", "--preset", "fast", "--out", str(tmp_path)])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert "'fast'" in err and "paper" in err and "quick" in err


def test_negative_seed_is_refused(tmp_path, capsys):
    with pytest.raises(SystemExit):
        cli.main(["sample", "--seed", "-3", "--out", str(tmp_path)])
    assert "-3" in capsys.readouterr().err


@needs_setup
def test_launcher_passes_the_exit_status(tmp_path):
    ok = subprocess.run([GEOGRID, "-h"], capture_output=True, text=True, timeout=120)
    assert ok.returncode == 0 and "sample" in ok.stdout
    bad = subprocess.run([GEOGRID, "sample", "--preset", "fast", "--out", str(tmp_path)], capture_output=True,
                         text=True, timeout=120)
    assert bad.returncode == 2 and "unknown" in bad.stderr


@pytest.mark.parametrize("command, extra", [("grid", None), ("tensile", None), ("calibrate", "all"), ("shear", "none")])
def test_unknown_grid_lists_the_valid_ones(tmp_path, capsys, command, extra):
    with pytest.raises(SystemExit) as e:
        cli.main([command, "--grid", "BG4", "--out", str(tmp_path)])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert "'BG4'" in err and all(n in err for n in ("BG1", "BG2", "TG3"))
    # the extra word a command accepts is named too, and one it does not accept is not
    assert (extra in err) if extra else not any(w in err for w in ("none", "all"))


@pytest.mark.parametrize("option, value, kind", [("--normal-stress", "6.7kPa", "a number"), ("--seed", "one", "an integer"),
                                                 ("--friction", "high", "a number")])
def test_a_value_that_is_not_a_number_is_named(tmp_path, capsys, option, value, kind):
    with pytest.raises(SystemExit) as e:
        cli.main(["shear", "--grid", "none", option, value, "--out", str(tmp_path)])
    assert e.value.code == 2
    assert f"{option}: {value!r} is not {kind}" in capsys.readouterr().err


def test_negative_friction_is_refused(tmp_path, capsys):
    with pytest.raises(SystemExit):
        cli.main(["shear", "--grid", "none", "--friction", "-0.1", "--out", str(tmp_path)])
    assert "-0.1 is invalid: expected a number >= 0" in capsys.readouterr().err


def test_non_positive_strain_rate_is_refused(tmp_path, capsys):
    with pytest.raises(SystemExit):
        cli.main(["tensile", "--grid", "BG1", "--strain-rate", "0", "--out", str(tmp_path)])
    assert "expected a number > 0" in capsys.readouterr().err


def test_campaign_table_only_writes_every_run(tmp_path, capsys):
    assert cli.main(["campaign", "--preset", "quick", "--seeds", "2", "--table-only", "--inertial-number", "2e-3",
                     "--restitution", "0.5", "--mass-scaling", "on", "--samples", str(tmp_path / "store"),
                     "--out", str(tmp_path)]) == 0
    lines = [ln for ln in (tmp_path / "campaign.table").read_text().splitlines() if ln and not ln.startswith("#")]
    assert lines[0].split() == ["description", "grid", "normalStress", "friction", "seed", "preset", "distance",
                                "servoIntegralSteps", "checkpointMm", "inertialNumber", "stiffnessNumber",
                                "contactDamping", "massScaling", "samples", "out"]
    assert len(lines) == 1 + 20 and "20 runs (10 cases x 2 seeds)" in capsys.readouterr().out
    row = dict(zip(lines[0].split(), lines[1].split()))
    assert (row["inertialNumber"], row["massScaling"], row["stiffnessNumber"]) == ("0.002", "True", "None")
    assert float(row["contactDamping"]) == pytest.approx(materials.damping_ratio(0.5))
    assert row["samples"] == repr(str(tmp_path / "store"))


def test_report_of_a_directory_without_runs_is_an_error(tmp_path, capsys):
    assert cli.main(["report", str(tmp_path)]) == 2
    assert "no runs" in capsys.readouterr().err
    assert cli.main(["report", str(tmp_path / "missing")]) == 2
    assert "missing" in capsys.readouterr().err


def test_shear_refuses_a_tensile_normal_stress(tmp_path, capsys):
    with pytest.raises(SystemExit):
        cli.main(["shear", "--normal-stress", "-6700", "--out", str(tmp_path)])
    assert "-6700" in capsys.readouterr().err


def test_shear_passes_its_options_to_the_case(tmp_path, capsys, monkeypatch):
    from yade_geogrid.runs import direct_shear
    seen = {}

    def record(case, out_dir, samples_dir=None):
        seen["case"], seen["samples"] = case, samples_dir
        raise RuntimeError("stopped before any step")
    monkeypatch.setattr(direct_shear, "run_shear", record)
    cli.main(["shear", "--grid", "none", "--checkpoint-mm", "1.5", "--servo-integral-steps", "25",
              "--velocity", "0.01", "--out", str(tmp_path)])
    c = seen["case"]
    assert (c.grid, c.checkpoint_mm, c.servo_integral_steps, c.velocity_m_s) == ("none", 1.5, 25.0, 0.01)
    assert (c.stiffness_number, c.mass_scaling, c.contact_damping_ratio, c.inertial_number) == (None, None, None, None)
    cli.main(["shear", "--grid", "none", "--stiffness-number", "1e4", "--mass-scaling", "on", "--restitution", "0.5",
              "--inertial-number", "4e-3", "--samples", str(tmp_path / "store"), "--out", str(tmp_path)])
    c = seen["case"]
    assert (c.stiffness_number, c.mass_scaling, c.inertial_number) == (1e4, True, 4e-3)
    assert c.contact_damping_ratio == pytest.approx(materials.damping_ratio(0.5)) and seen["samples"] == str(tmp_path / "store")
    assert cli.main(["shear", "--restitution", "0.5", "--contact-damping", "0.1", "--out", str(tmp_path)]) == 2
    assert "both given" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli.main(["shear", "--checkpoint-mm", "0", "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert "--checkpoint-mm" in err and "0 is invalid: expected a number > 0" in err


def test_shear_defaults_are_the_cases_defaults(tmp_path):
    # the command line states its defaults in its help; they must be ShearCase's own
    from yade_geogrid.runs import direct_shear
    a = cli.parser().parse_args(["shear", "--out", str(tmp_path)])
    c = direct_shear.ShearCase()
    assert (a.grid, a.normal_stress, a.preset, a.seed, a.friction, a.distance / 1e3, a.velocity,
            a.servo_integral_steps, a.checkpoint_mm) == (
        c.grid, c.normal_stress_Pa, c.preset, c.seed, c.friction, c.distance_m, c.velocity_m_s,
        c.servo_integral_steps, c.checkpoint_mm)


def test_a_failed_run_is_reported_without_a_traceback(tmp_path, capsys, monkeypatch):
    from yade_geogrid.runs import direct_shear

    def fail(*args, **kwargs):
        raise RuntimeError("sample did not consolidate within 10 steps")
    monkeypatch.setattr(direct_shear, "run_shear", fail)
    assert cli.main(["shear", "--grid", "none", "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert "failed: sample did not consolidate" in err and "Traceback" not in err


@needs_setup
def test_yade_batch_runs_table_lines_with_the_plugin(tmp_path):
    (tmp_path / "t.table").write_text("description grid\nrun1 'BG1'\nrun2 'TG3'\n")
    (tmp_path / "job.py").write_text(
        "import os\nfrom yade import utils\nutils.readParamsFromTable(grid='', noTableOk=False)\n"
        "from yade.params import table\nfrom yade.wrapper import ParallelBondMat\nfrom yade_geogrid.geometry import sheets\n"
        "print('GRID', table.grid, sheets.grid(table.grid).name, ParallelBondMat().pbMomentFactor)\nos._exit(0)\n")
    batch = os.path.join(HERE, "..", "..", "scripts", "yade-batch")
    r = subprocess.run([batch, "-j", "2", "--job-threads", "1", "--plot-update", "0", "--log", str(tmp_path / "@.log"),
                        str(tmp_path / "t.table"), str(tmp_path / "job.py")], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "GRID BG1 BG1 1.0" in (tmp_path / "run1.log").read_text()
    assert "GRID TG3 TG3 1.0" in (tmp_path / "run2.log").read_text()


def test_a_resumed_runs_earlier_logs_are_kept(tmp_path):
    # YADE's batch runner writes a job's log afresh: the campaign keeps the earlier sessions'
    from yade_geogrid.runs import campaign
    logs = tmp_path / "logs"
    logs.mkdir()
    (logs / "TG3_6.7kPa_s1.log").write_text("session 1: preparation")
    (logs / "none_6.7kPa_s1.log").write_text("")   # empty: nothing to keep
    campaign.keep_earlier_logs(str(logs), ["TG3_6.7kPa_s1", "none_6.7kPa_s1", "BG1_6.7kPa_s1"])
    (logs / "TG3_6.7kPa_s1.log").write_text("session 2: shear from 4 mm")
    campaign.keep_earlier_logs(str(logs), ["TG3_6.7kPa_s1"])
    assert (logs / "TG3_6.7kPa_s1.1.log").read_text() == "session 1: preparation"
    assert (logs / "TG3_6.7kPa_s1.2.log").read_text() == "session 2: shear from 4 mm"
    assert sorted(os.listdir(logs)) == ["TG3_6.7kPa_s1.1.log", "TG3_6.7kPa_s1.2.log", "none_6.7kPa_s1.log"]
