"""One line of a campaign table, as a yade-batch job (written and started by
`scripts/geogrid campaign`; by hand: `scripts/yade-batch DIR/campaign.table
py/yade_geogrid/runs/campaign_job.py`). Reads its line of the table, runs (or resumes) that
direct shear test in the line's `out` directory, and exits with 0 once its summary is written."""
import os
import sys

from yade_geogrid.runs import campaign, direct_shear


def main():
    from yade import utils
    utils.readParamsFromTable(noTableOk=False, **campaign.table_defaults())
    from yade.params import table
    if not table.out:
        raise ValueError("the table line has no `out` directory")
    case = campaign.case_from_table_params(table)
    summary = direct_shear.run_shear(case, table.out, samples_dir=table.samples)
    print({k: summary[k] for k in ("peak_stress_ratio", "shear_strain_at_peak", "normal_strain_at_10pct", "seconds")})
    return 0 if summary else 1


JOB_SCRIPT = os.path.abspath(__file__)
"""This file, for yade-batch."""

if __name__ == "__main__":   # YADE runs -x scripts as __main__; an import does nothing
    code = main()
    sys.stdout.flush()
    os._exit(code)
