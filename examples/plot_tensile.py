"""The three grids' DEM tensile curves with Table 1's targets in one figure (the paper's
Fig. 4 equivalent), from the output directories of `scripts/geogrid tensile`:

    scripts/yade -n -x examples/plot_tensile.py OUT.png DIR_BG1 DIR_BG2 DIR_TG3
"""
import json
import os
import sys

import numpy as np

from yade_geogrid.geometry import sheets
from yade_geogrid.analysis import plots

out, dirs = sys.argv[1], sys.argv[2:]
curves = []
for d in dirs:
    with open(os.path.join(d, "summary.json")) as fh:
        name = json.load(fh)["grid"]
    rec = np.genfromtxt(os.path.join(d, "tensile.csv"), delimiter=",", skip_header=2)
    curves.append((rec[:, 0], rec[:, 1], name, sheets.grid(name)))
plots.tensile_curves(curves, out, title="DEM tensile tests, calibrated bond stiffness")
print("wrote", out)
import os as _os  # noqa: E402
_os._exit(0)
