"""benchmarks/quasi_static_check.py on two synthetic shear records whose peaks and normal
strains are known: the differences it prints, the criterion's verdict, a reference that has
not reached 10 %, and runs of two different cases."""
import importlib.util
import json
import os

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "..", "benchmarks", "quasi_static_check.py")
LENGTH_MM = 300.0


def _load_script():
    spec = importlib.util.spec_from_file_location("quasi_static_check", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _run_dir(root, name, peak, en_per_mm, steps_per_mm, upto_mm=30, velocity=None, seed=1):
    """A run directory: rows every mm (landing 0.002 mm past it, as a recorder does), tau/sigma_n
    rising linearly to `peak` at 3 mm and falling to 0.8 x peak at 30 mm, eps_n = en_per_mm x mm."""
    d = os.path.join(root, name)
    os.makedirs(d)
    case = dict(grid="none", normal_stress_Pa=6700.0, preset="quick", seed=seed, friction=None, distance_m=0.03,
                velocity_m_s=velocity, checkpoint_mm=5.0, servo_integral_steps=25.0)
    with open(os.path.join(d, "state.json"), "w") as fh:
        json.dump(dict(case=case, density_kg_m3=2350.0), fh)
    cols = ["shear_displacement_mm", "shear_strain", "stress_ratio", "normal_strain", "normal_stress_kPa", "iteration"]
    lines = ["# synthetic record\n", ",".join(cols) + "\n"]
    for mm in range(upto_mm + 1):
        x = mm + (0.002 if mm else 0.0)
        ratio = peak * x / 3 if x <= 3 else peak * (1 - 0.2 * (x - 3) / 27)
        lines.append(",".join(str(v) for v in (x, x / LENGTH_MM, ratio, en_per_mm * x, 6.7, 1000 + steps_per_mm * x))
                     + "\n")
    with open(os.path.join(d, "results.csv"), "w") as fh:
        fh.writelines(lines)
    return d


@pytest.fixture(scope="module")
def check():
    return _load_script()


def test_differences_and_a_met_criterion(check, tmp_path, capsys):
    ref = _run_dir(str(tmp_path), "ref", 1.600, -0.002, 20000)
    fast = _run_dir(str(tmp_path), "fast", 1.632, -0.00204, 5000, velocity=0.0675)   # +2.0 %, +2.0 %
    out = str(tmp_path / "check")
    check.main(["x", ref, fast, out])
    text = capsys.readouterr().out
    # the peaks are the rows at 3.002 mm; eps_n interpolated at eps_s = 10 % (30 mm): -0.06, -0.0612
    assert "| peak tau/sigma_n | 1.6000 (eps_s 1.00 %) | 1.6320 (eps_s 1.00 %) | +2.00 % |" in text
    assert "| eps_n at eps_s = 10.00 % | -0.06000 | -0.06120 | +2.00 % |" in text
    assert "speed-up 4.00 x" in text
    assert "shear velocity: reference 0.0168851 m/s, accelerated 0.0675 m/s" in text
    assert "criterion (|difference| < 3 % in both): met" in text
    assert os.path.getsize(out + ".md") > 0 and os.path.getsize(out + ".png") > 0


def test_a_difference_beyond_three_percent_fails_the_criterion(check, tmp_path, capsys):
    ref = _run_dir(str(tmp_path), "ref", 1.600, -0.002, 20000)
    fast = _run_dir(str(tmp_path), "fast", 1.610, -0.00216, 5000, velocity=0.0675)   # peak +0.6 %, eps_n +8 %
    check.main(["x", ref, fast])
    text = capsys.readouterr().out
    assert "+8.00 %" in text and "criterion (|difference| < 3 % in both): not met" in text


def test_an_unfinished_reference_leaves_the_criterion_open(check, tmp_path, capsys):
    ref = _run_dir(str(tmp_path), "ref", 1.600, -0.002, 20000, upto_mm=8)
    fast = _run_dir(str(tmp_path), "fast", 1.632, -0.00204, 5000, velocity=0.0675)
    check.main(["x", ref, fast])
    text = capsys.readouterr().out
    assert "compared over eps_s = 0 - 2.67 % (the reference has not reached 10 %: criterion open)" in text
    assert "| eps_n at eps_s = 2.67 % | -0.01600 | -0.01632 | +2.00 % |" in text
    assert "criterion (" not in text


def test_runs_of_two_cases_are_refused(check, tmp_path):
    ref = _run_dir(str(tmp_path), "ref", 1.6, -0.002, 20000)
    other = _run_dir(str(tmp_path), "other", 1.6, -0.002, 5000, velocity=0.0675, seed=2)
    with pytest.raises(SystemExit, match="differ in seed"):
        check.main(["x", ref, other])
    with pytest.raises(SystemExit, match="not found"):
        check.main(["x", ref, str(tmp_path / "missing")])
