"""The shear test end to end on a tiny reinforced sample, interrupted and resumed."""
import json
import os

import pytest

from yade_geogrid import campaign, shearbox as sb

from test_subballast import SMALL, SMALL_BOX


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    out = str(tmp_path_factory.mktemp("shear"))
    case = campaign.ShearCase(grid="TG3", normal_stress_Pa=6.7e3, preset="quick", seed=2, distance_m=0.002,
                              velocity_m_s=0.2, checkpoint_mm=1.0)
    first = campaign.run_shear(case, out, preset=SMALL, geometry=SMALL_BOX, progress=False, stop_after_m=0.001)
    with open(os.path.join(out, "state.json")) as fh:
        interrupted = json.load(fh)
    summary = campaign.run_shear(case, out, preset=SMALL, geometry=SMALL_BOX, progress=False)
    return out, case, first, interrupted, summary


def test_interrupted_run_stops_at_a_checkpoint_and_resumes(tiny_run):
    out, case, first, interrupted, summary = tiny_run
    assert first is None
    assert interrupted["checkpoint"] and 0.9e-3 <= interrupted["recorder"]["next_m"] - 1e-3 <= 1.1e-3
    rows = sb.read_record(os.path.join(out, "results.csv"))
    mm = [r["shear_displacement_mm"] for r in rows]
    assert mm == sorted(mm) and len(set(round(m) for m in mm)) == len(mm)        # no row twice
    assert mm[0] == pytest.approx(0.0, abs=1e-9) and mm[-1] == pytest.approx(2.0, abs=0.05)


def test_summary_keys_ranges_and_files(tiny_run):
    out, case, first, interrupted, summary = tiny_run
    for k in ("peak_stress_ratio", "shear_strain_at_peak", "normal_strain_at_10pct", "max_inertial_number",
              "n_clumps", "n_grid_spheres", "seconds"):
        assert k in summary
    assert 0 < summary["peak_stress_ratio"] < 5
    assert 0 <= summary["shear_strain_at_peak"] <= 0.002 / SMALL_BOX.length_m + 1e-9
    assert abs(summary["normal_strain_at_10pct"]) < 0.05
    assert summary["n_clumps"] > 100 and summary["n_grid_spheres"] > 100
    assert summary["max_inertial_number"] > 0 and summary["seconds"] > 0
    for f in ("results.csv", "fabric.csv", "polar.csv", "force_profile_0.csv", "grid_strain_0.csv", "summary.json",
              "shear.png", "fabric.png", "prepared.yade.gz", "checkpoint.yade.gz"):
        assert os.path.getsize(os.path.join(out, f)) > 0, f
    rows = sb.read_record(os.path.join(out, "results.csv"))
    assert all(r["normal_stress_kPa"] == pytest.approx(6.7, rel=0.2) for r in rows[1:])


def test_another_case_in_the_same_directory_is_refused(tiny_run):
    out = tiny_run[0]
    with pytest.raises(ValueError, match="another case"):
        campaign.run_shear(campaign.ShearCase(grid="none", distance_m=0.002), out, preset=SMALL, geometry=SMALL_BOX,
                           progress=False)


def test_bad_cases_are_refused():
    with pytest.raises(ValueError, match="'BG9'"):
        campaign.ShearCase(grid="BG9")
    with pytest.raises(ValueError, match="-6700"):
        campaign.ShearCase(normal_stress_Pa=-6700)
