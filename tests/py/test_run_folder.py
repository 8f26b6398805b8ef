"""A run's folder and the store of prepared samples, with the standard library alone (no
YADE): file names, the state written and read back, the rows a resumed run drops, and a
sample put into the store and taken out into another run."""
import json
import os

import pytest

from yade_geogrid.analysis.run_folder import PREPARED_FILES, RunFolder, RunState, SampleStore, collect_finished, truncate_csv


def test_names_and_state(tmp_path):
    run = RunFolder(str(tmp_path))
    assert run.results_csv == str(tmp_path / "results.csv") and run.force_profile_csv(5) == str(tmp_path / "force_profile_5.csv")
    assert run.records() == (run.results_csv, run.fabric_csv, run.polar_csv)
    assert not run.has_state() and run.read_state() == RunState()
    run.save_state(RunState(case={"seed": 2}, snapshots=[0, 5]))
    back = run.read_state()
    assert run.has_state() and back.case == {"seed": 2} and back.snapshots == [0, 5] and not back.prepared
    assert sorted(os.listdir(tmp_path)) == ["state.json"]          # no temporary file left


def test_a_state_takes_a_prepared_sample_and_refuses_unknown_keys(tmp_path):
    run = RunFolder(str(tmp_path))
    state = RunState()
    state.take_prepared(dict(n_clumps=3, clump_ids=[4, 9, 14], sizes_m=[0.01, 0.02, 0.03], d50_m=0.02))
    assert state.prepared and state.clump_ids == [4, 9, 14] and state.d50_m == 0.02
    with pytest.raises(ValueError, match=r"\['porosity'\]"):
        state.take_prepared(dict(porosity=0.4))
    # a state.json of an older run, without the fields added since, reads with their defaults
    with open(run.state_json, "w") as fh:
        json.dump(dict(case={"seed": 1}, prepared=True, n_clumps=3, seconds=12.5), fh)
    old = run.read_state()
    assert old.seconds == 12.5 and old.snapshots == [] and old.recorder == {} and not old.checkpoint
    with open(run.state_json, "w") as fh:
        json.dump(dict(case={}, clumps=[1, 2]), fh)
    with pytest.raises(ValueError, match=r"state.json has keys \['clumps'\]"):
        run.read_state()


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


def test_the_small_files_of_a_run_are_copied_without_scenes_or_id_lists(tmp_path):
    run = RunFolder(str(tmp_path / "run"))
    os.makedirs(run.path)
    for f in ("results.csv", "fabric.csv", "force_profile_5.csv", "grid_strain_5.csv.gz", "summary.json", "checkpoint.yade.gz",
              "checkpoint.yade.gz.json", "paraview_5_grains.vtk", "grid_reference.npz"):
        with open(run.file(f), "w") as fh:
            fh.write(f)
    run.save_state(RunState(case={"seed": 3}, prepared=True, clump_ids=[1, 8], grid_ids=[20, 21], sizes_m=[0.01, 0.02],
                            n_clumps=2))
    names = run.copy_small_files(str(tmp_path / "copy"))
    assert names == ["fabric.csv", "force_profile_5.csv", "grid_strain_5.csv.gz", "results.csv", "summary.json", "state.json"]
    assert sorted(os.listdir(tmp_path / "copy")) == sorted(names)
    assert open(tmp_path / "copy" / "results.csv").read() == "results.csv"
    copy = RunFolder(str(tmp_path / "copy")).read_state()
    assert copy.case == {"seed": 3} and copy.n_clumps == 2 and copy.clump_ids == copy.grid_ids == copy.sizes_m == []


def test_a_campaigns_finished_runs_are_collected_with_their_logs(tmp_path):
    camp = tmp_path / "campaign"
    for name, finished in (("none_6.7kPa_s1", True), ("BG1_6.7kPa_s1", False)):
        os.makedirs(camp / name)
        (camp / name / "results.csv").write_text("rows of " + name)
        (camp / name / "checkpoint.yade.gz").write_text("scene")
        if finished:
            (camp / name / "summary.json").write_text("{}")
    os.makedirs(camp / "logs")
    (camp / "logs" / "none_6.7kPa_s1.log").write_text("log")
    (camp / "logs" / "none_6.7kPa_s1.1.log").write_text("its first session")
    (camp / "logs" / "none_6.7kPa_s10.log").write_text("another run's")
    (camp / "logs" / "BG1_6.7kPa_s1.log").write_text("still going")
    assert collect_finished(str(camp), str(tmp_path / "dest")) == ["none_6.7kPa_s1"]
    assert sorted(os.listdir(tmp_path / "dest")) == ["logs", "none_6.7kPa_s1"]
    assert sorted(os.listdir(tmp_path / "dest" / "none_6.7kPa_s1")) == ["results.csv", "summary.json"]
    assert sorted(os.listdir(tmp_path / "dest" / "logs")) == ["none_6.7kPa_s1.1.log", "none_6.7kPa_s1.log"]
    with pytest.raises(FileNotFoundError, match="expected a campaign's --out"):
        collect_finished(str(tmp_path / "nowhere"), str(tmp_path / "dest"))
