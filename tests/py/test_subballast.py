"""Clumps of the subballast library in YADE: exact mass properties, rigid free motion, and
sample generation (sieve curve, unit weight, reproducibility) on a small box."""
import dataclasses
import os

import numpy as np
import pytest
from yade import O, utils

from yade_geogrid.geometry import clumps, gradation, packing
from yade_geogrid.scene import materials
from yade_geogrid.procedures import preparation, shearbox as sb, stages, subballast as sbl
from yade_geogrid.runs.sample import make_sample


def one_clump(shape=2, k=None, size=0.02, seed=3, centre=(0.1, 0.2, 0.3)):
    shapes = packing.grain_shapes(k)
    mat = O.materials.append(materials.make_material(materials.SUBBALLAST))
    rng = np.random.default_rng(seed)
    rot = packing._random_rotation(rng)
    g = packing.Grain(shape, size)
    cids, members = sbl.create_clumps([g], shapes, [(np.array(centre), rot)], 1.0, O.materials[mat], materials.SUBBALLAST)
    return cids[0], members[0], shapes[shape], rot


def members_geometry(ids):
    c = np.array([tuple(O.bodies[i].state.pos) for i in ids])
    r = np.array([O.bodies[i].shape.radius for i in ids])
    return c, r


def as_np(m):
    return np.array([[m[i, j] for j in range(3)] for i in range(3)])


@pytest.mark.parametrize("k", [None, 6])
def test_clump_mass_centre_and_inertia_are_those_of_the_union(k):
    cid, ids, shape, rot = one_clump(k=k)
    b = O.bodies[cid]
    rho = materials.SUBBALLAST.density_kg_m3
    c, r = members_geometry(ids)
    mp = clumps.union_mass_properties(c, r)  # integrated afresh in the global frame
    # different column grids (rotated shape): both within ~1e-4 of the exact union
    assert b.state.mass == pytest.approx(rho * mp.volume, rel=1e-3)
    assert np.abs(np.array(tuple(b.state.pos)) - mp.centroid).max() < 1e-4 * 0.02
    R = as_np(b.state.ori.toRotationMatrix())
    inertia_global = R @ np.diag(tuple(b.state.inertia)) @ R.T
    assert np.abs(inertia_global - rho * mp.inertia).max() < 2e-3 * np.abs(rho * mp.inertia).max()
    # YADE's own sum over members double counts the overlaps
    assert sum(O.bodies[i].state.mass for i in ids) > 1.2 * b.state.mass


def test_clump_resultant_is_the_members_forces_plus_the_weight():
    # forces put on two members by hand (no contact, no engine resets them between the calls):
    # the resultant is their sum plus m g, to round-off
    from yade import Vector3
    cid, ids, _, _ = one_clump()
    m = O.bodies[cid].state.mass
    g = (0, 0, -materials.G)
    assert tuple(sbl.clump_resultants([cid], g)[0]) == pytest.approx((0, 0, -m * materials.G), rel=1e-12)
    O.forces.addF(ids[0], Vector3(1.0, -2.0, 0.5))
    O.forces.addF(ids[-1], Vector3(0.25, 0.0, -1.5))
    got = sbl.clump_resultants([cid], g)[0]
    assert tuple(got) == pytest.approx((1.25, -2.0, -1.0 - m * materials.G), rel=1e-12)
    # the unbalanced ratio over no contact at all is infinite, not a division by zero
    assert sbl.unbalanced_force_ratio([cid], g) == float("inf")


def test_free_clump_keeps_its_shape_energy_and_angular_momentum():
    cid, ids, _, _ = one_clump()
    b = O.bodies[cid]
    from yade.wrapper import ForceResetter, NewtonIntegrator
    O.engines = [ForceResetter(), NewtonIntegrator(damping=0, gravity=(0, 0, 0))]
    O.dt = 1e-6
    b.state.angVel = (30, -50, 80)
    b.state.vel = (0.1, 0, 0)
    c0, _ = members_geometry(ids)
    d0 = np.linalg.norm(c0[:, None] - c0[None], axis=2)

    def energy_and_momentum():
        R = as_np(b.state.ori.toRotationMatrix())
        I = R @ np.diag(tuple(b.state.inertia)) @ R.T
        w = np.array(tuple(b.state.angVel))
        return 0.5 * w @ I @ w, I @ w

    e0, l0 = energy_and_momentum()
    O.run(2000, True)
    e1, l1 = energy_and_momentum()
    c1, _ = members_geometry(ids)
    assert np.abs(np.linalg.norm(c1[:, None] - c1[None], axis=2) - d0).max() < 1e-12
    # YADE's aspherical integrator is second order: per step a relative error of order
    # (|w| dt)^2 = 1e-8 (|w| ~ 100 rad/s, dt = 1e-6 s), at most 2e-5 over 2000 steps if it
    # accumulates without cancelling
    assert e1 == pytest.approx(e0, rel=2e-5)
    assert np.linalg.norm(l1 - l0) < 2e-5 * np.linalg.norm(l0)
    assert b.state.pos[0] == pytest.approx(0.1 + 0.1 * O.time, rel=1e-9)


# A small sample for CI: a 60 mm cube with grains of 5-16 mm (the truncated curve x2, cut at
# 16 mm), 4 spheres per clump, started at half size.
SMALL_BOX = sb.BoxGeometry(length_m=0.06, width_m=0.06, height_m=0.06, headroom_m=0.03)
SMALL = dataclasses.replace(sbl.preset("quick"), name="small", curve=gradation.truncated_curve().scaled(2.0, d_max_mm=16.0),
                            spheres_per_clump=4, fill_solid_fraction=0.6, start_scale=0.5, growth_steps=2000,
                            compaction_max_steps=1000,
                            relax_max_steps=30000)


@pytest.fixture(scope="module")
def small_sample(tmp_path_factory):
    out = tmp_path_factory.mktemp("sample")
    summary = make_sample(SMALL, 3, str(out), geometry=SMALL_BOX, progress=False)
    return out, summary


def test_small_sample_summary_and_files(small_sample):
    out, s = small_sample
    for f in ("sample.yade.gz", "sample.json", "summary.json", "sieve.csv", "gradation.png"):
        assert (out / f).stat().st_size > 0
    assert s["n_clumps"] > 100 and s["n_spheres"] == 4 * s["n_clumps"]
    assert 0 < s["porosity"] < 1 and s["unit_weight_kN_per_m3"] > 0
    assert s["unbalanced_force"] < SMALL.relax_unbalanced


def test_small_sample_follows_the_curve_within_5_percent(small_sample):
    out, s = small_sample
    box, sample = sbl.load_sample(str(out))
    rows = sbl.sieve_rows(sample, SMALL.curve)
    assert rows == [tuple(r) for r in s["sieve_mm_generated_target_percent"]]
    for sieve, got, target in rows:
        assert abs(got - target) <= 5, (sieve, got, target)
    # the recorded sieve sizes are the clumps' intermediate dimensions, measured afresh
    measured = sbl.sieve_sizes_from_scene(sample.clump_ids)
    assert np.allclose(measured, sample.sizes_m, rtol=2e-3)


def test_reported_unit_weight_is_mass_g_over_volume(small_sample):
    out, s = small_sample
    box, sample = sbl.load_sample(str(out))
    # independent: the mass of every clump from the union of its member spheres, and the
    # sample height from the plate's position and thickness
    rho = SMALL.params.density_kg_m3
    mass = 0.0
    for cid in sample.clump_ids:
        ids = list(O.bodies[cid].shape.members.keys())
        c = np.array([tuple(O.bodies[i].state.pos) for i in ids])
        r = np.array([O.bodies[i].shape.radius for i in ids])
        mass += rho * clumps.union_mass_properties(c, r).volume
    plate = O.bodies[box.plate]
    h = plate.state.pos[2] - plate.shape.extents[2]
    v = SMALL_BOX.length_m * SMALL_BOX.width_m * h
    assert s["unit_weight_kN_per_m3"] == pytest.approx(mass * 9.81 / v / 1e3, rel=2e-3)
    assert s["porosity"] == pytest.approx(1 - mass / rho / v, rel=2e-3)


def test_same_seed_gives_the_same_sample():
    def positions(seed):
        O.reset()
        box = sb.build_box(SMALL_BOX)
        s = preparation.build_sample(box, SMALL, seed=seed, progress=False, stop_after=stages.place_grains)
        return np.array([tuple(O.bodies[i].state.pos) for i in s.clump_ids]), s.sizes_m
    a, sa = positions(5)
    b, sb_ = positions(5)
    c, sc = positions(6)
    assert np.array_equal(a, b) and sa == sb_
    assert a.shape != c.shape or not np.array_equal(a, c)


def test_bad_preset_is_refused():
    with pytest.raises(ValueError, match="quick"):
        sbl.preset("fast")
    with pytest.raises(ValueError, match="compaction_stress_Pa = -20000.0"):
        dataclasses.replace(sbl.preset("quick"), compaction_stress_Pa=-20e3)
    with pytest.raises(ValueError, match="fill_solid_fraction = 1.2"):
        dataclasses.replace(sbl.preset("quick"), fill_solid_fraction=1.2)
    with pytest.raises(ValueError, match="shear_damping = 1.0"):
        dataclasses.replace(sbl.preset("quick"), shear_damping=1.0)


def test_walls_thinner_than_a_grain_sphere_are_refused_before_any_step():
    """A sphere pressed into a wall past its mid-plane is pushed out through the far face; 10 mm
    walls lost a third of a quick sample's grains through the base. The small preset's
    largest spheres are 6-7 mm in radius: 10 mm walls are refused, before any step."""
    box = sb.build_box(dataclasses.replace(SMALL_BOX, wall_thickness_m=0.01))
    with pytest.raises(ValueError, match="wall_thickness_m = 0.01 m is invalid for spheres of radius up to 0.00"):
        preparation.build_sample(box, SMALL, seed=3, progress=False)
    assert O.iter == 0


def test_grains_outside_the_box_are_found_and_stop_a_preparation():
    box = sb.build_box(SMALL_BOX)
    mat = O.materials.append(materials.make_material(materials.SUBBALLAST))
    L, H = SMALL_BOX.length_m, SMALL_BOX.height_m

    def grain(x, z):
        cid, _ = O.bodies.appendClumped([utils.sphere((x, 0.03, z), 0.003, material=mat),
                                         utils.sphere((x + 0.002, 0.03, z), 0.003, material=mat)])
        return cid
    # past a wall's mid-plane (25 mm into the 50 mm walls) a sphere is pushed out; short of it, back in
    inside, pressed, below = grain(0.03, 0.01), grain(0.03, -0.02), grain(0.03, -0.03)
    upper_beyond, lower_beyond = grain(L + 0.028, 0.75 * H), grain(L + 0.028, 0.25 * H)
    ids = [inside, pressed, below, upper_beyond, lower_beyond]
    assert sb.grains_outside(box, ids) == [below, upper_beyond, lower_beyond]
    # the moving (lower) half 15 mm along: 28 mm beyond x = L lies in its wall, short of the mid-plane
    for i in box.moving:
        O.bodies[i].state.pos = O.bodies[i].state.pos + utils.Vector3(0.015, 0, 0)
    assert sb.grains_outside(box, ids) == [below, upper_beyond]
    run = stages.Preparation(box, SMALL, 1, progress=False)
    run.sample = sbl.Sample("small", 1, ids, [0.01] * 5, ["a"] * 5, 10)
    with pytest.raises(RuntimeError, match="compact: 2 of 5 grains have left the box .* expected none"):
        preparation.check_contained(run, "compact")
    # a grain whose rotation went non-finite: its members' positions are NaN, which is no escape
    run.sample.clump_ids = [inside, pressed]
    nan = float("nan")
    O.bodies[inside].state.angVel = (nan, 0, 0)
    for k in O.bodies[inside].shape.members.keys():
        O.bodies[k].state.pos = (nan, nan, nan)
    with pytest.raises(RuntimeError, match=f"relax: 1 grains have members at non-finite positions \\(e.g. grain #{inside},"):
        preparation.check_contained(run, "relax")
    with pytest.raises(RuntimeError, match=f"growth: 1 grains have a non-finite angular velocity \\(e.g. #{inside},"):
        sbl.check_calm(run.clump_ids, "growth")


def test_interface_preset_grains_fit_the_grids_apertures():
    # the ratios the interface preset is made for, from the grids' Table 1 apertures and the
    # preset's curve: aperture / d50 >= 2.5 for every grid, the largest sieve size below the
    # smallest aperture; the quick preset meets neither (the reason for the interface preset)
    from yade_geogrid.geometry import sheets
    apertures = [g.aperture_mm for g in sheets.GRIDS.values()]
    inter, quick = sbl.preset("interface"), sbl.preset("quick")
    assert min(apertures) / inter.curve.size_at(50) >= 2.5 and inter.curve.d_max_mm < min(apertures)
    assert min(apertures) / quick.curve.size_at(50) < 2.5 and quick.curve.d_max_mm > min(apertures)
    # the rest of its method is the quick preset's
    same = {f.name for f in dataclasses.fields(sbl.SamplePreset)} - {"name", "curve", "description"}
    assert all(getattr(inter, k) == getattr(quick, k) for k in same)


def test_grains_are_placed_clear_of_an_installed_grid():
    from yade_geogrid.scene import materials
    from yade_geogrid.procedures import grids
    box = sb.build_box(SMALL_BOX)
    servo = sb.normal_stress_servo(box, 1e3)
    O.engines = sb.engines(box, servo)
    inst = grids.install_in_box(box, "BG1", params=materials.GEOGRID)
    s = preparation.build_sample(box, SMALL, seed=3, progress=False, stop_after=stages.place_grains,
                                 grid=inst)
    z0, z1 = inst.slab_m
    for cid in s.clump_ids:
        for m in O.bodies[cid].shape.members.keys():
            b = O.bodies[m]
            assert b.state.pos[2] + b.shape.radius <= z0 or b.state.pos[2] - b.shape.radius >= z1


def _spheres(radii_m):
    """Grains whose bounding sphere has the given radii [m] (place() reads those alone)."""
    from types import SimpleNamespace
    return [packing.Grain(shape=0, size_m=r) for r in radii_m], [SimpleNamespace(bounding_radius=1.0)]


def _check_clear(grains, out, lo, hi):
    c = np.array([p[0] for p in out])
    r = np.array([g.size_m for g in grains])
    assert (c - r[:, None] >= np.asarray(lo) - 1e-15).all() and (c + r[:, None] <= np.asarray(hi) + 1e-15).all()
    d = np.linalg.norm(c[:, None, :] - c[None, :, :], axis=2)
    np.fill_diagonal(d, np.inf)
    assert (d >= r[:, None] + r[None, :]).all()


def test_placement_draws_more_candidates_only_where_a_block_finds_no_room():
    lo, hi = (0, 0, 0), (1, 1, 1)
    # a loose cloud (solid fraction 0.07): every grain finds room in its first block, and the
    # cloud is the one a single block gives, draw for draw
    grains, shapes = _spheres([0.04] * 250)
    one = packing.place(grains, shapes, lo, hi, 1.0, np.random.default_rng(7), max_blocks=1, progress=False)
    many = packing.place(grains, shapes, lo, hi, 1.0, np.random.default_rng(7), max_blocks=50, progress=False)
    assert all(np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]) for a, b in zip(one, many))
    _check_clear(grains, many, lo, hi)
    # one candidate per block, 400 grains (solid fraction 0.11): a single try misses before
    # the last grain, more blocks find room for every one
    grains, shapes = _spheres([0.04] * 400)
    with pytest.raises(RuntimeError, match=r"after 1 x 1 tries"):
        packing.place(grains, shapes, lo, hi, 1.0, np.random.default_rng(7), tries=1, max_blocks=1, progress=False)
    out = packing.place(grains, shapes, lo, hi, 1.0, np.random.default_rng(7), tries=1, max_blocks=200, progress=False)
    _check_clear(grains, out, lo, hi)


def test_placement_that_cannot_succeed_names_what_to_change():
    # two grains of radius 0.3 in a 1 x 1 x 0.6 box: centres at z = 0.3 within a 0.4 square,
    # at most 0.57 apart, so the second never fits
    grains, shapes = _spheres([0.3, 0.3])
    with pytest.raises(RuntimeError, match=r"after 3 x 20 tries.*start_scale or fill_solid_fraction"):
        packing.place(grains, shapes, (0, 0, 0), (1, 1, 0.6), 1.0, np.random.default_rng(1), tries=20, max_blocks=3,
                  progress=False)
    with pytest.raises(ValueError, match="tries = 0"):
        packing.place(grains, shapes, (0, 0, 0), (1, 1, 1), 1.0, np.random.default_rng(1), tries=0)


def test_quick_sample_of_seed_4_is_placed(capsys):
    # one of its grains finds no room among its first 200 candidates (the sample could not be
    # made before further blocks were drawn); the grain is reported
    O.reset()
    box = sb.build_box()
    s = preparation.build_sample(box, sbl.preset("quick"), seed=4, stop_after=stages.place_grains)
    assert "needed 2 x 200 tries" in capsys.readouterr().out
    g = box.geometry
    for cid in s.clump_ids:   # every sphere of every grain inside the box
        for m in O.bodies[cid].shape.members.keys():
            p, r = O.bodies[m].state.pos, O.bodies[m].shape.radius
            assert all(r - 1e-12 <= p[k] <= hi - r + 1e-12 for k, hi in enumerate((g.length_m, g.width_m, g.height_m)))


def test_an_interrupted_preparation_goes_on_from_its_last_stage(tmp_path):
    from yade_geogrid.procedures import grids

    def fresh_box():
        O.reset()
        box = sb.build_box(SMALL_BOX)
        servo = sb.normal_stress_servo(box, SMALL.compaction_stress_Pa)
        servo.dead = True
        O.engines = sb.engines(box, servo)
        return box, grids.install_in_box(box, "BG1", params=materials.GEOGRID)
    ckpt = str(tmp_path)
    box, inst = fresh_box()
    part = preparation.build_sample(box, SMALL, seed=3, progress=False, grid=inst, checkpoint_dir=ckpt,
                                    stop_after=stages.remove_guards)      # as if stopped there
    stopped_at, before = O.iter, dict(part.summary)
    assert part.grid.guards == [] and "relax_steps" not in before
    box, inst = fresh_box()                   # a new process: the grid and its guards built anew
    assert inst.guards
    whole = preparation.build_sample(box, SMALL, seed=3, progress=False, grid=inst, checkpoint_dir=ckpt)
    # it went on from the checkpoint's scene (the guards gone), not from the fresh one
    assert whole.grid.guards == [] and all(O.bodies[g] is None for g in inst.guards)
    assert O.iter > stopped_at and whole.summary["relax_steps"] > 0
    for k in ("place_seconds", "growth_steps", "compaction_steps", "guards_removed_settled", "compacted_porosity"):
        assert whole.summary[k] == before[k], k
    assert whole.summary["restore_steps"] > 0 and whole.summary["grid_mass_scale"] >= 1
    assert whole.summary["seconds"] >= before["place_seconds"]
    assert whole.clump_ids == part.clump_ids
    # a checkpoint is only taken up by the same preparation
    box, inst = fresh_box()
    with pytest.raises(ValueError, match="checkpoint of another preparation .*'seed': 3.*expected .*'seed': 4"):
        preparation.build_sample(box, SMALL, seed=4, progress=False, grid=inst, checkpoint_dir=ckpt)
    preparation.clear_checkpoint(ckpt)
    assert not os.listdir(ckpt)
