"""Cantilever of bonded spheres against the discrete Euler-Bernoulli solution."""
import pytest

from yade_geogrid.procedures import beam


def test_discrete_solution_tends_to_continuum_beam():
    # The discrete chain approaches P l^3/(3EI) + P l/(GA) as the number of bonds grows:
    # the difference is O(1/n^2) (spring-chain discretisation of the curvature).
    errs = []
    for n in (5, 20, 80):
        s = beam.discrete_cantilever(n, 1e-3, 6.27e10, 6.27e10, 0.5, 1e-3)
        errs.append(abs(s.tip_deflection_m - s.continuum_deflection_m) / s.continuum_deflection_m)
    assert errs[0] > errs[1] > errs[2]
    assert errs[1] / errs[2] == pytest.approx(16, rel=0.1)


def test_cantilever_tip_deflection_matches_discrete_theory():
    r = beam.run_cantilever(n_bonds=10, radius_m=1e-3, tip_deflection_ratio=5e-3)
    print(f"DEM {r.dem_tip_deflection_m:.6e} m, theory {r.theory.tip_deflection_m:.6e} m, "
          f"error {r.relative_error:.2e}, {r.steps} steps")
    # Geometric nonlinearity at 0.5 % deflection is of order (tip rotation)^2 ~ 1e-4, and the
    # equilibrium criterion stops at 1e-7 per 2,000 steps: 1e-3 bounds both with margin.
    assert r.relative_error < 1e-3
