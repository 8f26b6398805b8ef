/* The kernels of benchmarks/omp_ceiling.sh (what 2 OpenMP threads give on this machine
   without YADE) and of benchmarks/omp_probe.py (the machine's state beside timed blocks of
   DEM steps). Every parallel region asks for its threads with OpenMP's num_threads clause,
   which leaves the calling program's own thread count (omp_get_max_threads) as it was. */
#include <omp.h>
#include <stdlib.h>
#include <sys/mman.h>

/* 64 tasks, each one dependency chain of multiply-adds on registers (no memory traffic):
   bound by the latency of one chain */
double compute_chain(long iters, int threads)
{
	double sum = 0;
#pragma omp parallel for num_threads(threads) reduction(+ : sum) schedule(static)
	for (long t = 0; t < 64; ++t) {
		double x = 1.0 + 1e-9 * t, y = 0;
		for (long k = 0; k < iters; ++k) { x = x * 1.0000001 + 1e-9; y += x; }
		sum += y;
	}
	return sum;
}

/* 64 tasks, each eight independent chains: bound by the core's arithmetic units, not by the
   latency of one chain, so two threads on the two hardware threads of one core would not
   gain 2 */
double compute_wide(long iters, int threads)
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

/* STREAM's triad a = b + s c */
void triad(double* a, const double* b, const double* c, long n, int threads)
{
#pragma omp parallel for num_threads(threads) schedule(static)
	for (long i = 0; i < n; ++i) a[i] = b[i] + 3.0 * c[i];
}

/* A random single cycle (Sattolo's shuffle) over `nodes` nodes one cache line apart: node i's
   successor is next[8 i]. huge: 1 asks for transparent huge pages (2 MB) for the array, 0
   refuses them (the kernel here gives them on request, madvise). NULL if out of memory. */
long* make_cycle(long nodes, int huge)
{
	const size_t bytes = (size_t)nodes * 8 * sizeof(long);
	long*        next  = aligned_alloc(2L << 20, (bytes + (2L << 20) - 1) / (2L << 20) * (2L << 20));
	long*        perm  = malloc(nodes * sizeof(long));
	if (!next || !perm) {
		free(next);
		free(perm);
		return 0;
	}
	madvise(next, bytes, huge ? MADV_HUGEPAGE : MADV_NOHUGEPAGE);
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

/* Each of `threads` threads walks `chains` (1 to 4) independent chains of `loads` dependent
   loads each, from starting nodes spread over the cycle; returns the seconds. */
double chase(const long* next, long nodes, int threads, int chains, long loads, long* sink)
{
	long   s  = 0;
	double t0 = omp_get_wtime();
#pragma omp parallel num_threads(threads) reduction(+ : s)
	{
		long p[4];
		int  tid = omp_get_thread_num();
		for (int j = 0; j < chains; ++j) p[j] = ((long)(tid * chains + j) * (nodes / 16)) % nodes;
		for (long k = 0; k < loads; ++k)
			for (int j = 0; j < chains; ++j) p[j] = next[8 * p[j]];
		for (int j = 0; j < chains; ++j) s += p[j];
	}
	*sink += s;
	return omp_get_wtime() - t0;
}

/* The probe: seconds of compute_wide(iters) on 1 thread (t[0]) and on 2 (t[1]); then the
   memory latency, ns per load of one chain per thread, on 1 thread (t[2]) and on 2 (t[3]). */
double probe(long iters, const long* next, long nodes, long loads, double* t)
{
	double s    = 0;
	long   sink = 0;
	for (int k = 0; k < 2; ++k) {
		double t0 = omp_get_wtime();
		s += compute_wide(iters, k + 1);
		t[k] = omp_get_wtime() - t0;
	}
	for (int k = 0; k < 2; ++k) t[2 + k] = chase(next, nodes, k + 1, 1, loads, &sink) / loads * 1e9;
	return s + sink;
}
