"""The paper's campaign: its cases (direct_shear.ShearCase) x seeds, all with one preset and one
set of test settings, as a yade-batch parameter table whose every line is one run of
runs/campaign_job.py; finished runs (a summary.json in their folder) are left out, so
the same table resumes a campaign."""
import os
from dataclasses import dataclass

from ..procedures import subballast
from .direct_shear import ShearCase
from ..analysis.run_folder import RunFolder, session_log


@dataclass(frozen=True)
class CampaignCase:
    """One run of the campaign: its group (what the report averages over seeds) and case."""
    group: str
    case: ShearCase

    @property
    def name(self):
        return f"{self.group}_s{self.case.seed}"


def paper_cases(preset="quick", seeds=3, groups=None, **settings):
    """The paper's cases, each with seeds 1..seeds: unreinforced and with BG1, BG2 and TG3 at
    6.7 kPa; unreinforced at 20.5 and 45 kPa; the friction study at 35 kPa (mu = 0.5, 0.7,
    0.85, 1.0). Every case runs with the same preset (Tables 2 and 3, the grid calibration)
    and the same `settings`: ShearCase fields of the test's settings (TABLE_SETTINGS: the
    levers, the servo's integral part, the checkpoint interval). groups: the names of the
    cases to keep (e.g. ["none_6.7kPa", "TG3_6.7kPa"]; None: all)."""
    if not (isinstance(seeds, int) and seeds >= 1):
        raise ValueError(f"seeds = {seeds!r} is invalid: expected an integer >= 1")
    unknown = sorted(set(settings) - set(TABLE_SETTINGS.values()))
    if unknown:
        raise ValueError(f"settings {', '.join(unknown)} are not a campaign's: expected some of "
                         f"{', '.join(TABLE_SETTINGS.values())}")
    subballast.preset(preset)
    # the reinforcement study first (a batch runs the table in order), then the stress and
    # friction studies
    cases = [(f"{g}_6.7kPa", dict(grid=g, normal_stress_Pa=6.7e3)) for g in ("none", "BG1", "BG2", "TG3")]
    cases += [(f"none_{s:g}kPa", dict(grid="none", normal_stress_Pa=s * 1e3)) for s in (20.5, 45.0)]
    cases += [(f"none_35kPa_mu{mu:g}", dict(grid="none", normal_stress_Pa=35e3, friction=mu)) for mu in (0.5, 0.7, 0.85, 1.0)]
    if groups is not None:
        known = [name for name, _ in cases]
        unknown = [g for g in groups if g not in known]
        if unknown or not groups:
            raise ValueError(f"case groups {unknown or groups} are invalid: expected some of {', '.join(known)}")
        cases = [(name, kw) for name, kw in cases if name in groups]
    # seed by seed: one seed of every case first, then the next seed's
    return [CampaignCase(name, ShearCase(preset=preset, seed=seed, **kw, **settings)) for seed in range(1, seeds + 1)
            for name, kw in cases]


# the settings every case of a campaign shares: table column -> ShearCase field
TABLE_SETTINGS = {"servoIntegralSteps": "servo_integral_steps", "checkpointMm": "checkpoint_mm",
                  "inertialNumber": "inertial_number", "stiffnessNumber": "stiffness_number",
                  "contactDamping": "contact_damping_ratio", "massScaling": "mass_scaling"}
TABLE_COLUMNS = ("description", "grid", "normalStress", "friction", "seed", "preset", "distance") + \
    tuple(TABLE_SETTINGS) + ("samples", "out")


def write_table(cases, out_dir, path, samples_dir=None):
    """A yade-batch parameter table of `cases` (one line each; values are Python literals, as
    yade.utils.readParamsFromTable evaluates them), each run writing to out_dir/<name> and
    sharing the store of prepared samples `samples_dir` (None: none). Cases whose
    out_dir/<name>/summary.json exists are left out (done). Returns the lines written
    (without the header)."""
    rows = []
    for c in cases:
        d = os.path.join(out_dir, c.name)
        if os.path.exists(RunFolder(d).summary_json):
            continue
        k = c.case
        rows.append([c.name, repr(k.grid), repr(k.normal_stress_Pa), repr(k.friction), repr(k.seed), repr(k.preset),
                     repr(k.distance_m)] + [repr(getattr(k, f)) for f in TABLE_SETTINGS.values()] +
                    [repr(samples_dir), repr(os.path.abspath(d))])
    with open(path + ".tmp", "w") as fh:
        fh.write("# yade-geogrid direct shear campaign: run with\n#   scripts/yade-batch TABLE py/yade_geogrid/runs/campaign_job.py\n")
        fh.write(" ".join(TABLE_COLUMNS) + "\n")
        for r in rows:
            if any(" " in v for v in r):
                raise ValueError(f"table value with a space in {r}: yade-batch splits on blanks; use another --out")
            fh.write(" ".join(r) + "\n")
    os.replace(path + ".tmp", path)
    return rows


def keep_earlier_logs(logs_dir, names):
    """Before a batch starts the runs `names` again: YADE's batch runner writes each job's
    log afresh (logs_dir/<name>.log), so the log of an earlier session of a run it resumes
    (its preparation, its first millimetres) is kept as <name>.<k>.log (run_folder.
    session_log), k = 1, 2, ... in the order of the sessions. Returns the paths kept."""
    kept = []
    for name in names:
        log = os.path.join(logs_dir, name + ".log")
        if not os.path.isfile(log) or os.path.getsize(log) == 0:
            continue
        k = 1
        while os.path.exists(session_log(logs_dir, name, k)):
            k += 1
        os.replace(log, session_log(logs_dir, name, k))
        kept.append(session_log(logs_dir, name, k))
    return kept


def table_defaults():
    """Every table column's value for a job run without a table line (yade.utils.
    readParamsFromTable's keywords): ShearCase's defaults."""
    d = ShearCase()
    return dict(grid=d.grid, normalStress=d.normal_stress_Pa, friction=d.friction, seed=d.seed, preset=d.preset,
                distance=d.distance_m, **{col: getattr(d, f) for col, f in TABLE_SETTINGS.items()}, samples=None,
                out="")


def case_from_table_params(p):
    """ShearCase of a yade-batch job's parameters (yade.params.table)."""
    return ShearCase(grid=p.grid, normal_stress_Pa=float(p.normalStress), friction=p.friction, seed=int(p.seed),
                     preset=p.preset, distance_m=float(p.distance),
                     **{f: getattr(p, col) for col, f in TABLE_SETTINGS.items()})
