"""Bonded-sphere cantilever under an end load: DEM tip deflection against beam theory.

Run:  scripts/yade -n -x examples/bonded_beam.py
A chain of 11 geogrid spheres (radius 1 mm, Table 2 bond parameters) joined by 10 parallel
bonds, clamped at one end, loaded at the other so that the deflection is 0.5 % of the length.
"""
from yade_geogrid.procedures import beam


def show(step, w):
    print(f"  step {step:7d}  tip deflection {w * 1e6:.5f} um", flush=True)


r = beam.run_cantilever(n_bonds=10, radius_m=1e-3, progress=show)
print(f"DEM tip deflection:              {r.dem_tip_deflection_m * 1e6:.5f} um")
print(f"discrete Euler-Bernoulli theory: {r.theory.tip_deflection_m * 1e6:.5f} um")
print(f"continuum beam (EB + shear):     {r.theory.continuum_deflection_m * 1e6:.5f} um")
print(f"relative difference DEM/discrete: {r.relative_error:.2e}  ({r.steps} steps, {r.seconds:.1f} s)")
