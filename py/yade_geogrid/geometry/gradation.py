"""The subballast gradation: the lab curve, its truncation, and drawing grain sizes so that
the *mass* of a sample follows it. Pure numpy (no YADE).

The brief gives D_max = 19 mm, D_min = 0.075 mm, d50 = 3.3 mm, C_u = D60/D10 = 16.3 and
C_c = D30^2/(D10 D60) = 1.3 (the paper's Fig. 1). Three characteristic sizes (D10, D30,
D60) are fixed by two ratios and d50 only with one more assumption; the one made here is
that the curve is straight on a log-size axis between D30 and D60 (so that d50 lies on the
chord): with it, D60 = 5.03 mm, D30 = 1.42 mm, D10 = 0.309 mm. The curve is the piecewise
log-linear interpolation of percent passing through (0.075, 0), (D10, 10), (D30, 30),
(d50, 50), (D60, 60), (19, 100). Grains below 2.5 mm are omitted as in the paper, and the
curve is renormalised over 2.5-19 mm (the "truncated curve").

A grain's sieve size is taken as its intermediate principal dimension (the smallest square
aperture an ellipsoid-like grain passes lying flat with its long axis in the aperture plane
is of the order of its intermediate dimension).
"""
import math
from dataclasses import dataclass

import numpy as np

D_MAX_MM = 19.0
D_MIN_MM = 0.075
D50_MM = 3.3
CU = 16.3
CC = 1.3
TRUNCATION_MM = 2.5
#: sieve apertures [mm] at which generated and target passing are compared (AS 1152 series,
#: plus the truncation size)
SIEVES_MM = (2.5, 3.35, 4.75, 6.7, 9.5, 13.2, 19.0)


def characteristic_sizes(d50=D50_MM, cu=CU, cc=CC):
    """(D10, D30, D60) [mm] from d50, C_u and C_c, with d50 on the log-linear chord D30-D60:
    ln d50 = ln D30 + (2/3)(ln D60 - ln D30)."""
    # ln D30 = ln D60 - ln(C_u / C_c) / 2, then ln d50 = ln D60 - ln(C_u / C_c) / 6
    ln60 = math.log(d50) + math.log(cu / cc) / 6
    d60 = math.exp(ln60)
    return d60 / cu, math.exp(ln60 - math.log(cu / cc) / 2), d60


@dataclass(frozen=True)
class Gradation:
    """A grading curve: percent passing against size, log-linear between control points,
    renormalised between d_min_mm and d_max_mm (passing 0 at d_min_mm, 100 at d_max_mm)."""
    sizes_mm: tuple
    passing_percent: tuple
    d_min_mm: float
    d_max_mm: float
    size_factor: float = 1.0      # of a parallel (scaled) gradation: its sieves are SIEVES_MM x this

    def _raw(self, d_mm):
        return np.interp(np.log(np.asarray(d_mm, dtype=float)), np.log(self.sizes_mm), self.passing_percent)

    def passing(self, d_mm):
        """Percent passing [%] of the truncated curve at sieve size(s) d_mm."""
        lo, hi = self._raw(self.d_min_mm), self._raw(self.d_max_mm)
        p = (self._raw(np.clip(d_mm, self.d_min_mm, self.d_max_mm)) - lo) / (hi - lo) * 100
        return p

    def size_at(self, percent):
        """Size [mm] at which the truncated curve passes `percent` (inverse of passing)."""
        lo, hi = self._raw(self.d_min_mm), self._raw(self.d_max_mm)
        raw = lo + np.asarray(percent, dtype=float) / 100 * (hi - lo)
        return np.exp(np.interp(raw, self.passing_percent, np.log(self.sizes_mm)))

    def scaled(self, factor, d_max_mm=None):
        """The same curve with every size multiplied by `factor` (a parallel gradation),
        optionally cut at d_max_mm."""
        if not factor > 0:
            raise ValueError(f"factor = {factor!r} is invalid: expected a size factor > 0")
        top = self.d_max_mm * factor if d_max_mm is None else d_max_mm
        return Gradation(tuple(s * factor for s in self.sizes_mm), self.passing_percent, self.d_min_mm * factor, top,
                         self.size_factor * factor)

    def sieves_mm(self):
        """The standard sieves (scaled with a parallel gradation) inside the curve, with its
        end sizes."""
        inner = [s * self.size_factor for s in SIEVES_MM if self.d_min_mm < s * self.size_factor < self.d_max_mm]
        return sorted(set([self.d_min_mm] + inner + [self.d_max_mm]))


def lab_curve():
    """The full lab curve of the brief (0.075-19 mm), before truncation."""
    d10, d30, d60 = characteristic_sizes()
    return Gradation((D_MIN_MM, d10, d30, D50_MM, d60, D_MAX_MM), (0.0, 10.0, 30.0, 50.0, 60.0, 100.0),
                     D_MIN_MM, D_MAX_MM)


def truncated_curve(d_min_mm=TRUNCATION_MM):
    """The lab curve restricted to d_min_mm-19 mm and renormalised (the paper omitted < 2.5 mm)."""
    c = lab_curve()
    return Gradation(c.sizes_mm, c.passing_percent, d_min_mm, c.d_max_mm)


def draw_grains(curve, total_mass_kg, new_grain, rng, classes_per_decade=40):
    """Grains whose total mass follows `curve`: a list of (sieve size [mm], tag), shuffled.

    new_grain(d_mm, rng) -> (mass_kg, tag) makes one grain of sieve size d (e.g. draws its
    shape and returns its mass). The size range is split into narrow classes (equal width on
    a log axis); each class receives the mass the curve assigns to it, filled by grains of
    sizes uniform in log d within the class until the class mass is reached (the last grain
    is kept with probability equal to the fraction of its mass that fits, so that the
    expected mass is exact).
    """
    if not total_mass_kg > 0:
        raise ValueError(f"total_mass_kg = {total_mass_kg!r} is invalid: expected a mass > 0")
    n_cls = max(1, int(math.ceil(classes_per_decade * math.log10(curve.d_max_mm / curve.d_min_mm))))
    edges = np.exp(np.linspace(math.log(curve.d_min_mm), math.log(curve.d_max_mm), n_cls + 1))
    share = np.diff(curve.passing(edges)) / 100
    grains = []
    for lo, hi, s in zip(edges[:-1], edges[1:], share):
        target = s * total_mass_kg
        mass = 0.0
        while True:
            d = math.exp(rng.uniform(math.log(lo), math.log(hi)))
            m, tag = new_grain(d, rng)
            if mass + m > target:
                if rng.uniform() < (target - mass) / m:
                    grains.append((d, tag))
                break
            grains.append((d, tag))
            mass += m
    order = rng.permutation(len(grains))
    return [grains[i] for i in order]


def sieve_table(sizes_mm, masses_kg, curve, sieves_mm=SIEVES_MM):
    """Rows (sieve [mm], generated passing [%], target passing [%]) by mass."""
    sizes_mm, masses_kg = np.asarray(sizes_mm), np.asarray(masses_kg)
    total = masses_kg.sum()
    return [(float(s), float(masses_kg[sizes_mm <= s].sum() / total * 100), float(curve.passing(s)))
            for s in sieves_mm]
