#!/usr/bin/env bash
# What 2 OpenMP threads can give on this machine at best, without YADE: the speed-up of a
# compute-bound loop (arithmetic on registers, no memory traffic; one dependency chain, and
# eight independent ones, which the two hardware threads of one core could not both run at
# full speed) and of a memory-bound one
# (STREAM's triad a = b + s c over arrays of 3 x 160 MB, far beyond the caches), each the
# best of 5 timings at 1 and at N threads. A DEM step lies between the two: if the triad
# scales worse than the arithmetic, memory bandwidth caps any engine that streams through
# its bodies and interactions. Last, a latency-bound loop: dependent loads through a random
# cycle over 256 MB (one 64-byte line per node), 1 and 4 independent chains per thread, as a
# loop over scattered interaction, body and state objects does; if it scales worse than the
# triad, memory latency (not bandwidth) is what two threads share. The chase runs on 4 kB
# pages and on 2 MB transparent huge pages, to show what the page walks cost.
# Usage: benchmarks/omp_ceiling.sh [threads]   (default 2)
set -euo pipefail
n=${1:-2}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cat > "$dir/ceiling.c" <<'C'
#include "omp_kernels.c"
#include <stdio.h>

/* best of 5: nanoseconds per load and speed-up of `threads` threads (each with its own
   chains, so the work grows with the threads) over one */
static void latency(int threads, int chains, int huge)
{
	const long nodes = 4L * 1024 * 1024, loads = 4L * 1000 * 1000; /* 256 MB */
	long*      next  = make_cycle(nodes, huge);
	double     t1 = 1e30, tn = 1e30;
	long       sink = 0;
	if (!next) { fprintf(stderr, "omp_ceiling: out of memory for the chase\n"); exit(1); }
	for (int r = 0; r < 5; ++r) {
		double a = chase(next, nodes, 1, chains, loads, &sink), b = chase(next, nodes, threads, chains, loads, &sink);
		if (a < t1) t1 = a;
		if (b < tn) tn = b;
	}
	printf("latency-bound chase, %d chain(s) per thread, %s pages: %.1f ns per load at 1 thread, %.1f at %d: speed-up %.2f\n",
	       chains, huge ? "2 MB" : "4 kB", t1 / (loads * chains) * 1e9, tn / (loads * chains) * 1e9, threads, threads * t1 / tn);
	if (sink == -1) printf("%ld\n", sink);
	free(next);
}

static double best(int which, int threads, double* a, double* b, double* c, long n)
{
	double t_best = 1e30, sink = 0;
	for (int r = 0; r < 5; ++r) {
		double t0 = omp_get_wtime();
		if (which == 0) sink += compute_chain(2000000, threads);
		else if (which == 2) sink += compute_wide(500000, threads);
		else triad(a, b, c, n, threads);
		double t = omp_get_wtime() - t0;
		if (t < t_best) t_best = t;
	}
	if (sink == 42) printf("%g\n", sink); /* keep the arithmetic */
	return t_best;
}

int main(int argc, char** argv)
{
	int  threads = argc > 1 ? atoi(argv[1]) : 2;
	long n       = 20L * 1000 * 1000; /* 160 MB per array */
	double *a = malloc(n * sizeof(double)), *b = malloc(n * sizeof(double)), *c = malloc(n * sizeof(double));
#pragma omp parallel for schedule(static)
	for (long i = 0; i < n; ++i) { a[i] = 0; b[i] = 1; c[i] = 2; } /* first touch */
	double c1 = best(0, 1, a, b, c, n), cn = best(0, threads, a, b, c, n);
	double w1 = best(2, 1, a, b, c, n), wn = best(2, threads, a, b, c, n);
	double m1 = best(1, 1, a, b, c, n), mn = best(1, threads, a, b, c, n);
	double bytes = 3.0 * n * sizeof(double);
	printf("compute-bound loop: %.3f s at 1 thread, %.3f s at %d: speed-up %.2f\n", c1, cn, threads, c1 / cn);
	printf("compute-bound, 8 chains: %.3f s at 1 thread, %.3f s at %d: speed-up %.2f\n", w1, wn, threads, w1 / wn);
	printf("memory-bound triad: %.1f GB/s at 1 thread, %.1f GB/s at %d: speed-up %.2f\n", bytes / m1 / 1e9,
	       bytes / mn / 1e9, threads, m1 / mn);
	free(a); free(b); free(c);
	for (int huge = 0; huge < 2; ++huge) {
		latency(threads, 1, huge);
		latency(threads, 4, huge);
	}
	return 0;
}
C
gcc -O2 -fopenmp -I"$(dirname "${BASH_SOURCE[0]}")" -o "$dir/ceiling" "$dir/ceiling.c"
"$dir/ceiling" "$n"
