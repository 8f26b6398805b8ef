"""yade_geogrid.analysis.records on shear records written here with known figures. Plain Python:
numpy only, no YADE."""
import json
import math
import os

import pytest

from yade_geogrid.analysis import records

HERE = os.path.dirname(os.path.abspath(__file__))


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


TENSILE_EXAMPLES = os.path.join(HERE, "..", "..", "examples", "results", "tensile")


def _old_record(folder, n_grid_spheres, shear_damping=0.0):
    """A results.csv without anchor_force_N (before the shear force counted it): shear force
    100 N and a drive of 150 N on 0.09 m^2 at 1 kPa (tau/sigma_n 1.111 as recorded)."""
    os.makedirs(folder)
    cols = ["shear_displacement_mm", "shear_strain", "shear_force_N", "shear_stress_kPa", "shear_stress_corrected_kPa",
            "stress_ratio", "normal_strain", "moving_half_force_N"]
    with open(os.path.join(folder, "results.csv"), "w") as fh:
        fh.write("# comment\n" + ",".join(cols) + "\n")
        for mm in range(3):
            fh.write(f"{mm},{mm / 300},100,{100 / 0.09 / 1e3},{100 / (0.3 * (0.3 - mm / 1e3)) / 1e3},{100 / 90},0,150\n")
    with open(os.path.join(folder, "summary.json"), "w") as fh:
        json.dump(dict(n_grid_spheres=n_grid_spheres, shear_damping=shear_damping), fh)
    return os.path.join(folder, "results.csv")


def test_a_grid_record_without_its_anchors_takes_the_drive_as_its_shear_force(tmp_path):
    rows = records.read_shear_record(_old_record(str(tmp_path / "BG1_s1"), 500))
    for mm, r in enumerate(rows):
        assert r["shear_force_N"] == 150 and r["anchor_force_N"] == 50 and r["anchors_from_balance"] == 1
        assert r["stress_ratio"] == pytest.approx(150 / 90, rel=1e-12)
        assert r["shear_stress_kPa"] == pytest.approx(150 / 0.09 / 1e3, rel=1e-12)
        assert r["shear_stress_corrected_kPa"] == pytest.approx(150 / (0.3 * (0.3 - mm / 1e3)) / 1e3, rel=1e-12)
    # an unreinforced record is read as written
    rows = records.read_shear_record(_old_record(str(tmp_path / "none_s1"), 0))
    assert all(r["shear_force_N"] == 100 and "anchor_force_N" not in r for r in rows)
    # a damped shear's drive holds the damping's drag as well: refused
    with pytest.raises(ValueError, match="damping 0.2: expected 0"):
        records.read_shear_record(_old_record(str(tmp_path / "BG2_s1"), 500, shear_damping=0.2))


@pytest.mark.parametrize("grid", ["BG1", "BG2", "TG3"])
def test_the_committed_tensile_summaries_are_the_figures_of_their_records(grid):
    # A summary's figures are read off its record with the one definition of records: the
    # tensions at 2 and 5 % within the record's rounding (6 decimals of strain, at a slope of
    # a few hundred kN/m: 1e-4 relative), the ultimate and the clamps' mismatch up to it.
    d = os.path.join(TENSILE_EXAMPLES, grid)
    with open(os.path.join(d, "summary.json")) as fh:
        s = json.load(fh)
    f = records.tensile_figures(records.read_csv(os.path.join(d, "tensile.csv")))
    for k in ("tension_at_2pct_kN_per_m", "tension_at_5pct_kN_per_m"):
        assert f[k] == pytest.approx(s[k], rel=1e-4)
    assert s["failed"] and f["peak_kN_per_m"] == pytest.approx(s["ultimate_kN_per_m"], rel=1e-6)
    assert f["strain_at_peak"] == pytest.approx(s["strain_at_ultimate"], abs=1e-6)
    assert f["clamp_force_mismatch"] == pytest.approx(s["clamp_force_mismatch"], abs=1e-5)
    # quasi-static up to the ultimate, as the tensile test asserts up to 5 %
    assert s["clamp_force_mismatch"] < 0.02


def test_tensile_figures_leave_out_the_rows_after_the_peak():
    rows = [dict(strain=e, tension_kN_per_m=t, fixed_clamp_kN_per_m=t + d, moving_clamp_kN_per_m=t - d)
            for e, t, d in [(0.01, 2.0, 0.01), (0.02, 4.0, 0.02), (0.05, 10.0, 0.05), (0.06, 3.0, 20.0)]]
    f = records.tensile_figures(rows)
    assert f["peak_kN_per_m"] == 10.0 and f["strain_at_peak"] == 0.05
    assert f["clamp_force_mismatch"] == pytest.approx(0.1 / 10.0)       # the snap's 40 kN/m gap is not counted
    assert f["tension_at_2pct_kN_per_m"] == pytest.approx(4.0)
    assert f["tension_at_5pct_kN_per_m"] == pytest.approx(10.0)
    assert records.tension_at([0.01, 0.02], [1.0, 2.0], 0.05) is None


def test_bond_strains_round_trip_through_their_compressed_file(tmp_path):
    # bonds of a 0.3 m sheet: positions to 1e-7 relative, directions to 1e-5, strains to 7
    # significant digits, ids exact; the file is gzip (its first two bytes 1f 8b)
    import gzip
    import numpy as np
    rng = np.random.default_rng(3)
    n = 500
    d = rng.normal(size=(n, 3))
    d[:, 2] = 0
    d /= np.linalg.norm(d, axis=1)[:, None]
    b = records.BondStrains(id1=np.arange(n) + 7, id2=np.arange(n) + 100_000, midpoint_m=rng.uniform(0, 0.3, (n, 3)),
                            direction=d, length_m=rng.uniform(5e-4, 2e-3, n), strain=rng.normal(0, 1e-3, n))
    path = str(tmp_path / "grid_strain_5.csv.gz")
    b.to_csv(path)
    with open(path, "rb") as fh:
        assert fh.read(2) == b"\x1f\x8b"
    with gzip.open(path, "rt") as fh:
        assert fh.readline().strip() == "id1,id2,x_m,y_m,z_m,dir_x,dir_y,dir_z,length_m,axial_strain"
    c = records.BondStrains.read_csv(path)
    assert (c.id1 == b.id1).all() and (c.id2 == b.id2).all()
    assert np.allclose(c.midpoint_m, b.midpoint_m, rtol=1e-6, atol=0)
    assert np.allclose(c.length_m, b.length_m, rtol=1e-6, atol=0)
    assert np.max(np.abs(c.direction - b.direction)) <= 5e-6
    assert np.allclose(c.strain, b.strain, rtol=1e-6, atol=0)
    assert c.maximum == pytest.approx(b.maximum, rel=1e-6) and c.average == pytest.approx(b.average, rel=1e-6)
