"""How a consolidation's unbalanced force evolves: a shear run's prepared sample consolidated
as the run does it (direct_shear.consolidate_prepared, with the run's case settings from its
state.json, on a copy of its files), STEPS steps of the consolidation in blocks of 500, and
after each block the plate's height, the unbalanced-force ratio, the share of the sum of the
clumps' |resultant| held by the 20 largest and their median height above the shear plane, and
the clumps' kinetic energy. Writes nothing in the run folder.

Run:  scripts/yade -j1 -n -x benchmarks/consolidation_history.py RUN_DIR [STEPS]   (default 5000)
      STEPPER=yade in the environment: YADE's GlobalStiffnessTimeStepper in place of the
      package's ClumpStiffnessTimeStepper (shearbox.engines(clump_rotation_step=False))
"""
import functools
import os
import shutil
import sys
import tempfile

import numpy as np
from yade import O

from yade_geogrid.analysis.run_folder import RunFolder
from yade_geogrid.procedures import shearbox as sb, subballast
from yade_geogrid.runs import direct_shear as ds

BLOCK = 500


def main(run_dir, steps):
    tmp = tempfile.mkdtemp(prefix="consolidation_history_")
    for f in ("prepared.yade.gz", "prepared.yade.gz.json", "state.json"):
        if not os.path.exists(os.path.join(run_dir, f)):
            sys.exit(f"{run_dir}: {f} not found: expected a shear run's folder holding its prepared sample")
        shutil.copy(os.path.join(run_dir, f), tmp)
    state = RunFolder(tmp).read_state()
    case = ds.ShearCase(**state.case)
    clumps = state.clump_ids

    def history(box, servo, **kw):   # in place of shearbox.consolidate: blocks of BLOCK steps, reported
        zc = box.geometry.shear_plane_z_m
        for _ in range(max(1, steps // BLOCK)):
            O.run(BLOCK, True)
            res = np.array([r.norm() for r in subballast.clump_resultants(clumps)])
            top = np.argsort(-res)[:20]
            z = np.array([O.bodies[clumps[i]].state.pos[2] - zc for i in top])
            print(f"step {O.iter}: plate at {O.bodies[box.plate].state.pos[2] * 1e3:.4f} mm, stress "
                  f"{servo.measuredStress:.1f} Pa, unbalanced {subballast.unbalanced_force_ratio(clumps):.4f}, "
                  f"the 20 largest resultants {res[top].sum() / res.sum():.3f} of the sum at a median "
                  f"{np.median(z) * 1e3:.0f} mm from the shear plane, clumps' kinetic energy "
                  f"{subballast.kinetic_energy(clumps):.3g} J", flush=True)
    sb.consolidate = history
    stepper = os.getenv("STEPPER", "clump")
    if stepper not in ("yade", "clump"):
        sys.exit(f"STEPPER={stepper} is invalid: expected 'yade' or 'clump'")
    sb.engines = functools.partial(sb.engines, clump_rotation_step=stepper == "clump")
    ds.consolidate_prepared(tmp, state, case.normal_stress_Pa, ds.shear_preset(case), progress=True)
    shutil.rmtree(tmp)


main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 5000)
os._exit(0)
