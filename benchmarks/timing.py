"""Wall-clock time of a block of simulation steps, for the benchmarks.

`O.run(n, True)` runs the steps in YADE's simulation thread and waits for them by polling
every 40 ms (`wait()` in YADE 2025.2.0's py/wrapper/yadeWrapper.cpp): a block timed around
it is rounded up to the next poll, an error of up to 40 ms, 3-4 % of a block of 300 steps of
the quick scene, and blocks of different stacks then differ by whole polls (the same block
times, to the microsecond, for different stacks). `timed_steps` steps the scene in the
calling thread instead (`O.step()`, which runs the same step synchronously) and times it
with the monotonic clock.
"""
import time

from yade import O


def timed_steps(n):
    """Run `n` steps of the scene in this thread; returns their wall-clock time [s]."""
    step = O.step
    t0 = time.perf_counter()
    for _ in range(n):
        step()
    return time.perf_counter() - t0
