"""A run's folder and the store of prepared samples, with the standard library alone (no
YADE): file names, the state written and read back, the rows a resumed run drops, and a
sample put into the store and taken out into another run."""
import os

from yade_geogrid.analysis.run_folder import PREPARED_FILES, RunFolder, SampleStore, truncate_csv


def test_names_and_state(tmp_path):
    run = RunFolder(str(tmp_path))
    assert run.results_csv == str(tmp_path / "results.csv") and run.force_profile_csv(5) == str(tmp_path / "force_profile_5.csv")
    assert run.records() == (run.results_csv, run.fabric_csv, run.polar_csv)
    assert run.read_state() == {}
    run.save_state({"case": {"seed": 2}, "snapshots": [0, 5]})
    assert run.read_state() == {"case": {"seed": 2}, "snapshots": [0, 5]}
    assert sorted(os.listdir(tmp_path)) == ["state.json"]          # no temporary file left


def test_truncate_keeps_comments_header_and_the_rows_asked_for(tmp_path):
    path = tmp_path / "results.csv"
    path.write_text("# units\nshear_displacement_mm,stress_ratio\n0,0.1\n1,0.9\n2,1.2\n3,1.1\n")
    truncate_csv(str(path), lambda r: float(r["shear_displacement_mm"]) <= 2)
    assert path.read_text() == "# units\nshear_displacement_mm,stress_ratio\n0,0.1\n1,0.9\n2,1.2\n"
    truncate_csv(str(tmp_path / "none.csv"), lambda r: True)         # a file not written yet: nothing to do
    assert not (tmp_path / "none.csv").exists()


def test_a_stored_sample_goes_into_another_run(tmp_path):
    first, second = RunFolder(str(tmp_path / "a")), RunFolder(str(tmp_path / "b"))
    os.makedirs(first.path)
    os.makedirs(second.path)
    for f in PREPARED_FILES[:2]:
        with open(first.file(f), "wb") as fh:
            fh.write(f.encode() * 3)
    store = SampleStore(str(tmp_path / "store"))
    assert store.get("quick_none_s1", second) is None                 # not there yet
    store.put("quick_none_s1", first, {"n_clumps": 12})
    assert store.get("quick_none_s1", second) == {"n_clumps": 12}
    for f in PREPARED_FILES[:2]:
        assert open(second.file(f), "rb").read() == f.encode() * 3
    assert sorted(os.listdir(store.folder("quick_none_s1"))) == sorted(PREPARED_FILES)
