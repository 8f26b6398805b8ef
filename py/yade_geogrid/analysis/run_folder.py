"""A shear test's folder and the store of prepared samples, by name, with the standard
library alone: every file a run writes (RunFolder), its state (RunState, state.json written
atomically), dropping the rows a run wrote after its last checkpoint, and a store of
prepared samples that tests differing only in their shear settings share (SampleStore)."""
import csv
import json
import os
import shutil
from dataclasses import asdict, dataclass, field, fields
from typing import Optional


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


@dataclass
class RunState:
    """How far a shear test has got, and what its later phases need (state.json).

    The prepared sample's part (PREPARED_FIELDS; what a sample store keeps):
    n_clumps, clump_ids, sizes_m (each clump's sieve size [m]), n_spheres_grains,
    n_grid_spheres, grid_ids, d50_m [m], density_kg_m3, sample (the preparation's summary),
    sample_from_store (the store folder it came from, or None).
    The shear's part: levers (what the quasi-static levers set, as the summary states them),
    snapshots (the eps_s in % whose snapshot is written), layer_forces (their layers' mean
    contact forces [N]), shear_band_m, inertial_number, checkpoint (a checkpoint scene to
    resume from) and recorder (the ShearRecorder's state at it)."""
    case: dict = field(default_factory=dict)
    seconds: float = 0.0                  # wall time of every session of the run so far [s]
    prepared: bool = False
    n_clumps: int = 0
    clump_ids: list = field(default_factory=list)
    sizes_m: list = field(default_factory=list)
    n_spheres_grains: int = 0
    n_grid_spheres: int = 0
    grid_ids: list = field(default_factory=list)
    d50_m: Optional[float] = None
    density_kg_m3: Optional[float] = None
    sample: dict = field(default_factory=dict)
    sample_from_store: Optional[str] = None
    levers: dict = field(default_factory=dict)
    snapshots: list = field(default_factory=list)
    layer_forces: dict = field(default_factory=dict)
    shear_band_m: Optional[float] = None
    inertial_number: Optional[float] = None
    checkpoint: bool = False
    recorder: dict = field(default_factory=dict)

    @classmethod
    def from_dict(cls, d, source="state"):
        """A RunState from a state.json's dict (keys it lacks take their defaults: a run
        saved before a field existed). ValueError naming a key that is no field."""
        unknown = sorted(set(d) - {f.name for f in fields(cls)})
        if unknown:
            raise ValueError(f"{source} has keys {unknown} that a run's state does not have: expected only "
                             f"{[f.name for f in fields(cls)]}")
        return cls(**d)

    def take_prepared(self, prepared):
        """Take a prepared sample's part (a dict of PREPARED_FIELDS, as _prepare or a sample
        store gives it) and mark the run prepared."""
        unknown = sorted(set(prepared) - set(PREPARED_FIELDS))
        if unknown:
            raise ValueError(f"a prepared sample with keys {unknown}: expected only {list(PREPARED_FIELDS)}")
        for k, v in prepared.items():
            setattr(self, k, v)
        self.prepared = True

    def to_dict(self):
        return asdict(self)


#: the state's lists of body ids and sizes (a full-size sample's: megabytes), left out of a copy
ID_LISTS = ("clump_ids", "grid_ids", "sizes_m")
PREPARED_FIELDS = ("n_clumps", "clump_ids", "sizes_m", "n_spheres_grains", "n_grid_spheres", "grid_ids", "d50_m",
                   "density_kg_m3", "sample", "sample_from_store")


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
        return self.file(f"grid_strain_{pct}.csv.gz")

    def paraview_prefix(self, pct):
        return self.file(f"paraview_{pct}")

    def has_state(self):
        return os.path.exists(self.state_json)

    def read_state(self):
        """The run's RunState (state.json); a fresh RunState() when it has none yet."""
        if not self.has_state():
            return RunState()
        with open(self.state_json) as fh:
            return RunState.from_dict(json.load(fh), source=self.state_json)

    def save_state(self, state: "RunState"):
        write_json(self.state_json, state.to_dict(), indent=1)

    def records(self):
        """The run's row-by-row records (results, fabric, polar)."""
        return (self.results_csv, self.fabric_csv, self.polar_csv)

    def copy_small_files(self, dest):
        """Copy what a report is made from into the folder `dest` (created): the run's CSV
        records and JSON summary, and its state without the id lists (ID_LISTS) - no scene,
        checkpoint or snapshot, which are never committed. Returns the names copied."""
        os.makedirs(dest, exist_ok=True)
        names = sorted(f for f in os.listdir(self.path)
                       if (f.endswith((".csv", ".csv.gz")) or f == "summary.json") and os.path.isfile(self.file(f)))
        for f in names:
            copy_file(self.file(f), os.path.join(dest, f))
        if self.has_state():
            with open(self.state_json) as fh:
                state = json.load(fh)
            write_json(os.path.join(dest, "state.json"), {k: v for k, v in state.items() if k not in ID_LISTS}, indent=1)
            names.append("state.json")
        return names


def session_log(logs_dir, name, k):
    """The log of the k-th earlier session (k = 1, 2, ...) of the run `name` of a campaign:
    the batch runner writes logs_dir/<name>.log afresh, and the campaign keeps the one before
    as logs_dir/<name>.<k>.log."""
    return os.path.join(logs_dir, f"{name}.{k}.log")


def run_logs(logs_dir, name):
    """The names of the log files of the run `name` in logs_dir, sorted: its log and those of
    its earlier sessions (session_log)."""
    if not os.path.isdir(logs_dir):
        return []
    return sorted(f for f in os.listdir(logs_dir) if f == name + ".log"
                  or (f.startswith(name + ".") and f.endswith(".log") and f[len(name) + 1:-4].isdigit()))


def collect_finished(campaign_dir, dest):
    """Copy every finished run of a campaign folder (a run folder holding summary.json) into
    dest/<run> (RunFolder.copy_small_files) with its logs (campaign_dir/logs/<run>.log and
    those of its earlier sessions, <run>.<k>.log) into dest/logs: what its report is made from and what is committed of a campaign.
    Runs still going are left out. Returns the names of the runs copied."""
    if not os.path.isdir(campaign_dir):
        raise FileNotFoundError(f"{campaign_dir} is not a directory: expected a campaign's --out")
    names = []
    for name in sorted(os.listdir(campaign_dir)):
        run = RunFolder(os.path.join(campaign_dir, name))
        if not os.path.isfile(run.file("summary.json")):
            continue
        run.copy_small_files(os.path.join(dest, name))
        for f in run_logs(os.path.join(campaign_dir, "logs"), name):
            os.makedirs(os.path.join(dest, "logs"), exist_ok=True)
            copy_file(os.path.join(campaign_dir, "logs", f), os.path.join(dest, "logs", f))
        names.append(name)
    return names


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
