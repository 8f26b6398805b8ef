"""Medians of the paired rounds that ab.sh printed: python3 summarize.py FILE A/B [A/B ...]
(e.g. quick_none_s1.txt package/yade newton/yade package/newton): per thread count, the ratio
of seconds per step (and of the integrator's and, where printed, the interaction loop's
milliseconds per step) of stack A to stack B in each round, their median, and each stack's
median."""
import sys
from statistics import median

path, pairs = sys.argv[1], [p.split("/") for p in sys.argv[2:]]
d = {}
for line in open(path):
    if line.strip():
        f = line.split()
        t, r, st, s, nw = f[:5]
        d.setdefault(t, {}).setdefault(r, {})[st] = (float(s), float(nw), float(f[7]) if len(f) > 7 else None)
for t, rounds in sorted(d.items()):
    for a, b in pairs:
        step = [rs[a][0] / rs[b][0] for rs in rounds.values()]
        nw = [rs[a][1] / rs[b][1] for rs in rounds.values()]
        loop = [rs[a][2] / rs[b][2] for rs in rounds.values() if rs[a][2] and rs[b][2]]
        print(f"{t} thread(s) {a}/{b}: step {', '.join('%.3f' % x for x in step)} (median {median(step):.3f}); "
              f"integrator {', '.join('%.3f' % x for x in nw)} (median {median(nw):.3f})"
              + (f"; loop {', '.join('%.3f' % x for x in loop)} (median {median(loop):.3f})" if loop else ""))
    for st in sorted({k for rs in rounds.values() for k in rs}):
        loops = [rs[st][2] for rs in rounds.values() if rs[st][2] is not None]
        print(f"{t} thread(s) {st}: {median(rs[st][0] for rs in rounds.values()):.5f} s/step, "
              f"integrator {median(rs[st][1] for rs in rounds.values()):.3f} ms/step"
              + (f", loop {median(loops):.3f} ms/step" if loops else "") + " (medians)")
