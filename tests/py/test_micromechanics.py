"""Fabric and polar-histogram recorders, measurement-sphere stress, force profile and grid
strain field, on hand-built scenes whose answers are known."""
import csv
import math

import numpy as np
import pytest
from yade import O, Quaternion, Vector3, utils
from yade.wrapper import FabricTensorRecorder, PolarHistogramRecorder

from yade_geogrid.analysis import records
from yade_geogrid.scene import bonds, masks, materials
from yade_geogrid.procedures import micromechanics as mm

R = 1e-3
SOFT = materials.SUBBALLAST.replace(kn_N_m=2e6, ks_N_m=1e6)  # contact kn = 1e6 N/m


def fixed_spheres(centres, radius=R, masks=None, params=SOFT):
    mat = O.materials.append(materials.make_material(params))
    ids = []
    for k, c in enumerate(centres):
        b = utils.sphere(tuple(c), radius, material=mat)
        b.state.blockedDOFs = "xyzXYZ"
        if masks is not None:
            b.groupMask = masks[k]
        ids.append(O.bodies.append(b))
    return ids


def one_step():
    O.engines = bonds.engines()
    O.dt = 1e-7
    O.step()


def expected_fabric(centres, radius, select=lambda i, j: True):
    """F from the geometry alone: pairs closer than 2 r, normal = unit(x_j - x_i)."""
    c = np.asarray(centres)
    s, n = np.zeros((3, 3)), 0
    for i in range(len(c)):
        for j in range(i + 1, len(c)):
            d = c[j] - c[i]
            if np.linalg.norm(d) < 2 * radius and select(i, j):
                u = d / np.linalg.norm(d)
                s += np.outer(u, u)
                n += 1
    return s / n, n


def cluster(seed=3, n=40, rotation=None):
    """Random cluster of overlapping spheres (a few contacts each)."""
    rng = np.random.default_rng(seed)
    pts = [np.zeros(3)]
    while len(pts) < n:
        p = pts[rng.integers(len(pts))] + 1.8 * R * _unit(rng)
        if min(np.linalg.norm(p - q) for q in pts) > 1.5 * R:
            pts.append(p)
    pts = np.array(pts)
    if rotation is not None:
        pts = pts @ np.asarray(rotation).T
    return pts


def _unit(rng):
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def as_np(m):
    return np.array([[m[i, j] for j in range(3)] for i in range(3)])


def test_hand_built_contacts_give_the_fabric_tensor_exactly():
    pts = cluster()
    fixed_spheres(pts)
    one_step()
    rec = FabricTensorRecorder()
    rec.compute()
    f_expected, n = expected_fabric(pts, R)
    assert rec.nContacts == n > 30
    assert np.abs(as_np(rec.fabric) - f_expected).max() < 1e-12
    assert abs(np.trace(as_np(rec.fabric)) - 1) < 1e-12
    vals = np.linalg.eigvalsh(f_expected)[::-1]
    assert np.allclose(tuple(rec.principalValues), vals, atol=1e-12)
    for k in range(3):  # each direction is an eigenvector of its value
        d = np.array([rec.principalDirections[i, k] for i in range(3)])
        assert np.allclose(f_expected @ d, vals[k] * d, atol=1e-12)


def test_rigid_rotation_rotates_the_fabric_tensor():
    q = Quaternion(Vector3(1, -2, 0.5).normalized(), 0.9)
    rot = as_np(q.toRotationMatrix())
    fixed_spheres(cluster())
    one_step()
    rec = FabricTensorRecorder()
    rec.compute()
    f0 = as_np(rec.fabric)
    O.reset()
    fixed_spheres(cluster(rotation=rot))
    one_step()
    rec.compute()
    assert np.abs(as_np(rec.fabric) - rot @ f0 @ rot.T).max() < 1e-12


def test_contact_classes_grid_bonds_walls_and_region():
    pts = cluster(seed=5)
    grid = [k % 3 == 0 for k in range(len(pts))]
    fixed_spheres(pts, masks=[1 | masks.GRID_MASK if g else 1 for g in grid])
    wall = O.bodies.append(utils.box((0, 0, -R - 0.45 * R), (0.01, 0.01, 0.5 * R), fixed=True,
                                     material=O.materials[0]))
    one_step()
    assert any(I.isReal and wall in (I.id1, I.id2) for I in O.interactions)  # a wall contact exists
    classes = {
        "grainGrain": lambda i, j: not grid[i] and not grid[j],
        "grainGrid": lambda i, j: grid[i] != grid[j],
        "all": lambda i, j: not (grid[i] and grid[j]),
    }
    for name, sel in classes.items():
        rec = FabricTensorRecorder(contacts=name)
        rec.compute()
        f, n = expected_fabric(pts, R, sel)
        assert rec.nContacts == n > 0, name
        assert np.abs(as_np(rec.fabric) - f).max() < 1e-12, name
    rec = FabricTensorRecorder(contacts="all", gridGrid=True)
    rec.compute()
    assert rec.nContacts == expected_fabric(pts, R)[1]
    # region: only contact points with z > 0
    rec = FabricTensorRecorder(regionMin=(-1, -1, 0), regionMax=(1, 1, 1))
    rec.compute()
    pts_np = np.asarray(pts)
    f, n = expected_fabric(pts, R, lambda i, j: (pts_np[i][2] + pts_np[j][2]) / 2 > 0 and not (grid[i] and grid[j]))
    assert rec.nContacts == n
    assert np.abs(as_np(rec.fabric) - f).max() < 1e-12
    with pytest.raises(Exception, match="contacts"):
        FabricTensorRecorder(contacts="grains")
    with pytest.raises(Exception, match="regionMax"):
        FabricTensorRecorder(regionMin=(0, 0, 0), regionMax=(1, -1, 1))


def test_contacts_inside_a_clump_are_excluded():
    mat = O.materials.append(materials.make_material(SOFT))
    c1, m1 = O.bodies.appendClumped([utils.sphere((0, 0, 0), R, material=mat), utils.sphere((1.2 * R, 0, 0), R, material=mat)])
    c2, m2 = O.bodies.appendClumped([utils.sphere((0, 0, 1.9 * R), R, material=mat), utils.sphere((0, 1.2 * R, 1.9 * R), R, material=mat)])
    for c in (c1, c2):
        O.bodies[c].state.blockedDOFs = "xyzXYZ"
    O.engines = bonds.engines()
    O.dt = 1e-7
    O.step()
    inner = utils.createInteraction(m1[0], m1[1])  # YADE's collider never makes these; force one
    O.step()
    assert inner.isReal and inner.phys.normalForce.norm() > 0
    rec = FabricTensorRecorder()
    rec.compute()
    real = [I for I in O.interactions if I.isReal and I.phys.normalForce.norm() > 0]
    between = [I for I in real if O.bodies[I.id1].clumpId != O.bodies[I.id2].clumpId]
    assert len(real) == len(between) + 1 and len(between) >= 1
    assert rec.nContacts == len(between)


def pairs_scene(normals, overlaps):
    """Separate pairs of spheres in a 10 mm lattice, pair k touching along normals[k]."""
    mat = O.materials.append(materials.make_material(SOFT))
    side = int(math.ceil(math.sqrt(len(normals))))
    for k, (n, ov) in enumerate(zip(normals, overlaps)):
        a = np.array([0.01 * (k % side), 0.01 * (k // side), 0.0])
        for c in (a, a + (2 * R - ov) * np.asarray(n)):
            b = utils.sphere(tuple(c), R, material=mat)
            b.state.blockedDOFs = "xyzXYZ"
            O.bodies.append(b)
    one_step()


def test_polar_histogram_recovers_the_sampled_distribution(tmp_path):
    # theta sampled from E = (1 + a cos 2 (theta - theta_r)) / 2 pi by rejection; N = 8000
    # normals: standard error of a ~ sqrt(2 / N) = 0.016 (4 sigma: 0.063), of theta_r ~
    # 1 / (a sqrt(N / 2)) = 1.8 deg (4 sigma: 7.2 deg).
    a, theta_r = 0.5, math.radians(40)
    rng = np.random.default_rng(11)
    th = []
    while len(th) < 8000:
        t = rng.uniform(0, 2 * math.pi)
        if rng.uniform(0, 1 + a) <= 1 + a * math.cos(2 * (t - theta_r)):
            th.append(t)
    th = np.array(th)
    normals = np.stack([np.sin(th), np.zeros_like(th), np.cos(th)], axis=1)  # from +z towards +x
    pairs_scene(normals, np.full(len(th), 0.05 * R))
    path = tmp_path / "polar.csv"
    rec = PolarHistogramRecorder(file=str(path))
    O.engines = O.engines + [rec]
    rec.iterPeriod = 1
    O.step()
    assert rec.nContacts == len(th)
    both = np.concatenate([th, th + math.pi]) % (2 * math.pi)
    assert np.array_equal(np.array(rec.counts), np.histogram(both, bins=36, range=(0, 2 * math.pi))[0])
    assert abs(rec.anisotropy - a) < 0.063
    assert abs(rec.principalDirection - 40) < 7.2
    # equal forces: the force-weighted fit is the same fit
    assert abs(rec.forceAnisotropy - rec.anisotropy) < 1e-9
    assert np.allclose(rec.meanNormalForce, 1e6 * 0.05 * R, rtol=1e-9)
    with open(path) as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 36 and float(rows[3]["theta_min_deg"]) == 30 and float(rows[3]["count"]) == rec.counts[3]
    assert float(rows[0]["anisotropy"]) == pytest.approx(rec.anisotropy, rel=1e-9)


def test_polar_histogram_force_weighted_fit_and_mean_force():
    # evenly spread normals, overlap (hence force) proportional to 1 + b cos 2 (theta - phi)
    b, phi = 0.4, math.radians(120)
    th = (np.arange(720) + 0.5) * (math.pi / 720) * 2
    overlap = 0.05 * R * (1 + b * np.cos(2 * (th - phi)))
    pairs_scene(np.stack([np.sin(th), np.zeros_like(th), np.cos(th)], axis=1), overlap)
    rec = PolarHistogramRecorder(binWidth=15)
    rec.compute()
    assert len(rec.counts) == 24 and rec.anisotropy < 1e-9
    # discretisation of 720 directions into 24 bins: the fit of the sampled f is exact to O(1e-4)
    assert abs(rec.forceAnisotropy - b) < 1e-3
    assert abs(rec.forcePrincipalDirection - 120) < 0.1
    force = 1e6 * overlap
    both = np.concatenate([th, th + math.pi]) % (2 * math.pi)
    k = (both / math.radians(15)).astype(int)
    expected = np.bincount(k, np.concatenate([force, force])) / np.bincount(k)
    assert np.allclose(rec.meanNormalForce, expected, rtol=1e-9)
    with pytest.raises(Exception, match="binWidth"):
        PolarHistogramRecorder(binWidth=7)
    with pytest.raises(Exception, match="orthogonal"):
        PolarHistogramRecorder(vertical=(0, 0, 1), horizontal=(0, 1, 1))


def test_recorder_appends_rows_with_shear_strain(tmp_path):
    pts = cluster()
    ids = fixed_spheres(pts)
    one_step()
    path = tmp_path / "fabric.csv"
    rec = mm.fabric_recorder(path, period_steps=2, strain=(ids[-1], 0.3))
    O.engines = O.engines + [rec]
    O.bodies[ids[-1]].state.vel = (0.01, 0, 0)  # blocked DOFs: the velocity is prescribed
    O.run(6, True)
    rows = list(csv.DictReader(open(path)))
    assert len(rows) == rec.nDone >= 2
    assert float(rows[0]["shear_strain"]) == 0
    assert float(rows[-1]["shear_strain"]) == pytest.approx(rec.shearStrain, rel=1e-9)
    # the strain body moved 0.01 m/s x dt per step between the first and the last row
    steps = int(rows[-1]["iteration"]) - int(rows[0]["iteration"])
    assert rec.shearStrain == pytest.approx(0.01 * O.dt * steps / 0.3, rel=1e-9)
    f = as_np(rec.fabric)
    last = rows[-1]
    assert float(last["Fxz"]) == pytest.approx(f[0, 2], abs=1e-12)
    assert float(last["F11"]) >= float(last["F22"]) >= float(last["F33"])
    # a new recorder on the same file appends below the existing header
    rec2 = mm.fabric_recorder(path, period_steps=1)
    O.engines = O.engines[:-1] + [rec2]
    O.step()
    lines = open(path).read().splitlines()
    assert len(lines) == 5 and lines[0].startswith("time_s,iteration,shear_strain")
    with pytest.raises(ValueError, match="strain length"):
        mm.fabric_recorder(path, strain=(0, 0.0))


def test_parallel_recorders_without_mpi_are_refused_before_a_row_is_written(tmp_path):
    # parallelMode gathers the contacts over MPI ranks: in a YADE built without MPI (CI's) it
    # is an error naming the setting, at the first call, and the file is not written
    import yade.config
    if "MPI" in yade.config.features:
        pytest.skip("this YADE has MPI: parallelMode is valid here (tests/py/test_mpi.py)")
    fixed_spheres(cluster())
    one_step()
    for cls in (FabricTensorRecorder, PolarHistogramRecorder):
        path = tmp_path / f"{cls.__name__}.csv"
        rec = cls(file=str(path), parallelMode=True, iterPeriod=1)
        with pytest.raises(RuntimeError, match=f"{cls.__name__}.parallelMode is True, but this YADE is built without MPI"):
            rec.compute()
        O.engines = O.engines + [rec]
        with pytest.raises(RuntimeError, match="parallelMode is True"):
            O.step()
        assert not path.exists()
        O.engines = O.engines[:-1]
        with pytest.raises(RuntimeError, match="parallelMode is True"):
            rec.selectedContacts()


def test_measurement_stress_equals_yades_stress_for_the_whole_sample():
    # spheres and two clumps, no walls: the particle-wise sum of Eq. 4 over every particle
    # equals YADE's interaction-wise getStress exactly (up to the transpose).
    mat = O.materials.append(materials.make_material(SOFT))
    pts = cluster(seed=8, n=30)
    for p in pts:
        O.bodies.append(utils.sphere(tuple(p), R, material=mat))
    for c in (np.array([0, 0, 1.9 * R]), np.array([-1.9 * R, 0, 0])):
        O.bodies.appendClumped([utils.sphere(tuple(c), R, material=mat), utils.sphere(tuple(c + (0, 0.8 * R, 0)), R, material=mat)])
    for b in O.bodies:
        b.state.blockedDOFs = "xyzXYZ"
    one_step()
    assert any(O.bodies[I.id1].isClumpMember or O.bodies[I.id2].isClumpMember for I in O.interactions if I.isReal)
    radius = 0.05
    s = mm.measurement_stress((0, 0, 0), radius)
    v = 4 / 3 * math.pi * radius ** 3
    ref = as_np(utils.getStress(v)).T
    assert np.abs(s - ref).max() <= 1e-12 * np.abs(ref).max()
    assert np.abs(ref).max() > 0
    with pytest.raises(ValueError, match="radius_m"):
        mm.measurement_stress((0, 0, 0), -1)


def test_contact_force_profile_against_hand_count():
    pts = cluster(seed=9)
    fixed_spheres(pts)
    one_step()
    prof = mm.contact_force_profile(-0.01, 0.01, 0.002)
    c = mm.selected_contacts()
    z = c["point"][:, 2]
    for lo, hi, mean, n in zip(prof.z_bottom_m, prof.z_top_m, prof.mean_force_N, prof.n_contacts):
        sel = (z >= lo) & (z < hi)
        assert n == sel.sum()
        if n:
            assert mean == pytest.approx(c["force"][sel].mean(), rel=1e-12)
        else:
            assert math.isnan(mean)
    assert prof.n_contacts.sum() == len(z)
    # forces: kn (series) x overlap
    d = [np.linalg.norm(pts[j] - pts[i]) for i in range(len(pts)) for j in range(i + 1, len(pts))]
    overlaps = sorted(2 * R - x for x in d if x < 2 * R)
    assert np.allclose(sorted(c["force"]), np.array(overlaps) * 1e6, rtol=1e-9)
    with pytest.raises(ValueError, match="slice_m"):
        mm.contact_force_profile(0, 1, 0)


def ribbed_grid(width=2, pitch=6, n=25):
    """Square grid of touching spheres in the plane z = 0: ribs `width` spheres wide every
    `pitch` spheres, bonded with the parallel bond."""
    mat = O.materials.append(materials.make_material(materials.GEOGRID))
    ids = []
    for i in range(n):
        for j in range(n):
            if i % pitch < width or j % pitch < width:
                b = utils.sphere((2 * R * i, 2 * R * j, 0), R, material=mat)
                b.groupMask = 1 | masks.GRID_MASK
                b.state.blockedDOFs = "xyzXYZ"
                ids.append(O.bodies.append(b))
    O.engines = bonds.engines()
    O.dt = 1e-8
    nb = bonds.bond_all()
    assert nb > len(ids)
    return ids


def stretch(ref, ex, ey):
    for i, p in zip(ref.ids, ref.positions_m):
        O.bodies[int(i)].state.pos = Vector3(p[0] * (1 + ex), p[1] * (1 + ey), p[2])


def test_uniform_stretch_gives_a_uniform_strain_field(tmp_path):
    ids = ribbed_grid()
    ref = mm.grid_reference()
    assert sorted(ref.ids) == sorted(ids)
    path = tmp_path / "ref.npz"
    ref.save(path)
    ref = mm.GridReference.load(path)
    eps = 0.03
    stretch(ref, eps, eps)  # equal biaxial: every bond stretched by eps exactly
    bs = mm.bond_strains(ref)
    assert len(bs.strain) == sum(1 for I in O.interactions if I.isReal and I.phys.pbState == 3)
    assert np.abs(bs.strain - eps).max() < 1e-12
    assert bs.maximum == pytest.approx(eps, abs=1e-12) and bs.average == pytest.approx(eps, abs=1e-12)
    field = mm.strain_field(ref)
    assert field.defined_fraction > 0.9
    ok = np.isfinite(field.exx)
    assert np.abs(field.exx[ok] - eps).max() < 1e-12 and np.abs(field.eyy[ok] - eps).max() < 1e-12
    assert np.abs(field.exy[ok]).max() < 1e-12
    assert field.area_average() == pytest.approx(eps, abs=1e-12)
    # uniaxial along x: bond strain sqrt((1 + e)^2 cos^2 + sin^2) - 1, field exx = e, eyy = 0
    stretch(ref, eps, 0)
    bs = mm.bond_strains(ref)
    c = bs.direction[:, 0]
    assert np.allclose(bs.strain, np.sqrt((1 + eps) ** 2 * c ** 2 + 1 - c ** 2) - 1, atol=1e-12)
    field = mm.strain_field(ref)
    ok = np.isfinite(field.exx)
    assert np.abs(field.exx[ok] - eps).max() < 1e-12 and np.abs(field.eyy[ok]).max() < 1e-12
    assert field.maximum() == pytest.approx(eps, abs=1e-12)


def test_snapshots_round_trip_through_csv_and_plot(tmp_path):
    ids = ribbed_grid(n=13)
    ref = mm.grid_reference()
    pts = cluster(seed=4, n=20) + np.array([0.01, 0.01, 0.0025])  # grains resting on the grid
    fixed_spheres(pts)
    fab = mm.fabric_recorder(tmp_path / "fabric.csv", period_steps=1, strain=(ids[0], 0.3))
    pol = mm.polar_recorder(tmp_path / "polar.csv", period_steps=1, strain=(ids[0], 0.3))
    O.engines = bonds.engines() + [fab, pol]
    O.dt = 1e-8
    O.run(3, True)
    stretch(ref, 0.01, 0.0)
    snaps = records.read_polar(tmp_path / "polar.csv")
    assert len(snaps) == pol.nDone == 3
    assert np.array_equal(snaps[-1]["counts"], pol.counts) and snaps[-1]["bin_width_deg"] == 10
    assert snaps[-1]["anisotropy"] == pytest.approx(pol.anisotropy, rel=1e-9)
    fabric = records.read_fabric(tmp_path / "fabric.csv")
    assert len(fabric["F11"]) == 3 and fabric["n_contacts"][-1] == fab.nContacts > 0
    prof = mm.contact_force_profile(-0.002, 0.006, 0.001)
    prof.to_csv(tmp_path / "profile.csv")
    back = records.ForceProfile.read_csv(tmp_path / "profile.csv")
    assert np.array_equal(back.n_contacts, prof.n_contacts)
    bs = mm.bond_strains(ref)
    bs.to_csv(tmp_path / "bonds.csv")
    assert np.allclose(records.BondStrains.read_csv(tmp_path / "bonds.csv").strain, bs.strain, atol=1e-10)
    from yade_geogrid.analysis import plots
    out = [plots.fabric_evolution([(tmp_path / "fabric.csv", "test")], tmp_path / "fabric.png"),
           plots.polar_rose([(s, f"iter {s['iteration']}") for s in snaps], tmp_path / "polar.png"),
           plots.force_profile([(back, "test")], tmp_path / "profile.png"),
           plots.grid_strain_map(bs, tmp_path / "bonds.png"),
           plots.grid_strain_map(bs, tmp_path / "exx.png", field=mm.strain_field(ref))]
    for png in out:
        assert open(png, "rb").read(8) == b"\x89PNG\r\n\x1a\n"
