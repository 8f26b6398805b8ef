"""The machine a benchmark ran on, for its report: figures of cost depend on the processor,
and a ratio measured on one machine need not hold on another."""
import os


def cpu_model(cpuinfo="/proc/cpuinfo"):
    """The processor's model name from `cpuinfo` (Linux), or "unknown processor" when the file
    is missing or names none."""
    try:
        with open(cpuinfo) as fh:
            for line in fh:
                key, _, value = line.partition(":")
                if key.strip() == "model name" and value.strip():
                    return value.strip()
    except OSError:
        pass
    return "unknown processor"


def describe(cpuinfo="/proc/cpuinfo"):
    """One line for a report: processor model and the cores this process may use."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        cores = os.cpu_count()
    return f"{cpu_model(cpuinfo)}, {cores} cores"
