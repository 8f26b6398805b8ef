"""The report's sentences from the numbers: the rule that tells two cases apart, the rankings,
the trends with the normal stress and the friction coefficient, and the high-force zone of a profile (plain Python)."""
import math

import numpy as np
import pytest

from yade_geogrid.analysis import findings
from yade_geogrid.analysis.records import ForceProfile


def row(seeds, **figures):
    r = dict(seeds=list(range(1, seeds + 1)), all_reached_10pct=True)
    for k, (m, sd) in figures.items():
        r[k], r[k + "_sd"] = m, sd
    return r


def case(seeds, window, peak=(1.0, 0.1), dilation=(-0.05, 0.005)):
    return row(seeds, mean_stress_ratio_2_10=window, peak_stress_ratio=peak, normal_strain_at_10pct=dilation)


def test_two_cases_are_told_apart_beyond_two_standard_errors_of_their_difference():
    a, b = case(3, (1.00, 0.03)), case(4, (0.90, 0.04))
    c = findings.compare(a, b, "mean_stress_ratio_2_10")
    half = 2 * math.sqrt(0.03 ** 2 / 3 + 0.04 ** 2 / 4)          # 0.0529
    assert c.difference == pytest.approx(0.10, rel=1e-12) and c.half_width == pytest.approx(half, rel=1e-12)
    assert c.told_apart
    # the same means with three times the spread: within the interval
    a3, b3 = case(3, (1.00, 0.09)), case(4, (0.90, 0.12))
    c3 = findings.compare(a3, b3, "mean_stress_ratio_2_10")
    assert c3.half_width == pytest.approx(3 * half, rel=1e-12) and c3.told_apart is False
    assert "cannot be told apart at this spread" in findings.comparison_text(c3, "mean_stress_ratio_2_10")


def test_with_one_seed_no_verdict_is_given():
    c = findings.compare(case(1, (1.2, float("nan"))), case(3, (0.9, 0.01)), "mean_stress_ratio_2_10")
    assert c.half_width is None and c.told_apart is None
    assert "spread is not known" in findings.comparison_text(c, "mean_stress_ratio_2_10")


def test_rankings_put_the_highest_ratio_and_the_least_dilation_first():
    table = {"none_6.7kPa": case(3, (0.80, 0.02), dilation=(-0.060, 0.004)),
             "BG1_6.7kPa": case(3, (0.95, 0.02), dilation=(-0.020, 0.004)),
             "TG3_6.7kPa": case(3, (0.85, 0.02), dilation=(-0.040, 0.004))}
    assert findings.ranking(table, list(table), "mean_stress_ratio_2_10") == ["BG1_6.7kPa", "TG3_6.7kPa", "none_6.7kPa"]
    # eps_n is compression positive: the least dilation is the largest eps_n
    assert findings.ranking(table, list(table), "normal_strain_at_10pct")[0] == "BG1_6.7kPa"
    text = findings.findings(table)
    assert len(text) == 3 and all(t.startswith("- At 6.7 kPa") for t in text)
    assert "highest first: BG1_6.7kPa 0.95 +- 0.02 (3 seeds); TG3_6.7kPa" in text[0]
    assert "least dilation first: BG1_6.7kPa -2 +- 0.4 % (3 seeds)" in text[2]
    assert ": told apart" in text[0]          # 0.10 against 2 sqrt(2 x 0.02^2 / 3) = 0.033


def test_a_reinforced_sample_packed_otherwise_is_said_so():
    # BG2's samples 0.7 kN/m^3 denser than the unreinforced ones, beyond 2 standard errors
    # (2 sqrt(0.05^2/3 + 0.06^2/3) = 0.090); TG3's within them; BG1 with one seed: no verdict
    table = {"none_6.7kPa": row(3, unit_weight_kN_m3=(14.96, 0.06)),
             "BG2_6.7kPa": row(3, unit_weight_kN_m3=(15.67, 0.05)),
             "TG3_6.7kPa": row(3, unit_weight_kN_m3=(15.00, 0.05)),
             "BG1_6.7kPa": row(1, unit_weight_kN_m3=(15.3, float("nan"))),
             "none_20.5kPa": row(3, unit_weight_kN_m3=(16.0, 0.05))}     # another normal stress: not compared
    text = {s.split(",")[1].split()[0]: s for s in findings.density_sentences(table)}
    assert sorted(text) == ["BG1_6.7kPa", "BG2_6.7kPa", "TG3_6.7kPa"]
    assert "15.7 +- 0.05 kN/m^3 (3 seeds) against none_6.7kPa 15 +- 0.06 kN/m^3 (3 seeds)" in text["BG2_6.7kPa"]
    assert "+0.71 kN/m^3" in text["BG2_6.7kPa"] and ": told apart" in text["BG2_6.7kPa"]
    assert "differ by the packing as well as by the grid" in text["BG2_6.7kPa"]
    assert "cannot be told apart at this spread" in text["TG3_6.7kPa"] and "packing" not in text["TG3_6.7kPa"]
    assert "spread is not known" in text["BG1_6.7kPa"] and "not known yet" in text["BG1_6.7kPa"]
    # without the unreinforced sample's unit weight there is nothing to compare with
    table["none_6.7kPa"]["unit_weight_kN_m3"] = None
    assert findings.density_sentences(table) == []


def test_the_unreinforced_trend_with_the_normal_stress():
    table = {f"none_{s}kPa": case(3, (w, 0.01), dilation=(e, 0.002))
             for s, w, e in (("6.7", 0.95, -0.08), ("20.5", 0.85, -0.05), ("45", 0.75, -0.02))}
    table["none_35kPa_mu0.5"] = case(3, (0.5, 0.01))        # a friction case is not on the stress axis
    text = findings.stress_trend_sentences(table)
    assert text[0].startswith("Unreinforced, mean tau/sigma_n over eps_s = 2-10 % falls as sigma_n rises: 6.7 kPa")
    assert "rises as sigma_n rises" in text[1]
    assert "mu0.5" not in " ".join(text)
    table["none_20.5kPa"]["mean_stress_ratio_2_10"] = 0.99
    assert "does not change monotonically" in findings.stress_trend_sentences(table)[0]


def test_the_friction_trend_at_35_kPa():
    # one seed of mu = 0.5 and 1.0, three of 0.7: ordered by mu read from the names (not by
    # the table's order), the 35 kPa unreinforced stress case left out, no verdict with one seed
    table = {"none_35kPa_mu1": case(1, (1.1, float("nan"))), "none_35kPa_mu0.5": case(1, (0.6, float("nan"))),
             "none_35kPa_mu0.7": case(3, (0.8, 0.02)), "none_45kPa": case(3, (0.7, 0.01))}
    text = findings.friction_trend_sentences(table)
    assert len(text) == 2
    assert text[0].startswith("Unreinforced at 35 kPa, mean tau/sigma_n over eps_s = 2-10 % rises as the grains' "
                              "friction coefficient rises: 0.5 0.6 (1 seed); 0.7 0.8 +- 0.02 (3 seeds); 1 1.1 (1 seed).")
    assert "1 against 0.5: " in text[0] and "spread is not known" in text[0]
    assert "45kPa" not in " ".join(text) and len(findings.stress_trend_sentences(table)) == 0
    assert [t for t in findings.findings(table) if "at 35 kPa" in t] == [f"- {t}" for t in text]


def test_the_high_force_zone_is_the_half_maximum_width_around_the_peak():
    # 20 slices of 10 mm; the force 1 N everywhere but a bump 1, 2, 3, 5, 3, 2 N in slices 8-13:
    # median 1 N, max 5 N, half level 3 N: slices 10-12, i.e. z = 100-130 mm
    edges = np.arange(21) * 0.01
    f = np.ones(20)
    f[8:14] = [1, 2, 3, 5, 3, 2]
    f[19] = np.nan                      # an empty slice at the top
    prof = ForceProfile(edges[:-1], edges[1:], f, np.ones(20, dtype=int))
    lo, hi, fmax, med = findings.high_force_zone(prof)
    assert (lo, hi, fmax, med) == pytest.approx((0.10, 0.13, 5.0, 1.0), abs=1e-12)
    s = findings.zone_sentences([("BG1_6.7kPa", prof)])[0]
    assert "between z = 100 and 130 mm: a zone 30 mm thick (slices of 10 mm)" in s
    assert findings.high_force_zone(ForceProfile(edges[:-1], edges[1:], np.full(20, np.nan), np.zeros(20, dtype=int))) is None
