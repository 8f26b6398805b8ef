"""Where a consolidation's unbalanced force sits: a shear run's prepared sample consolidated
as the run does it (direct_shear.consolidate_prepared, with the run's own case settings from
its state.json), stopped after STEPS steps of the consolidation if it has not settled by then;
then the clumps with the largest resultant force (their members' contact forces plus their
true weight), with their contacts, wall contacts, position, mass (scaled and true) and speed.
Reads the run folder, writes nothing.

Run:  scripts/yade -j1 -n -x benchmarks/consolidation_unbalanced.py RUN_DIR [STEPS] [TOP] [SAFETY]
      (STEPS default 20000, TOP default 12; SAFETY: the time-step safety factor of the shear
      box's engines, shearbox.engines(timestep_safety=...), default the package's 0.8;
      STEPPER=yade in the environment: shearbox.engines(clump_rotation_step=False), YADE's
      GlobalStiffnessTimeStepper; STEPPER=clump, the default: the package's
      ClumpStiffnessTimeStepper, which also counts each clump's rotation about its centre)
"""
import functools
import os
import sys

from yade import O

from yade_geogrid.analysis.run_folder import RunFolder
from yade_geogrid.procedures import shearbox as sb, subballast
from yade_geogrid.runs import direct_shear as ds


def main(run_dir, steps, top, safety=None):
    folder = RunFolder(run_dir)
    if not (folder.has_state() and os.path.exists(folder.prepared_scene)):
        sys.exit(f"{run_dir}: expected a shear run's folder holding state.json and its prepared sample")
    state = folder.read_state()
    case = ds.ShearCase(**state.case)
    consolidate = sb.consolidate
    if safety is not None:
        if not 0 < safety <= 1:
            sys.exit(f"SAFETY {safety} is invalid: expected a time-step safety factor in (0, 1]")
        sb.engines = functools.partial(sb.engines, timestep_safety=safety)
    stepper = os.getenv("STEPPER", "clump")
    if stepper not in ("yade", "clump"):
        sys.exit(f"STEPPER={stepper} is invalid: expected 'yade' or 'clump'")
    sb.engines = functools.partial(sb.engines, clump_rotation_step=stepper == "clump")

    def limited(*a, **k):   # the run's consolidation, for at most `steps` steps
        k["max_steps"] = steps
        try:
            return consolidate(*a, **k)
        except RuntimeError as e:
            print("not settled:", e, flush=True)
    sb.consolidate = limited
    ds.consolidate_prepared(run_dir, state, case.normal_stress_Pa, ds.shear_preset(case), progress=True)
    ts = [e for e in O.engines if e.__class__.__name__.endswith("TimeStepper")][0]
    print(f"time step {O.dt:.4g} s ({ts.__class__.__name__}"
          + (f"; its clumps' rotation step {ts.clumpRotationDt:.4g} s)" if hasattr(ts, "clumpRotationDt") else ")"), flush=True)
    true = subballast.true_masses()
    rows = []
    for c, res in zip(state.clump_ids, subballast.clump_resultants(state.clump_ids)):
        b = O.bodies[c]
        members = list(b.shape.members.keys())
        contacts = [i for m in members for i in O.bodies[m].intrs() if i.isReal]
        walls = sum(1 for i in contacts if "Box" in (O.bodies[i.id1].shape.__class__.__name__,
                                                    O.bodies[i.id2].shape.__class__.__name__))
        rows.append((res.norm(), c, len(contacts), walls, b.state.pos, b.state.mass, true.get(c, b.state.mass),
                     b.state.vel.norm()))
    rows.sort(key=lambda r: -r[0])
    total = sum(r[0] for r in rows)
    print(f"step {O.iter}: unbalanced ratio {subballast.unbalanced_force_ratio(state.clump_ids):.3f}; "
          f"sum of |resultant| {total:.3f} N over {len(rows)} clumps, the {top} largest hold "
          f"{sum(r[0] for r in rows[:top]) / total:.0%}")
    for r in rows[:top]:
        print(f"  clump {r[1]}: |resultant| {r[0]:.3f} N, {r[2]} contacts ({r[3]} with walls), at "
              f"({r[4][0]:.3f}, {r[4][1]:.3f}, {r[4][2]:.3f}) m, mass {r[5]:.4g} kg (true {r[6]:.4g}), speed {r[7]:.3g} m/s")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 20000, int(sys.argv[3]) if len(sys.argv) > 3 else 12,
         float(sys.argv[4]) if len(sys.argv) > 4 else None)
    sys.stdout.flush()
    os._exit(0)
