"""The interaction container's order and the cost of a step: VerletInsertionSortCollider with
its container sorted by the bodies' ids at every run (sortInteractions=True) and as made, the
held-back pairs taken out without moving the others (the default), against YADE's
InsertionSortCollider, on three scenes:

- quick: a consolidated quick sample (a scene file), sheared as the campaign shears it;
- hexa: the throughput harness's regular packing of 5.5 mm spheres in the quick box
  (throughput_case.hexa_scene), the dense case;
- drum: YADE's DEM2020 rotating drum (throughput_case, as in benchmarks/throughput.py).

Each (scene, variant) runs in its own YADE process at 1 thread: 100 steps, then the best of 4
blocks of 100 steps; the variants alternate within each round, and the table gives every
round's figure and the median.

Run:  scripts/yade -n -x benchmarks/interaction_order.py QUICK_SCENE [ROUNDS]
  QUICK_SCENE  a consolidated quick sample, e.g. from
               scripts/yade -j1 -n -x benchmarks/throughput_case.py consolidate \\
                 '{"sample": RUN_DIR, "out": "consolidated.yade.gz"}'
"""
import json
import os
import subprocess
import sys
import tempfile
from statistics import median

here = os.path.dirname(os.path.abspath(sys.argv[0]))   # under `yade -x`, __file__ is yade's own
root = os.path.dirname(here)
VARIANTS = ("ids", "as-made", "yade")
SCENES = ("quick", "hexa", "drum")


def one(variant, scene, quick_scene):
    """In this process: build the scene, set the collider, time the step."""
    sys.path.insert(0, here)
    import throughput_case as tc
    from timing import timed_steps
    from yade import O
    if scene == "quick":
        from yade_geogrid.procedures import shearbox as sb, shearing, subballast
        box = sb.load_scene(quick_scene)
        servo = sb.find_servo()
        v = shearing.quasi_static_velocity(subballast.preset("quick").params.density_kg_m3, servo.targetStress,
                                           subballast.preset("quick").shear_inertial_number)
        shearing.shear_engines(servo, v, damping=0.0)
        sb.set_shear_velocity(box, v)
    elif scene == "hexa":
        tc.hexa_scene(0.0055)
    else:
        src = yade_examples()   # before the chdir: the scripts' paths are relative to the checkout
        os.chdir(tempfile.mkdtemp(prefix="interaction_order_drum_"))
        tc.drum_inputs(os.getcwd())
        tc.run_yade_example(os.path.join(src, "DEM2020Benchmark", "Case2_rotating_drum_openmp.py"),
                            stop_before="O.resetTime()", argv=["0.001"])
    tc.replace_collider("InsertionSortCollider" if variant == "yade" else "VerletInsertionSortCollider")
    if variant != "yade":
        [e for e in O.engines if "Collider" in e.__class__.__name__][0].sortInteractions = (variant == "ids")
    O.run(100, True)
    best = float("inf")
    for _ in range(4):
        best = min(best, timed_steps(100) / 100)
    print("RESULT " + json.dumps(dict(scene=scene, variant=variant, s_per_step=best, interactions=len(O.interactions))),
          flush=True)


def yade_examples():
    sys.path.insert(0, here)
    from throughput import yade_env
    return os.path.join(yade_env()["YADE_SOURCE_DIR"], "examples")


def main(quick_scene, rounds):
    if not os.path.exists(quick_scene):
        sys.exit(f"QUICK_SCENE {quick_scene} not found: expected a consolidated quick sample (see the usage)")
    if rounds < 1:
        sys.exit(f"ROUNDS {rounds} is invalid: expected an integer >= 1")
    times = {}
    for r in range(rounds):
        for scene in SCENES:
            for variant in (VARIANTS if r % 2 == 0 else VARIANTS[::-1]):
                p = subprocess.run([os.path.join(root, "scripts", "yade"), "-j1", "-n", "-x", os.path.abspath(sys.argv[0]),
                                    "--one", variant, scene, quick_scene], capture_output=True, text=True)
                lines = [ln for ln in p.stdout.splitlines() if ln.startswith("RESULT ")]
                if not lines:
                    sys.stderr.write(p.stdout[-2000:] + p.stderr[-2000:])
                    sys.exit(f"{scene} {variant} failed (exit {p.returncode})")
                res = json.loads(lines[-1][7:])
                times.setdefault((scene, variant), []).append(res)
                print(f"round {r}: {scene:5s} {variant:7s} {res['s_per_step']:.5f} s/step, {res['interactions']} interactions",
                      flush=True)
    print("\n| scene | variant | interactions | s/step (rounds) | median | / yade's |\n|---|---|---|---|---|---|")
    for scene in SCENES:
        ref = median(x["s_per_step"] for x in times[(scene, "yade")])
        for variant in VARIANTS:
            xs = times[(scene, variant)]
            m = median(x["s_per_step"] for x in xs)
            each = ", ".join(f"{x['s_per_step']:.4f}" for x in xs)
            print(f"| {scene} | {variant} | {xs[-1]['interactions']:,} | {each} | {m:.4f} | {m / ref:.2f} |")


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--one":
        one(*sys.argv[2:5])
        os._exit(0)
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 3)
    sys.stdout.flush()
    os._exit(0)
