"""What the two cores of this virtual machine give at a given moment: a compute-bound probe
(eight independent multiply-add chains per task, no memory traffic) timed on 1 thread and on
2, the same work each time, and the memory latency (a chain of dependent loads through a
random cycle over 128 MB) on 1 thread and on 2. On a shared host the speed of our two virtual CPUs changes from
minute to minute (another guest on the sibling hardware thread of one of them, or both placed
on one physical core, or memory traffic of the host's other guests); the probe, run next to a timed block of DEM steps, says which of these
conditions the block ran in.

    probe = Probe()          # compiles the C kernels once (gcc -fopenmp) into a temporary directory
    t1_s, t2_s, lat1_ns, lat2_ns = probe()
    # seconds on 1 thread and on 2 for the same arithmetic (about 50 / 25 ms), and the memory
    # latency (ns per dependent load through 128 MB) on 1 thread and on 2 (about 50 ms each)

The kernel asks for its threads with OpenMP's num_threads clause, which leaves the calling
program's own thread count (omp_get_max_threads, which YADE's loops use) as it was.
"""
import ctypes
import os
import subprocess
import tempfile

KERNEL = r"""
#include <omp.h>
#include <stdlib.h>
static double chains(long iters, int threads)
{
	double sum = 0;
#pragma omp parallel for num_threads(threads) reduction(+ : sum) schedule(static)
	for (long t = 0; t < 64; ++t) {
		double x[8], y[8];
		for (int j = 0; j < 8; ++j) { x[j] = 1.0 + 1e-9 * (t + j); y[j] = 0; }
		for (long k = 0; k < iters; ++k)
			for (int j = 0; j < 8; ++j) { x[j] = x[j] * 1.0000001 + 1e-9; y[j] += x[j]; }
		for (int j = 0; j < 8; ++j) sum += y[j];
	}
	return sum;
}
/* seconds for the same work on 1 thread (t[0]) and on 2 (t[1]); returns the sum so that the
   arithmetic is kept */
double probe(long iters, double* t)
{
	double s = 0;
	for (int k = 0; k < 2; ++k) {
		double t0 = omp_get_wtime();
		s += chains(iters, k + 1);
		t[k] = omp_get_wtime() - t0;
	}
	return s;
}
/* a random single cycle (Sattolo's shuffle) over `nodes` nodes one cache line (8 longs) apart */
long* make_cycle(long nodes)
{
	long* next = malloc(8 * nodes * sizeof(long));
	long* perm = malloc(nodes * sizeof(long));
	if (!next || !perm) return 0;
	for (long i = 0; i < nodes; ++i) perm[i] = i;
	unsigned long long s = 88172645463325252ULL;
	for (long i = nodes - 1; i > 0; --i) {
		s ^= s << 13; s ^= s >> 7; s ^= s << 17;
		long j = (long)(s % (unsigned long long)i), t = perm[i];
		perm[i] = perm[j]; perm[j] = t;
	}
	for (long i = 0; i < nodes; ++i) next[8 * perm[i]] = perm[(i + 1) % nodes];
	free(perm);
	return next;
}
/* memory latency: `loads` dependent loads through a random cycle `next` (one node per cache
   line, 8 longs apart), on 1 thread then on 2 each with a chain of its own; nanoseconds per
   load into t[0], t[1] */
long chase(const long* next, long nodes, long loads, double* t)
{
	long sink = 0;
	for (int k = 0; k < 2; ++k) {
		double t0 = omp_get_wtime();
#pragma omp parallel num_threads(k + 1) reduction(+ : sink)
		{
			long p = (omp_get_thread_num() * (nodes / 2)) % nodes;
			for (long i = 0; i < loads; ++i) p = next[8 * p];
			sink += p;
		}
		t[k] = (omp_get_wtime() - t0) / loads * 1e9;
	}
	return sink;
}
"""


class Probe:
    def __init__(self, iters=150000, chase_mb=128, loads=200000):
        for name, v in (("iters", iters), ("chase_mb", chase_mb), ("loads", loads)):
            if v <= 0:
                raise ValueError(f"Probe: {name} = {v!r}, expected a positive number")
        self.iters, self.loads = iters, loads
        self._dir = tempfile.mkdtemp(prefix="omp_probe_")
        src, lib = os.path.join(self._dir, "probe.c"), os.path.join(self._dir, "probe.so")
        with open(src, "w") as fh:
            fh.write(KERNEL)
        subprocess.run(["gcc", "-O2", "-fopenmp", "-shared", "-fPIC", "-o", lib, src], check=True)
        self._lib = ctypes.CDLL(lib)
        self._lib.probe.restype = ctypes.c_double
        self._lib.probe.argtypes = [ctypes.c_long, ctypes.POINTER(ctypes.c_double)]
        self._lib.chase.restype = ctypes.c_long
        self._lib.chase.argtypes = [ctypes.c_void_p, ctypes.c_long, ctypes.c_long, ctypes.POINTER(ctypes.c_double)]
        self._lib.make_cycle.restype = ctypes.c_void_p
        self._lib.make_cycle.argtypes = [ctypes.c_long]
        self.nodes = chase_mb * 2**20 // 64
        self._next = self._lib.make_cycle(self.nodes)   # lives as long as the process
        if not self._next:
            raise MemoryError(f"Probe: could not allocate the {chase_mb} MB of the latency chase")
        self()   # the first call also starts OpenMP's second thread: not a measurement

    def __call__(self):
        """[compute seconds on 1 thread, on 2; memory latency ns per load on 1 thread, on 2]"""
        t, m = (ctypes.c_double * 2)(), (ctypes.c_double * 2)()
        self._lib.probe(self.iters, t)
        self._lib.chase(self._next, self.nodes, self.loads, m)
        return [t[0], t[1], m[0], m[1]]
