"""benchmarks/quasi_static_check.py on synthetic shear records whose peaks and normal strains
are known: the differences it prints, the criterion's verdict on single runs and on groups of
realisations (pooled spread, Student interval, runs needed), a reference that has not reached
10 %, and runs of different cases or of mixed rates."""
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


def _run_dir(root, name, peak, en_per_mm, steps_per_mm, upto_mm=30, velocity=None, seed=1, grid="none"):
    """A run directory: rows every mm (landing 0.002 mm past it, as a recorder does), tau/sigma_n
    rising linearly to `peak` at 3 mm and falling to 0.8 x peak at 30 mm, eps_n = en_per_mm x mm."""
    d = os.path.join(root, name)
    os.makedirs(d)
    case = dict(grid=grid, normal_stress_Pa=6700.0, preset="quick", seed=seed, friction=None, distance_m=0.03,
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
    assert f"| {ref} | reference | 1.6000 (1.00 %) | -0.06000 | 6.70 - 6.70 | 600,040 | - |" in text
    assert f"| {fast} | accelerated | 1.6320 (1.00 %) | -0.06120 | 6.70 - 6.70 | 150,010 | - |" in text
    # one run per rate: no spread, so no interval and no verdict beyond the point estimates
    assert "| peak tau/sigma_n | 1.6000 | 1.6320 | +2.00 % | - | - | undecided (one run per rate: no spread) | - |" in text
    assert "| eps_n at eps_s = 10.00 % | -0.06000 | -0.06120 | +2.00 % | - | - |" in text
    assert "speed-up 4.00 x" in text
    assert "shear velocity: reference 0.0168851 m/s, accelerated 0.0675 m/s" in text
    assert "on the means: met; with their 95 % intervals: undecided" in text
    assert os.path.getsize(out + ".md") > 0 and os.path.getsize(out + ".png") > 0


def test_a_difference_beyond_three_percent_fails_the_criterion(check, tmp_path, capsys):
    ref = _run_dir(str(tmp_path), "ref", 1.600, -0.002, 20000)
    fast = _run_dir(str(tmp_path), "fast", 1.610, -0.00216, 5000, velocity=0.0675)   # peak +0.6 %, eps_n +8 %
    check.main(["x", ref, fast])
    text = capsys.readouterr().out
    assert "+8.00 %" in text and "on the means: not met; with their 95 % intervals: undecided" in text


def test_an_unfinished_reference_leaves_the_criterion_open(check, tmp_path, capsys):
    ref = _run_dir(str(tmp_path), "ref", 1.600, -0.002, 20000, upto_mm=8)
    fast = _run_dir(str(tmp_path), "fast", 1.632, -0.00204, 5000, velocity=0.0675)
    check.main(["x", ref, fast])
    text = capsys.readouterr().out
    assert "compared over eps_s = 0 - 2.67 % (not every run has reached 10 %: criterion open)" in text
    assert "| eps_n at eps_s = 2.67 % | -0.01600 | -0.01632 | +2.00 % |" in text
    assert "criterion (" not in text


def test_groups_within_three_percent_meet_the_criterion(check, tmp_path, capsys):
    root = str(tmp_path)
    # peaks 1.600 +- 0.002 and 1.610 +- 0.002 (+0.625 %); eps_n at 30 mm -0.06 +- 0.0003 and 1 % more
    refs = [_run_dir(root, f"ref{i}", p, e, 20000, seed=i + 1)
            for i, (p, e) in enumerate([(1.600, -0.002), (1.602, -0.00201), (1.598, -0.00199)])]
    fasts = [_run_dir(root, f"fast{i}", p, 1.01 * e, 5000, velocity=0.0675, seed=i + 1)
             for i, (p, e) in enumerate([(1.610, -0.002), (1.612, -0.00201), (1.608, -0.00199)])]
    check.main(["x", ",".join(refs), ",".join(fasts)])
    text = capsys.readouterr().out
    # pooled s = 0.002 (4 dof); standard error 0.002 sqrt(2/3) / 1.6 = 0.102 %; t(4) = 2.776: +-0.283 %
    # (+0.625 % prints as +0.62: 1.61 / 1.6 - 1 is 0.00624999... in binary)
    assert ("| peak tau/sigma_n | 1.6000 | 1.6100 | +0.62 % | 0.0020 | +0.34 to +0.91 % (t = 2.776, 4 dof) | "
            "within 3 % | 2 |") in text
    # eps_n: s = 0.0003015 (0.5 % of the mean), standard error 0.410 %, interval +-1.139 %;
    # 3 runs per rate would decide it (2 give 4.303 x 0.0003015 / 0.06 = 2.16 % > the 2 % margin)
    assert ("| eps_n at eps_s = 10.00 % | -0.06000 | -0.06060 | +1.00 % | 0.00030 | -0.14 to +2.14 % (t = 2.776, 4 dof) | "
            "within 3 % | 3 |") in text
    assert "seeds: reference [1, 2, 3], accelerated [1, 2, 3]" in text
    assert "on the means: met; with their 95 % intervals: met" in text
    assert "rows: the means of each rate's runs" in text


def test_a_spread_too_wide_leaves_the_criterion_undecided_with_the_runs_needed(check, tmp_path, capsys):
    root = str(tmp_path)
    refs = [_run_dir(root, f"ref{i}", p, -0.002, 20000) for i, p in enumerate([1.60, 1.62])]
    fasts = [_run_dir(root, f"fast{i}", p, -0.002, 5000, velocity=0.0675) for i, p in enumerate([1.61, 1.63])]
    check.main(["x", ",".join(refs), ",".join(fasts)])
    text = capsys.readouterr().out
    # means 1.61, 1.62 (+0.62 %); s = 0.01414 (2 dof), standard error 0.878 %, t(2) = 4.303: +-3.78 %,
    # beyond the 2.38 % margin; 3 runs per rate: 2.776 x 0.01414 x sqrt(2/3) / 1.61 = 1.99 % < 2.38 %
    assert "| peak tau/sigma_n | 1.6100 | 1.6200 | +0.62 % | 0.0141 | -3.16 to +4.40 % (t = 4.303, 2 dof) | undecided | 3 |" in text
    assert "on the means: met; with their 95 % intervals: undecided" in text


def test_a_difference_beyond_the_spread_fails_the_criterion(check, tmp_path, capsys):
    root = str(tmp_path)
    refs = [_run_dir(root, f"ref{i}", 1.6, e, 20000) for i, e in enumerate([-0.002, -0.00202])]
    fasts = [_run_dir(root, f"fast{i}", 1.6, e, 5000, velocity=0.0675) for i, e in enumerate([-0.00216, -0.00218])]
    check.main(["x", ",".join(refs), ",".join(fasts)])
    text = capsys.readouterr().out
    # eps_n -0.0603 against -0.0651 (+7.96 %), s = 0.000424, standard error 0.704 %, t(2): +-3.03 %
    assert "+7.96 % | 0.00042 | +4.93 to +10.99 % (t = 4.303, 2 dof) | beyond 3 % |" in text
    assert "on the means: not met; with their 95 % intervals: not met" in text


def test_runs_of_two_cases_or_of_mixed_rates_are_refused(check, tmp_path):
    ref = _run_dir(str(tmp_path), "ref", 1.6, -0.002, 20000)
    other = _run_dir(str(tmp_path), "other", 1.6, -0.002, 5000, velocity=0.0675, grid="BG1")
    with pytest.raises(SystemExit, match="differ in grid"):
        check.main(["x", ref, other])
    fast = _run_dir(str(tmp_path), "fast", 1.6, -0.002, 5000, velocity=0.0675)
    with pytest.raises(SystemExit, match="the reference runs have shear velocities"):
        check.main(["x", ",".join([ref, fast]), fast])
    with pytest.raises(SystemExit, match="not found"):
        check.main(["x", ref, str(tmp_path / "missing")])


def test_samples_at_both_rates_are_compared_in_pairs(check, tmp_path, capsys):
    root = str(tmp_path)
    # two samples 6 % apart in peak and 5 % in eps_n; the faster rate +2 % and +1 % on their
    # peaks, +2 % on both eps_n: the groups' spread is the samples', the pairs' is not
    refs = [_run_dir(root, "ref1", 1.600, -0.002, 20000, seed=1), _run_dir(root, "ref2", 1.696, -0.0021, 20000, seed=2)]
    fasts = [_run_dir(root, "fast1", 1.632, -0.00204, 5000, velocity=0.0675, seed=1),
             _run_dir(root, "fast2", 1.71296, -0.002142, 5000, velocity=0.0675, seed=2)]
    check.main(["x", ",".join(refs), ",".join(fasts)])
    text = capsys.readouterr().out
    assert "paired by sample (seeds at both rates: [1, 2];" in text
    # peak: differences +2 %, +1 %; mean +1.5 %, s = 0.707 %, t(1) = 12.706: +-6.35 %; samples
    # needed: 4 (t(3) x 0.707 / 2 = 1.12 % < the 1.5 % margin; 3 give 4.303 x 0.707 / 1.732 = 1.76 %)
    assert ("| peak tau/sigma_n | +2.00 %, +1.00 % | +1.50 % | 0.71 % | -4.85 to +7.85 % (t = 12.706, 1 dof) | "
            "undecided | 4 |") in text
    # eps_n: +2 % on both samples, no spread between the pairs: within 3 %
    assert "| eps_n at eps_s = 10.00 % | +2.00 %, +2.00 % | +2.00 % | 0.00 % | +2.00 to +2.00 % (t = 12.706, 1 dof) | within 3 % | 2 |" in text
    # the same runs as groups: the samples' 5 % scatter in eps_n (pooled s = 0.00214, 3.48 % of
    # the mean; t(2) = 4.303: +-15.0 %) leaves the rates undecided
    assert ("| eps_n at eps_s = 10.00 % | -0.06150 | -0.06273 | +2.00 % | 0.00214 | -12.99 to +16.99 % "
            "(t = 4.303, 2 dof) | undecided |") in text


def test_one_sample_at_both_rates_has_no_paired_spread(check, tmp_path, capsys):
    ref = _run_dir(str(tmp_path), "ref", 1.600, -0.002, 20000, seed=1)
    fasts = [_run_dir(str(tmp_path), "fast1", 1.632, -0.00204, 5000, velocity=0.0675, seed=1),
             _run_dir(str(tmp_path), "fast3", 1.632, -0.00204, 5000, velocity=0.0675, seed=3)]
    check.main(["x", ref, ",".join(fasts)])
    text = capsys.readouterr().out
    assert "seeds at both rates: [1];" in text
    assert "| peak tau/sigma_n | +2.00 % | +2.00 % | - | - | undecided (one sample at both rates: no spread) | - |" in text


def test_a_sample_whose_reference_figure_is_zero_leaves_its_pair_undecided(check, tmp_path, capsys):
    root = str(tmp_path)
    # seed 1's reference does not dilate at all (eps_n = 0 at 10 %): no relative difference for that pair
    refs = [_run_dir(root, "ref1", 1.600, 0.0, 20000, seed=1), _run_dir(root, "ref2", 1.696, -0.0021, 20000, seed=2)]
    fasts = [_run_dir(root, "fast1", 1.632, -0.00204, 5000, velocity=0.0675, seed=1),
             _run_dir(root, "fast2", 1.71296, -0.002142, 5000, velocity=0.0675, seed=2)]
    check.main(["x", ",".join(refs), ",".join(fasts)])
    text = capsys.readouterr().out
    assert ("| eps_n at eps_s = 10.00 % | +inf %, +2.00 % | +inf % | - | - | "
            "undecided (a sample's reference mean is 0: no relative difference) | - |") in text
    # the peak's pairs are unaffected: +2 %, +1 %
    assert "| peak tau/sigma_n | +2.00 %, +1.00 % | +1.50 % | 0.71 % |" in text
