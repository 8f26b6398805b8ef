"""The cost estimate of a full sample from a measured sub-volume, on the small test preset."""
import dataclasses

import numpy as np
import pytest

from yade_geogrid.geometry import packing
from yade_geogrid.procedures import shearbox as sb, shearing
from yade_geogrid.runs import estimate

from test_subballast import SMALL

# the growth in test_subballast's 60 mm box; the sub-volume here is a 30 mm cube of grains
# cut at 6 mm (the SMALL curve runs from 5 mm), built at 1 x and 2 x that size
PRESET = dataclasses.replace(SMALL, growth_steps=2000)


@pytest.fixture(scope="module")
def reports():
    return {s: estimate.paper_cost(PRESET, seed=4, sub_box_m=0.03, timed_steps=20, similar_scale=s) for s in (1.0, 2.0)}


def test_full_box_counts_are_those_of_the_generator(reports):
    full = sb.BoxGeometry()
    shapes = packing.grain_shapes(PRESET.spheres_per_clump)
    grains = packing.draw_sample(PRESET, full.length_m * full.width_m * full.height_m, shapes, np.random.default_rng(4))
    for r in reports.values():
        assert r["n_clumps"] == len(grains) and r["n_spheres"] == PRESET.spheres_per_clump * len(grains)
        big = [g for g in grains if g.size_m > 6e-3]
        assert r["full_clump_share_above_cut"] == pytest.approx(len(big) / len(grains))


def test_extrapolation_is_linear_in_the_number_of_spheres(reports):
    for r in reports.values():
        sub = r["sub_volume"]
        assert sub["n_contacts"] >= sub["n_clumps"]          # a packing, as the estimate checks
        assert r["estimated_seconds_per_step"] == pytest.approx(sub["seconds_per_step"] * r["n_spheres"] / sub["n_spheres"])
        assert r["estimated_memory_GB"] == pytest.approx(r["memory_bytes_per_sphere"] * r["n_spheres"] / 1e9)
        assert r["steps_for_30mm"] == pytest.approx(0.03 / (r["quasi_static_shear_velocity_m_s"] * r["timestep_s"]))


def test_similar_sub_volume_has_the_same_grains_and_a_longer_time_step(reports):
    one, two = reports[1.0]["sub_volume"], reports[2.0]["sub_volume"]
    # the same draw, every length doubled: the same grains (to the last one, whose mass
    # decides whether it fits in the volume)
    assert abs(two["n_clumps"] - one["n_clumps"]) <= 1
    # dt ~ sqrt(m / k) ~ d^1.5 at a fixed contact stiffness: the measured soft time steps
    # differ by 2^1.5 = 2.83 up to the difference of the two packings' stiffest contacts
    # (the time stepper takes the minimum over bodies of their own contacts' stiffness; the
    # two packings are grown under the same gravity, which does not scale, so their contacts
    # differ): within 30 %
    ratio = reports[2.0]["timestep_measured_soft_s"] / reports[1.0]["timestep_measured_soft_s"]
    assert ratio == pytest.approx(2 ** 1.5, rel=0.3)
    assert reports[2.0]["timestep_s"] == pytest.approx(reports[1.0]["timestep_s"], rel=0.3)


def test_bad_sub_volumes_are_refused():
    with pytest.raises(ValueError, match="0.02"):
        estimate.paper_cost(PRESET, sub_box_m=0.02)      # a fifth of it, 4 mm, is below d_min 5 mm
    with pytest.raises(ValueError, match="similar_scale = 0.5"):
        estimate.paper_cost(PRESET, similar_scale=0.5)
    with pytest.raises(ValueError, match="normal_stress_Pa = -6700.0"):
        estimate.paper_cost(PRESET, normal_stress_Pa=-6700.0)
    with pytest.raises(ValueError, match="shear_velocity_m_s = 0"):
        estimate.paper_cost(PRESET, shear_velocity_m_s=0)


def test_the_velocity_is_the_presets_inertial_number_at_a_shear_cases_normal_stress(reports):
    v = shearing.quasi_static_velocity(PRESET.params.density_kg_m3, 6.7e3, PRESET.shear_inertial_number)
    for r in reports.values():
        assert r["quasi_static_shear_velocity_m_s"] == pytest.approx(v, rel=1e-12)
