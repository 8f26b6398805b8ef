"""What the two cores of this virtual machine give at a given moment: a compute-bound probe
(eight independent multiply-add chains per task, no memory traffic) timed on 1 thread and on
2, the same work each time, and the memory latency (a chain of dependent loads through a
random cycle over 128 MB) on 1 thread and on 2. On a shared host the speed of the two
virtual CPUs changes from minute to minute (another guest on the sibling hardware thread of
one of them, both placed on one physical core, the host's other guests' memory traffic); the
probe, run next to a timed block of DEM steps, tells the conditions the block ran in.

    probe = Probe()          # compiles omp_kernels.c once (gcc -fopenmp) into a temporary directory
    t1_s, t2_s, lat1_ns, lat2_ns = probe()
    # seconds on 1 thread and on 2 for the same arithmetic (about 50 / 25 ms), and the memory
    # latency (ns per dependent load through 128 MB) on 1 thread and on 2 (about 50 ms each)

The kernels (benchmarks/omp_kernels.c, shared with omp_ceiling.sh) ask for their threads with
OpenMP's num_threads clause, which leaves the calling program's own thread count
(omp_get_max_threads, which YADE's loops use) as it was.
"""
import ctypes
import os
import subprocess
import tempfile

KERNELS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "omp_kernels.c")


class Probe:
    def __init__(self, iters=150000, chase_mb=128, loads=200000):
        for name, v in (("iters", iters), ("chase_mb", chase_mb), ("loads", loads)):
            if v <= 0:
                raise ValueError(f"Probe: {name} = {v!r}, expected a positive number")
        self.iters, self.loads = iters, loads
        self._dir = tempfile.mkdtemp(prefix="omp_probe_")
        lib = os.path.join(self._dir, "omp_kernels.so")
        subprocess.run(["gcc", "-O2", "-fopenmp", "-shared", "-fPIC", "-o", lib, KERNELS], check=True)
        self._lib = ctypes.CDLL(lib)
        self._lib.make_cycle.restype = ctypes.c_void_p
        self._lib.make_cycle.argtypes = [ctypes.c_long, ctypes.c_int]
        self._lib.probe.restype = ctypes.c_double
        self._lib.probe.argtypes = [ctypes.c_long, ctypes.c_void_p, ctypes.c_long, ctypes.c_long,
                                    ctypes.POINTER(ctypes.c_double)]
        self.nodes = chase_mb * 2**20 // 64
        self._next = self._lib.make_cycle(self.nodes, 0)   # on 4 kB pages; lives as long as the process
        if not self._next:
            raise MemoryError(f"Probe: could not allocate the {chase_mb} MB of the latency chase")
        self()   # the first call also starts OpenMP's second thread: not a measurement

    def __call__(self):
        """[compute seconds on 1 thread, on 2; memory latency ns per load on 1 thread, on 2]"""
        t = (ctypes.c_double * 4)()
        self._lib.probe(self.iters, self._next, self.nodes, self.loads, t)
        return list(t)
