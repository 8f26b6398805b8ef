"""yade_geogrid.analysis.records on shear records written here with known figures. Plain Python:
numpy only, no YADE."""
import math

import pytest

from yade_geogrid.analysis import records


def record(ratio_of_strain, dilation, upto_mm=30, box_mm=300.0):
    """Rows at every mm: tau/sigma_n = ratio_of_strain(eps_s), eps_n = -dilation x eps_s."""
    return [dict(shear_strain=mm / box_mm, stress_ratio=ratio_of_strain(mm / box_mm), normal_strain=-dilation * mm / box_mm)
            for mm in range(upto_mm + 1)]


def test_peak_window_and_dilation_of_a_known_record():
    # tau/sigma_n rises linearly to 2 at eps_s = 1 % and stays there, then a spike of 3 at 25 mm
    rows = record(lambda e: min(2.0, 200 * e), dilation=0.5)
    rows[25]["stress_ratio"] = 3.0
    f = records.shear_figures(rows)
    assert f["peak_stress_ratio"] == 3.0 and f["shear_strain_at_peak"] == pytest.approx(25 / 300)
    # the window's rows: eps_s = 2 %..10 % are mm 6..30, all 2 but the spike
    assert f["mean_stress_ratio_2_10"] == pytest.approx((24 * 2.0 + 3.0) / 25)
    assert f["normal_strain_at_10pct"] == pytest.approx(-0.05) and f["reached_10pct"]
    assert f["final_shear_strain"] == pytest.approx(0.1)


def test_a_record_that_stops_short_gives_its_last_dilation_flagged():
    f = records.shear_figures(record(lambda e: 1.0, dilation=0.3, upto_mm=12))
    assert not f["reached_10pct"] and f["normal_strain_at_10pct"] == pytest.approx(-0.3 * 12 / 300)
    f = records.shear_figures(record(lambda e: 1.0, dilation=0.3, upto_mm=5))   # short of the window
    assert math.isnan(f["mean_stress_ratio_2_10"])
    with pytest.raises(ValueError, match="without rows"):
        records.shear_figures([])


def test_a_record_ending_a_hair_short_of_10_percent_reaches_it():
    rows = record(lambda e: 1.0, dilation=0.2)
    rows[-1]["shear_strain"] = 0.1 - 1e-9
    assert records.shear_figures(rows)["reached_10pct"]


def test_mean_grain_contacts_during_shear_leaves_out_the_start():
    rows = [dict(shear_strain=0.0, n_contacts=7000)] + [dict(shear_strain=k / 100, n_contacts=3000 + k) for k in (1, 5, 10, 12)]
    assert records.mean_grain_contacts(rows) == pytest.approx((3001 + 3005 + 3010) / 3)
    assert math.isnan(records.mean_grain_contacts(rows[:1]))


def test_read_csv_skips_comment_lines(tmp_path):
    p = tmp_path / "r.csv"
    p.write_text("# a: unit\nshear_strain,stress_ratio\n0,0\n0.01,1.5\n")
    assert records.read_csv(str(p)) == [dict(shear_strain=0.0, stress_ratio=0.0), dict(shear_strain=0.01, stress_ratio=1.5)]
