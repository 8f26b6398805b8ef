"""benchmarks/quasi_static_check.py (the quasi-static protocol of a lever) on run folders written
here with known figures: the per-sample differences, their mean and Student interval, and the
verdicts. Plain Python: no YADE needed."""
import importlib.util
import json
import math
import os

import pytest

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "benchmarks", "quasi_static_check.py")
spec = importlib.util.spec_from_file_location("quasi_static_check", SCRIPT)
lc = importlib.util.module_from_spec(spec)
spec.loader.exec_module(lc)


def write_run(d, ratio, dilation, contacts, steps=1000, seconds=10.0, upto_mm=30):
    """A run whose tau/sigma_n is `ratio` at every row, eps_n = -dilation x eps_s, and
    `contacts` grain contacts at every fabric row."""
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, "results.csv"), "w") as fh:
        fh.write("# units\nshear_displacement_mm,shear_strain,stress_ratio,normal_strain,iteration\n")
        for mm in range(upto_mm + 1):
            es = mm / 300
            fh.write(f"{mm},{es},{ratio if mm else 0.0},{-dilation * es},{mm * steps // upto_mm}\n")
    with open(os.path.join(d, "fabric.csv"), "w") as fh:
        fh.write("time_s,iteration,shear_strain,n_contacts\n")
        for mm in range(upto_mm + 1):
            fh.write(f"0,{mm},{mm / 300},{7000 if mm == 0 else contacts}\n")
    with open(os.path.join(d, "state.json"), "w") as fh:
        json.dump(dict(seconds=seconds, case=dict(seed=1)), fh)
    return d


def test_figures_differences_intervals_and_verdicts(tmp_path):
    pairs = []
    # three samples: the candidate 1 %, 2 %, 3 % above the reference in tau/sigma_n, dilation
    # within 0.5 %, contacts 20 % fewer: the stress and dilation kept, the contacts dropped
    for k, up in enumerate((0.01, 0.02, 0.03)):
        ref = write_run(str(tmp_path / f"ref{k}"), 1.5, 0.5, 3000, steps=4000, seconds=40)
        cand = write_run(str(tmp_path / f"cand{k}"), 1.5 * (1 + up), 0.5 * (1 + 0.005 * (k - 1)), 2400, steps=1000, seconds=10)
        pairs.append((cand, ref))
    r = lc.check(pairs)
    f = lc.run_figures(pairs[0][1])
    assert f["mean_stress_ratio_2_10"] == pytest.approx(1.5) and f["normal_strain_at_10"] == pytest.approx(-0.05)
    assert f["mean_grain_contacts"] == pytest.approx(3000)   # the rest row (7000) is not counted
    s = r["summary"]
    assert s["mean_stress_ratio_2_10"]["mean"] == pytest.approx(0.02)
    # Student's interval: t(2 dof) = 4.303 x sd (0.01) / sqrt(3)
    assert s["mean_stress_ratio_2_10"]["half_width"] == pytest.approx(4.303 * 0.01 / math.sqrt(3), rel=1e-6)
    assert s["mean_stress_ratio_2_10"]["verdict"].startswith("kept (95 % interval")
    assert s["normal_strain_at_10"]["mean"] == pytest.approx(0.0, abs=1e-12) and s["normal_strain_at_10"]["verdict"] == "kept"
    assert s["mean_grain_contacts"]["mean"] == pytest.approx(-0.2) and s["mean_grain_contacts"]["verdict"] == "dropped"
    assert r["complete"] and not r["kept"]
    assert r["pairs"][0]["speedup_steps"] == pytest.approx(4.0)
    assert r["pairs"][0]["speedup_seconds"] == pytest.approx(4.0)
    out = lc.report("test", r, str(tmp_path / "levers" / "test"), ["--name", "test"])
    assert "Lever dropped." in out and os.path.exists(str(tmp_path / "levers" / "test.png"))


def test_runs_short_of_10_percent_leave_the_verdict_open(tmp_path):
    ref = write_run(str(tmp_path / "ref"), 1.5, 0.5, 3000)
    cand = write_run(str(tmp_path / "cand"), 1.5, 0.5, 3000, upto_mm=15)
    r = lc.check([(cand, ref)])
    assert r["pairs"][0]["reached"] == pytest.approx(0.05) and not r["complete"]
    # steps counted to the shear both reached: the reference's first 15 of its 30 mm
    assert r["pairs"][0]["reference"]["steps"] == 500 and r["pairs"][0]["candidate"]["steps"] == 1000
    assert all(v["verdict"].startswith("open") for v in r["summary"].values())


def test_a_folder_that_is_not_a_run_is_named(tmp_path):
    with pytest.raises(FileNotFoundError, match="results.csv not found"):
        lc.run_figures(str(tmp_path))
