"""Grain shapes and the gradation: mass properties of the union of spheres against Monte
Carlo integration, the shape library, the truncated curve and the mass-based size draw."""
import math

import numpy as np
import pytest

from yade_geogrid.geometry import clumps, gradation


def monte_carlo(centres, radii, n, seed):
    """Volume, centroid and inertia tensor of the union by uniform sampling of its box."""
    rng = np.random.default_rng(seed)
    lo = (centres - radii[:, None]).min(axis=0)
    hi = (centres + radii[:, None]).max(axis=0)
    box_volume = np.prod(hi - lo)
    s1, s2, inside_total = np.zeros(3), np.zeros((3, 3)), 0
    for _ in range(n // 200_000):
        p = rng.uniform(lo, hi, size=(200_000, 3))
        inside = clumps.inside_union(p, centres, radii)
        q = p[inside]
        inside_total += inside.sum()
        s1 += q.sum(axis=0)
        s2 += q.T @ q
    frac = inside_total / n
    V = frac * box_volume
    c = s1 / inside_total
    S = (s2 / inside_total - np.outer(c, c)) * V
    return V, c, np.trace(S) * np.eye(3) - S, frac


def test_two_overlapping_spheres_have_the_exact_lens_volume():
    # union of two unit spheres a distance d apart: 2 (4/3 pi) - lens, lens = pi (4 + d)(2 - d)^2 / 12
    d = 1.2
    c = np.array([[0, 0, 0], [d, 0, 0]], float)
    mp = clumps.union_mass_properties(c, np.ones(2))
    exact = 2 * 4 / 3 * math.pi - math.pi * (4 + d) * (2 - d) ** 2 / 12
    assert mp.volume == pytest.approx(exact, rel=1e-4)  # 200 x 200 columns: midpoint error ~ 1e-5
    assert mp.centroid == pytest.approx([d / 2, 0, 0], abs=1e-6)
    # a single sphere: I = 2/5 m r^2 with m = V
    one = clumps.union_mass_properties(np.zeros((1, 3)), np.array([2.0]))
    v = 4 / 3 * math.pi * 8
    assert one.volume == pytest.approx(v, rel=1e-4)
    assert np.diag(one.inertia) == pytest.approx([0.4 * v * 4] * 3, rel=2e-4)


@pytest.mark.parametrize("k", [None, 6])
def test_template_volume_and_inertia_match_monte_carlo(k):
    # N = 2e6 points; the volume's relative standard error is sqrt((1 - f) / (f N)) ~ 7e-4
    # for an inside fraction f ~ 0.5, and that of the inertia terms about twice that:
    # tolerances of 4 standard errors (3e-3 volume, 6e-3 inertia, centroid 3e-3 x size).
    for t in clumps.load_library()[:3]:
        c, r = t.first(k)
        mp = clumps.union_mass_properties(c, r)
        V, cen, inertia, f = monte_carlo(c, r, 2_000_000, seed=5)
        assert mp.volume == pytest.approx(V, rel=3e-3), t.name
        assert np.abs(mp.centroid - cen).max() < 3e-3
        assert np.abs(mp.inertia - inertia).max() < 6e-3 * np.abs(inertia).max(), t.name
        # double counting would overestimate by the overlap volume, much more than that
        naive = (4 / 3 * math.pi * r ** 3).sum()
        assert naive > 1.2 * mp.volume


def test_library_has_nine_normalised_angular_shapes():
    lib = clumps.load_library()
    assert len(lib) == 9
    for t in lib:
        assert 25 <= len(t.radii) <= 50
        c, r = t.first()
        mp = clumps.union_mass_properties(c, r)
        assert np.abs(mp.centroid).max() < 1e-3
        off = mp.inertia - np.diag(np.diag(mp.inertia))
        assert np.abs(off).max() < 1e-3 * np.abs(mp.inertia).max()
        # extents along the template's own axes (the principal frame it was stored in): the
        # intermediate one is 1 up to the 9-decimal storage
        dims = clumps.principal_dimensions(c, r, np.eye(3))
        assert dims[0] >= dims[1] >= dims[2] and dims[1] == pytest.approx(1.0, abs=1e-6)
        d = clumps.describe(c, r)
        assert 0.4 < d.elongation <= 1 and 0.4 < d.flatness <= 1 and 0.6 < d.sphericity < 1


def test_library_is_reproducible_from_its_seed():
    regenerated = clumps.generate_library(seed=2017, n_shapes=2)
    saved = clumps.load_library()[:2]
    for a, b in zip(regenerated, saved):
        assert np.allclose(a.centres, b.centres, atol=1e-8) and np.allclose(a.radii, b.radii, atol=1e-8)


def test_lab_curve_meets_the_brief():
    d10, d30, d60 = gradation.characteristic_sizes()
    assert d60 / d10 == pytest.approx(gradation.CU, rel=1e-12)
    assert d30 ** 2 / (d10 * d60) == pytest.approx(gradation.CC, rel=1e-12)
    lab = gradation.lab_curve()
    assert lab.passing(gradation.D50_MM) == pytest.approx(50, abs=1e-9)
    assert lab.passing(19) == pytest.approx(100) and lab.passing(0.075) == pytest.approx(0)
    t = gradation.truncated_curve()
    assert t.passing(2.5) == pytest.approx(0) and t.passing(19) == pytest.approx(100)
    # renormalised: P_t = (P - P(2.5)) / (100 - P(2.5))
    p25 = lab.passing(2.5)
    assert t.passing(6.7) == pytest.approx((lab.passing(6.7) - p25) / (100 - p25) * 100, rel=1e-12)
    assert t.size_at(t.passing(9.5)) == pytest.approx(9.5, rel=1e-12)


def test_drawn_mass_follows_the_truncated_curve_within_5_percent():
    curve = gradation.truncated_curve()
    rng = np.random.default_rng(1)
    shapes_volume = [0.3, 0.5, 0.8]

    def new_grain(d_mm, rng):
        k = int(rng.integers(3))
        return 2350 * shapes_volume[k] * (d_mm / 1000) ** 3, k

    grains = gradation.draw_grains(curve, 2.0, new_grain, rng)
    sizes = np.array([d for d, _ in grains])
    masses = np.array([2350 * shapes_volume[k] * (d / 1000) ** 3 for d, k in grains])
    assert masses.sum() == pytest.approx(2.0, rel=0.02)
    for sieve, got, target in gradation.sieve_table(sizes, masses, curve):
        assert abs(got - target) <= 5, (sieve, got, target)
