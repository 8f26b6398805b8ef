"""The machine line of the benchmarks' reports."""
import os

from yade_geogrid.analysis import machine


def test_cpu_model_reads_model_name(tmp_path):
    f = tmp_path / "cpuinfo"
    f.write_text("processor\t: 0\nvendor_id\t: X\nmodel name\t: Example CPU 9000 @ 3.00GHz\nflags\t\t: fpu\n"
                 "processor\t: 1\nmodel name\t: Example CPU 9000 @ 3.00GHz\n")
    assert machine.cpu_model(str(f)) == "Example CPU 9000 @ 3.00GHz"


def test_cpu_model_without_a_name_says_unknown(tmp_path):
    f = tmp_path / "cpuinfo"
    f.write_text("processor\t: 0\nmodel name\t:\n")
    assert machine.cpu_model(str(f)) == "unknown processor"
    assert machine.cpu_model(str(tmp_path / "missing")) == "unknown processor"


def test_describe_counts_the_usable_cores(tmp_path):
    f = tmp_path / "cpuinfo"
    f.write_text("model name\t: Example CPU\n")
    assert machine.describe(str(f)) == f"Example CPU, {len(os.sched_getaffinity(0))} cores"
