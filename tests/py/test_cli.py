"""The command line: argument errors are reported before any simulation, and the launcher
runs in YADE and passes the exit status on."""
import os
import subprocess

import pytest

from yade_geogrid import cli

HERE = os.path.dirname(os.path.abspath(__file__))
GEOGRID = os.path.join(HERE, "..", "..", "scripts", "geogrid")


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


@pytest.mark.skipif(not os.path.exists(os.path.join(HERE, "..", "..", "build", "yade.env")),
                    reason="needs the set-up of scripts/bootstrap")
def test_launcher_passes_the_exit_status(tmp_path):
    ok = subprocess.run([GEOGRID, "-h"], capture_output=True, text=True, timeout=120)
    assert ok.returncode == 0 and "sample" in ok.stdout
    bad = subprocess.run([GEOGRID, "sample", "--preset", "fast", "--out", str(tmp_path)], capture_output=True,
                         text=True, timeout=120)
    assert bad.returncode == 2 and "unknown" in bad.stderr


@pytest.mark.parametrize("command", ["grid", "tensile", "calibrate"])
def test_unknown_grid_lists_the_valid_ones(tmp_path, capsys, command):
    with pytest.raises(SystemExit) as e:
        cli.main([command, "--grid", "BG4", "--out", str(tmp_path)])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert "'BG4'" in err and all(n in err for n in ("BG1", "BG2", "TG3"))


def test_non_positive_strain_rate_is_refused(tmp_path, capsys):
    with pytest.raises(SystemExit):
        cli.main(["tensile", "--grid", "BG1", "--strain-rate", "0", "--out", str(tmp_path)])
    assert "expected a number > 0" in capsys.readouterr().err
