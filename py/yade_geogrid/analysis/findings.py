"""What a campaign's figures show, in sentences made from the numbers alone (numpy, no YADE):
which case ranks first by a figure, whether two cases can be told apart at their replicate
spread, how the unreinforced figures change with the normal stress and with the friction
coefficient, and how thick the zone of high contact forces at the shear plane is.

Two cases are told apart when their means differ by more than twice the standard error of the
difference, 2 sqrt(s1^2/n1 + s2^2/n2) (about a 95 % interval for normal spreads): a rule for
a handful of seeds, stated with every verdict. With one seed in either case the spread is not
known, and the sentence says so instead of a verdict.
"""
import math
import re
from dataclasses import dataclass
from typing import Optional

import numpy as np

# (table key, words, sign, what comes first): sign +1 ranks the largest first. eps_n is compression positive, so
# the case that dilates least is the one of the largest eps_n.
FIGURES = (("mean_stress_ratio_2_10", "mean tau/sigma_n over eps_s = 2-10 %", +1, "highest"),
           ("peak_stress_ratio", "peak tau/sigma_n", +1, "highest"),
           ("normal_strain_at_10pct", "eps_n at eps_s = 10 % (compression positive)", +1, "least dilation"))
PERCENT = {"normal_strain_at_10pct"}
UNIT_WEIGHT = "unit_weight_kN_m3"   # the prepared sample's, kN/m^3 (None when a seed's summary lacks it)


@dataclass(frozen=True)
class Comparison:
    difference: float            # mean of a - mean of b
    half_width: Optional[float]  # 2 standard errors of the difference; None with one seed in a case

    @property
    def told_apart(self) -> Optional[bool]:
        return None if self.half_width is None else abs(self.difference) > self.half_width


def compare(a, b, key):
    """a against b (rows of the report's table: key, key + '_sd', 'seeds')."""
    na, nb = len(a["seeds"]), len(b["seeds"])
    d = a[key] - b[key]
    if na < 2 or nb < 2:
        return Comparison(d, None)
    return Comparison(d, 2.0 * math.sqrt(a[key + "_sd"] ** 2 / na + b[key + "_sd"] ** 2 / nb))


def scale_unit(key):
    """How a figure is shown: strains in per cent, unit weights in kN/m^3, ratios as they are."""
    return (100.0, " %") if key in PERCENT else (1.0, " kN/m^3") if key == UNIT_WEIGHT else (1.0, "")


def value_text(row, key):
    scale, unit = scale_unit(key)
    n = len(row["seeds"])
    short = "" if key != "normal_strain_at_10pct" or row.get("all_reached_10pct", True) else ", a run stopped before 10 %"
    if n < 2:
        return f"{scale * row[key]:.3g}{unit} (1 seed{short})"
    return f"{scale * row[key]:.3g} +- {scale * row[key + '_sd']:.2g}{unit} ({n} seeds{short})"


def comparison_text(c: Comparison, key):
    scale, unit = scale_unit(key)
    if c.told_apart is None:
        return f"they differ by {scale * c.difference:+.3g}{unit}; with one seed the spread is not known, so they cannot be told apart yet"
    verdict = "told apart" if c.told_apart else "cannot be told apart at this spread"
    return f"they differ by {scale * c.difference:+.3g}{unit} against +-{scale * c.half_width:.2g}{unit} (2 standard errors): {verdict}"


def ranking(table, groups, key, sign=+1):
    """The groups ordered by their mean of `key`, the best (largest x sign) first."""
    return sorted(groups, key=lambda g: -sign * table[g][key])


def ranking_sentences(table, groups, title):
    """For each figure of FIGURES: the order of the groups, and whether the first two can be
    told apart."""
    out = []
    if len(groups) < 2:
        return out
    for key, words, sign, best in FIGURES:
        order = ranking(table, groups, key, sign)
        listed = "; ".join(f"{g} {value_text(table[g], key)}" for g in order)
        c = compare(table[order[0]], table[order[1]], key)
        out.append(f"{title}, {words}, {best} first: {listed}. "
                   f"{order[0]} against {order[1]}: {comparison_text(c, key)}.")
    return out


UNREINFORCED = re.compile(r"^none_([0-9.]+)kPa$")
FRICTION = re.compile(r"^none_35kPa_mu([0-9.]+)$")


def by_value(groups, pattern):
    """The groups whose name `pattern` (a regex whose one group is a number) matches, as
    (number, group) pairs in the order of the number: none_6.7kPa before none_20.5kPa."""
    return sorted((float(m.group(1)), g) for g in groups for m in [pattern.match(g)] if m)


def trend_sentences(table, pattern, variable, unit):
    """How the figures change with the variable that `pattern` (a regex whose one group is a
    number) reads from the group names, with whether its lowest and highest values can be
    told apart. variable, unit: how the sentence names it ("sigma_n", " kPa")."""
    groups = by_value(table, pattern)
    if len(groups) < 2:
        return []
    out = []
    for key, words, _, _ in FIGURES[:1] + FIGURES[2:]:
        vals = [table[g][key] for _, g in groups]
        steps = np.sign(np.diff(vals))
        trend = ("falls" if (steps < 0).all() else "rises" if (steps > 0).all() else "does not change monotonically")
        listed = "; ".join(f"{x:g}{unit} {value_text(table[g], key)}" for x, g in groups)
        c = compare(table[groups[-1][1]], table[groups[0][1]], key)
        out.append(f"{words} {trend} as {variable} rises: {listed}. "
                   f"{groups[-1][0]:g} against {groups[0][0]:g}{unit}: {comparison_text(c, key)}.")
    return out


def stress_trend_sentences(table):
    """The unreinforced figures against the normal stress (groups none_<sigma>kPa)."""
    return [f"Unreinforced, {s}" for s in trend_sentences(table, UNREINFORCED, "sigma_n", " kPa")]


def friction_trend_sentences(table):
    """The unreinforced figures at 35 kPa against the grains' friction coefficient (groups
    none_35kPa_mu<mu>)."""
    return [f"Unreinforced at 35 kPa, {s}" for s in trend_sentences(table, FRICTION, "the grains' friction coefficient", "")]


def high_force_zone(profile):
    """The zone of high contact forces of a force profile (records.ForceProfile): the run of
    adjacent slices around the slice of the largest mean force in which the mean force is at
    least halfway from the profile's median to its maximum (a full width at half maximum above
    the median). Returns (z_low_m, z_high_m, max_force_N, median_force_N), or None without a
    slice holding a contact."""
    f = np.asarray(profile.mean_force_N, dtype=float)
    ok = np.isfinite(f)
    if not ok.any():
        return None
    peak = int(np.nanargmax(f))
    median = float(np.nanmedian(f))
    level = 0.5 * (median + f[peak])
    lo = hi = peak
    while lo > 0 and ok[lo - 1] and f[lo - 1] >= level:
        lo -= 1
    while hi < len(f) - 1 and ok[hi + 1] and f[hi + 1] >= level:
        hi += 1
    return float(profile.z_bottom_m[lo]), float(profile.z_top_m[hi]), float(f[peak]), median


def zone_sentences(profiles):
    """One sentence per (group, profile) of the first seed at eps_s = 5 %."""
    out = []
    for g, prof in profiles:
        z = high_force_zone(prof)
        if z is None:
            continue
        lo, hi, fmax, med = z
        slice_mm = 1e3 * float(np.median(prof.z_top_m - prof.z_bottom_m))
        out.append(f"{g} (first seed, eps_s = 5 %): mean contact forces at least halfway from the profile's median "
                   f"({med:.3g} N) to its maximum ({fmax:.3g} N) between z = {1e3 * lo:.0f} and {1e3 * hi:.0f} mm: "
                   f"a zone {1e3 * (hi - lo):.0f} mm thick (slices of {slice_mm:.0f} mm).")
    return out


def density_sentences(table):
    """At 6.7 kPa, each reinforced case's prepared unit weight against the unreinforced one's:
    a grid is installed between guard walls and the layers close onto it, so its samples may
    be packed otherwise, and a difference told apart means that the two cases' figures differ
    by the packing as well as by the grid."""
    ref = "none_6.7kPa"
    if ref not in table or table[ref].get(UNIT_WEIGHT) is None:
        return []
    out = []
    for g in table:
        if not g.endswith("_6.7kPa") or g == ref or table[g].get(UNIT_WEIGHT) is None:
            continue
        c = compare(table[g], table[ref], UNIT_WEIGHT)
        tail = (" Their figures differ by the packing as well as by the grid." if c.told_apart
                else " Whether the packings differ is not known yet." if c.told_apart is None else "")
        out.append(f"Prepared unit weight, {g} {value_text(table[g], UNIT_WEIGHT)} against {ref} "
                   f"{value_text(table[ref], UNIT_WEIGHT)}: {comparison_text(c, UNIT_WEIGHT)}.{tail}")
    return out


def findings(table, profiles=()):
    """The report's findings section as Markdown lines: rankings of the reinforcement study at
    6.7 kPa (the groups ending _6.7kPa, the unreinforced one among them) and its samples'
    unit weights (density_sentences), the unreinforced
    figures against sigma_n and against the friction coefficient, and the high-force zones of
    `profiles` [(group, ForceProfile)]."""
    lines = []
    study = [g for g in table if g.endswith("_6.7kPa")]
    lines += ranking_sentences(table, study, "At 6.7 kPa")
    lines += density_sentences(table)
    lines += stress_trend_sentences(table)
    lines += friction_trend_sentences(table)
    lines += zone_sentences(profiles)
    return [f"- {s}" for s in lines]
