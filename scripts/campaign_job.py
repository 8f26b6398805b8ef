"""One run of a campaign table, as a yade-batch job (see `scripts/geogrid campaign`):
    scripts/yade-batch DIR/campaign.table scripts/campaign_job.py
Reads its line of the table, runs (or resumes) that direct shear test in the line's `out`
directory, and exits with 0 once its summary is written."""
import os
import sys

from yade import utils

from yade_geogrid import campaign, direct_shear

utils.readParamsFromTable(noTableOk=False, **campaign.table_defaults())
from yade.params import table  # noqa: E402

if not table.out:
    raise ValueError("the table line has no `out` directory")
case = campaign.case_from_table_params(table)
summary = direct_shear.run_shear(case, table.out, samples_dir=table.samples)
print({k: summary[k] for k in ("peak_stress_ratio", "shear_strain_at_peak", "normal_strain_at_10pct", "seconds")})
sys.stdout.flush()
os._exit(0 if summary else 1)
