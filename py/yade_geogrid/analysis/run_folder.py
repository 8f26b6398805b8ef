"""A shear test's folder and the store of prepared samples, by name, with the standard
library alone: every file a run writes (RunFolder), its state (state.json, written
atomically), dropping the rows a run wrote after its last checkpoint, and a store of
prepared samples that tests differing only in their shear settings share (SampleStore)."""
import csv
import json
import os
import shutil
from dataclasses import dataclass


def write_json(path, obj, **dump_options):
    """Write obj as JSON to path atomically (a temporary file, then renamed): a reader never
    sees half a file, and an interrupted write leaves the old one."""
    with open(path + ".tmp", "w") as fh:
        json.dump(obj, fh, **dump_options)
    os.replace(path + ".tmp", path)


def copy_file(src, dst):
    """Copy src to dst atomically (a temporary copy, then renamed)."""
    shutil.copyfile(src, dst + ".tmp")
    os.replace(dst + ".tmp", dst)


def _named(name):
    """A RunFolder property: the path of the run's file `name`."""
    return property(lambda self: os.path.join(self.path, name), doc=f"the run's {name}")


@dataclass(frozen=True)
class RunFolder:
    """The files of one shear test (direct_shear.run_shear writes them; records and report
    read them)."""
    path: str

    results_csv = _named("results.csv")
    fabric_csv = _named("fabric.csv")
    polar_csv = _named("polar.csv")
    summary_json = _named("summary.json")
    state_json = _named("state.json")
    prepared_scene = _named("prepared.yade.gz")
    checkpoint_scene = _named("checkpoint.yade.gz")
    grid_reference = _named("grid_reference.npz")
    shear_png = _named("shear.png")
    fabric_png = _named("fabric.png")

    def file(self, name):
        return os.path.join(self.path, name)

    def force_profile_csv(self, pct):
        return self.file(f"force_profile_{pct}.csv")

    def grid_strain_csv(self, pct):
        return self.file(f"grid_strain_{pct}.csv")

    def paraview_prefix(self, pct):
        return self.file(f"paraview_{pct}")

    def read_state(self):
        """The run's state (state.json), {} when it has none yet."""
        if not os.path.exists(self.state_json):
            return {}
        with open(self.state_json) as fh:
            return json.load(fh)

    def save_state(self, state):
        write_json(self.state_json, state, indent=1)

    def records(self):
        """The run's row-by-row records (results, fabric, polar)."""
        return (self.results_csv, self.fabric_csv, self.polar_csv)


def truncate_csv(path, keep):
    """Drop the data rows of a CSV (comment lines and header kept) for which keep(row dict)
    is false, atomically: rows a run wrote after its last checkpoint, before it resumes."""
    if not os.path.exists(path):
        return
    with open(path) as fh:
        lines = fh.readlines()
    head = [ln for ln in lines if ln.startswith("#")]
    body = [ln for ln in lines if not ln.startswith("#")]
    if not body:
        return
    names = next(csv.reader([body[0]]))
    kept = [ln for ln in body[1:] if ln.strip() and keep(dict(zip(names, next(csv.reader([ln])))))]
    with open(path + ".tmp", "w") as fh:
        fh.writelines(head + [body[0]] + kept)
    os.replace(path + ".tmp", path)


PREPARED_FILES = ("prepared.yade.gz", "prepared.yade.gz.json", "prepared.json")


@dataclass(frozen=True)
class SampleStore:
    """Prepared samples by key (direct_shear.sample_key: preset, grid, seed, friction, the
    preset's preparation levers), each a folder of PREPARED_FILES."""
    path: str

    def folder(self, key):
        return os.path.join(self.path, key)

    def get(self, key, run: RunFolder):
        """Copy the prepared sample `key` into the run's folder; its state part, or None when
        the store has none."""
        d = self.folder(key)
        if not all(os.path.exists(os.path.join(d, f)) for f in PREPARED_FILES):
            return None
        for f in PREPARED_FILES[:2]:
            copy_file(os.path.join(d, f), run.file(f))
        with open(os.path.join(d, PREPARED_FILES[2])) as fh:
            return json.load(fh)

    def put(self, key, run: RunFolder, prepared):
        """Keep the run's prepared sample (its scene and `prepared`, the state part) as `key`;
        the description is written last, so that a sample half copied is never taken."""
        d = self.folder(key)
        os.makedirs(d, exist_ok=True)
        for f in PREPARED_FILES[:2]:
            copy_file(run.file(f), os.path.join(d, f))
        write_json(os.path.join(d, PREPARED_FILES[2]), prepared)
