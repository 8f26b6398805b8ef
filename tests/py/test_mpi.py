"""The servo under YADE's MPI (yade.mpy) against the same scene run serially: grains falling
under a plate that NormalStressServo (parallelMode) drives, on 2 and 3 ranks (1 and 2
subdomains), with the YADE of `scripts/bootstrap --mpi` (skipped without it).

The probe is benchmarks/mpi_probe.py's servo case: after 1,500 steps the plate presses on the
first grains, so its measured stress and the floor's force are sums over the workers' contacts.
"""
import json
import os
import shutil
import subprocess

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
MPI_ENV = os.path.join(ROOT, "build-mpi", "yade.env")
PROBE = os.path.join(ROOT, "benchmarks", "mpi_probe.py")
STEPS = 1500

pytestmark = pytest.mark.skipif(not os.path.exists(MPI_ENV) or shutil.which("mpiexec") is None,
                                reason="needs the MPI build of `scripts/bootstrap --mpi` and mpiexec")


def yade_exe():
    env = {}
    with open(MPI_ENV) as fh:
        for line in fh:
            k, _, v = line.strip().partition("=")
            env[k] = v
    return os.path.join(env["YADE_PREFIX"], "bin", f"yade-{env['YADE_VERSION']}")


def result(cmd):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "OMP_NUM_THREADS")}
    env["OMP_NUM_THREADS"] = "1"
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=400, env=env, cwd=ROOT)
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith("RESULT ")]
    assert p.returncode == 0 and lines, p.stdout[-2000:] + p.stderr[-2000:]
    return json.loads(lines[-1][len("RESULT "):])


@pytest.mark.parametrize("ranks", [2, 3])
def test_servo_on_ranks_equals_the_serial_run(ranks):
    exe = yade_exe()
    serial = result([exe, "-n", "-x", PROBE, "servo", str(STEPS), str(ranks - 1)])
    parallel = result(["mpiexec", "--allow-run-as-root", "--oversubscribe", "-n", str(ranks), exe, "-n", "-x", PROBE,
                       "servo", str(STEPS)])
    assert parallel["ranks"] == ranks and parallel["iter"] == serial["iter"] == STEPS
    assert parallel["grains"] == serial["bodies"] - 2          # the floor and the plate are the master's
    assert parallel["real"] == serial["real"] > 0
    # the plate has met the grains: its stress is a sum over the workers' contacts with it
    assert serial["stress"] > 1e3 and serial["stiffness"] > 0
    # to round-off: the ranks sum the same forces in another order (1e-16 relative was seen);
    # a worker's contribution left out would change the stress by a large fraction
    for k in ("plate_z", "stress", "stiffness", "floor_fz", "mean_z"):
        assert parallel[k] == pytest.approx(serial[k], rel=1e-9, abs=1e-12), k


@pytest.mark.parametrize("ranks", [2, 3])
def test_recorders_on_ranks_equal_the_serial_run(ranks):
    """The fabric and polar recorders in parallelMode: each contact counted once over the
    ranks (the slabs' grains touch across every boundary), the ranks' contacts gathered, the
    master alone writing the rows, which are the serial run's to round-off."""
    steps = 400
    exe = yade_exe()
    serial = result([exe, "-n", "-x", PROBE, "recorders", str(steps), str(ranks - 1)])
    parallel = result(["mpiexec", "--allow-run-as-root", "--oversubscribe", "-n", str(ranks), exe, "-n", "-x", PROBE,
                       "recorders", str(steps)])
    assert parallel["ranks"] == ranks and parallel["iter"] == serial["iter"] == steps
    # the lattice's neighbours touch from the start (about 540 contacts at the last call, step 300),
    # across the boundaries between the slabs too
    assert serial["fabric_contacts"] > 100
    assert parallel["fabric_contacts"] == serial["fabric_contacts"] == serial["polar_contacts"] == parallel["polar_contacts"]
    assert parallel["polar_counts"] == serial["polar_counts"]
    # figures of the same contacts summed in another order: round-off (a rank's share left out or
    # counted twice changes the count above, and the fabric by far more than this)
    for i in range(3):
        assert parallel["fabric"][i] == pytest.approx(serial["fabric"][i], rel=1e-9, abs=1e-12)
    for k in ("anisotropy", "principal_direction", "force_anisotropy"):
        assert parallel[k] == pytest.approx(serial[k], rel=1e-9, abs=1e-9), k
    assert parallel["mean_normal_force"] == pytest.approx(serial["mean_normal_force"], rel=1e-9, abs=1e-12)
    # the files: the master's rows, once each (every steps / 4 from step steps / 4: three calls in
    # `steps` steps), as the serial run's
    for name, per_call in (("fabric.csv", 1), ("polar.csv", 36)):
        s, p = serial["rows"][name], parallel["rows"][name]
        assert len(p) == len(s) == 3 * per_call, name
        for a, b in zip(s, p):
            assert [float(x) for x in b] == pytest.approx([float(x) for x in a], rel=1e-9, abs=1e-12, nan_ok=True), name
