"""Geogrids in the scene: bonds only between neighbours; in-plane isotropy of TG3 against the biaxial grids; installation in the
box; the tensile test against the calibrated figure."""
import math
import os

import numpy as np
import pytest
from yade import O, utils

from yade_geogrid.geometry import sheets
from yade_geogrid.scene import bonds, masks, materials
from yade_geogrid.procedures import grids, shearbox, tensile


@pytest.fixture(scope="module")
def bg2_sheet():
    return sheets.build_sheet(sheets.GRIDS["BG2"])


def test_bonds_only_between_neighbouring_grid_spheres(bg2_sheet):
    sheet = bg2_sheet
    gb = grids.add_sheet(sheet, 0.0, materials.GEOGRID)
    O.engines = bonds.engines()
    O.dt = utils.PWaveTimeStep()   # replaced by the bonded spheres' critical step once bonded
    n = grids.bond_sheet(gb)
    expected = sheets.neighbour_pairs(sheet.centres, sheet.radii, factor=1.001)
    assert n == len(expected)
    got = set()
    for i in O.interactions:
        if i.isReal and i.phys.pbState == 3:
            a, b = O.bodies[i.id1], O.bodies[i.id2]
            assert (a.state.pos - b.state.pos).norm() <= 1.001 * (a.shape.radius + b.shape.radius)
            got.add((min(i.id1, i.id2) - gb.ids[0], max(i.id1, i.id2) - gb.ids[0]))
    assert got == {(int(p), int(q)) for p, q in expected}


def _patch_modulus(name, theta, size_pitches=3, strain=1e-4):
    """Energy density of a square patch of the sheet under a uniaxial strain along theta,
    imposed on the spheres within one rib width of its edge, the inside relaxed:
    C(theta) = 2 W / (eps^2 A) [N/m]."""
    O.reset()
    spec = sheets.GRIDS[name]
    p = spec.pitch_mm
    size = size_pitches * p
    band = p if spec.structure == "biaxial" else p * math.sqrt(3) / 2
    sheet = sheets.build_sheet(spec, size, size, origin_mm=(p / 2, band / 2))
    gb = grids.add_sheet(sheet, 0.0, materials.GEOGRID)
    O.engines = bonds.engines(damping=0.7)
    O.dt = utils.PWaveTimeStep()   # replaced by the bonded spheres' critical step once bonded
    grids.bond_sheet(gb)
    from yade.wrapper import GlobalStiffnessTimeStepper
    O.engines = O.engines[:3] + [GlobalStiffnessTimeStepper(timestepSafetyCoefficient=0.8, label="ts")] + O.engines[3:]
    O.step()
    bonds.labelled("ts").dead = True   # keep dt: the ramp below prescribes displacements through it
    d = np.array([math.cos(theta), math.sin(theta), 0.0])
    c = np.array([size / 2000, size / 2000, 0.0])
    edge = spec.rib_width_mm / 1000
    boundary, u = [], {}
    for i in gb.ids:
        b = O.bodies[i]
        x = np.array(tuple(b.state.pos))
        u[i] = strain * ((x - c) @ d) * d
        if min(x[0], size / 1000 - x[0], x[1], size / 1000 - x[1]) < edge:
            boundary.append(i)
    # affine start for every sphere, by prescribed velocities (the law is incremental: it sees
    # motion, not jumps), then the inside is released
    n = 200
    for i in gb.ids:
        O.bodies[i].state.blockedDOFs = "xyzXYZ"
        O.bodies[i].state.vel = tuple(u[i] / (n * O.dt))
    O.run(n, True)
    for i in gb.ids:
        O.bodies[i].state.vel = (0, 0, 0)
    O.step()
    inner = set(gb.ids) - set(boundary)
    for i in inner:
        O.bodies[i].state.blockedDOFs = ""
    # work of the boundary on the patch: the force applied to a boundary sphere balances the
    # bonds' force on it, -O.forces.f; linear elastic: W = 1/2 sum f . u. Relaxed when W
    # changes by less than 0.2 % over 1000 steps, twice running (the modulus to ~1 %).
    def work():
        return sum(-0.5 * np.array(tuple(O.forces.f(i))) @ u[i] for i in boundary)

    last, calm = None, 0
    for _ in range(100):
        O.run(1000, True)
        w = work()
        calm = calm + 1 if last is not None and abs(w - last) < 2e-3 * abs(w) else 0
        if calm >= 2:
            break
        last = w
    else:
        raise AssertionError("patch did not relax")
    return 2 * w / (strain ** 2 * (size / 1000) ** 2)


@pytest.fixture(scope="module")
def moduli():
    # 0 and 30 degrees are the extremes of any six-fold anisotropy (C has period 60 degrees)
    return {("TG3", 0): _patch_modulus("TG3", 0.0), ("TG3", 30): _patch_modulus("TG3", math.radians(30)),
            ("BG1", 0): _patch_modulus("BG1", 0.0), ("BG1", 45): _patch_modulus("BG1", math.radians(45))}


def test_triaxial_grid_is_nearly_isotropic_in_plane_and_biaxial_is_not(moduli):
    t0, t30 = moduli[("TG3", 0)], moduli[("TG3", 30)]
    print("in-plane moduli C(theta) [N/m]:", {f"{k[0]} {k[1]} deg": round(v) for k, v in moduli.items()})
    # the infinite triangular lattice is isotropic; the square patch's cut edges (one rib
    # width out of three pitches) leave a few per cent
    assert max(t0, t30) / min(t0, t30) < 1.10
    assert moduli[("BG1", 45)] / moduli[("BG1", 0)] < 0.6    # diagonal: ribs bend instead of stretching


def test_install_in_box_guards_then_frees_the_grid():
    geom = shearbox.BoxGeometry(length_m=0.1, width_m=0.1, height_m=0.06, headroom_m=0.02)
    box = shearbox.build_box(geom)
    servo = shearbox.normal_stress_servo(box, 1e3)
    servo.dead = True
    O.engines = shearbox.engines(box, servo, damping=0.3)
    inst = grids.install_in_box(box, "BG1", params=materials.GEOGRID)
    assert inst.n_bonds > 0 and len(inst.guards) == 2 and inst.secured
    # the moving half's walls slide past the grid's ends but still hold the grains
    for w in box.moving:
        assert not O.bodies[w].groupMask & masks.GRID_GROUP_MASK and O.bodies[w].groupMask & masks.GRAIN_MASK
    for w in box.fixed:
        assert O.bodies[w].groupMask & masks.GRID_GROUP_MASK and O.bodies[w].groupMask & masks.GRAIN_MASK
    zs = [O.bodies[i].state.pos[2] for i in inst.grid.ids]
    assert min(zs) == max(zs) == pytest.approx(geom.shear_plane_z_m)
    for i in inst.secured:
        x, y, _ = O.bodies[i].state.pos
        assert min(x, 0.1 - x, y, 0.1 - y) < 0.004 + O.bodies[i].shape.radius
    grain_mat = O.materials.append(materials.make_material(materials.SUBBALLAST))
    r = 0.005    # above the junction at the middle of the sheet
    grain = O.bodies.append(utils.sphere((0.05, 0.05, inst.slab_m[1] + r + 1e-6), r, material=grain_mat,
                                         mask=masks.GRAIN_MASK))
    O.bodies[grain].state.vel = (0, 0, -1.0)     # thrown at the grid (faster than gravity alone)

    def fly(steps):
        lowest, partners = math.inf, set()
        for _ in range(steps):
            O.step()
            lowest = min(lowest, O.bodies[grain].state.pos[2] - r)
            partners |= {i.id1 if i.id2 == grain else i.id2 for i in O.bodies[grain].intrs() if i.isReal}
        return lowest, partners

    lowest, partners = fly(300)                  # strikes the upper guard and bounces off
    assert inst.guards[1] in partners and not partners & set(inst.grid.ids)
    assert lowest > inst.slab_m[1] - 1e-4 and O.bodies[grain].state.vel[2] > 0
    inst.remove_guards()
    assert not inst.guards
    # nothing holds it off the grid now: from 0.5 mm above the grid's top, at 1 m/s
    top = geom.shear_plane_z_m + max(O.bodies[i].shape.radius for i in inst.grid.ids)
    O.bodies[grain].state.pos = (0.05, 0.05, top + r + 5e-4)
    O.bodies[grain].state.vel = (0, 0, -1.0)
    bonds.labelled("collider")()        # a moved body's bounds are refreshed only when the collider runs
    lowest, partners = fly(4000)
    assert partners & set(inst.grid.ids), f"the grain never reached the grid (lowest {lowest:.5f} m)"
    assert all(O.bodies[i].state.vel[k] == 0 for i in inst.secured for k in (0, 1))   # held horizontally


def test_bad_grid_input_is_refused_before_any_step():
    geom = shearbox.BoxGeometry(length_m=0.1, width_m=0.1, height_m=0.06, headroom_m=0.02)
    box = shearbox.build_box(geom)
    O.engines = shearbox.engines(box, shearbox.normal_stress_servo(box, 1e3))
    with pytest.raises(ValueError, match="'clamped'"):
        grids.install_in_box(box, "BG1", params=materials.GEOGRID, secure="clamped")
    with pytest.raises(ValueError, match="spacing = 1.2"):
        sheets.GridSpec("X", "biaxial", 40, 80, 2, 2, 10, 20, 100, spacing=1.2)
    with pytest.raises(ValueError, match="pbRadiusMultiplier|radius"):
        grids.add_sheet(sheets.build_sheet(sheets.GRIDS["BG2"], 80, 80), 0.0,
                        materials.GEOGRID.replace(pb_radius_multiplier=0.0))
    assert O.iter == 0


def test_tensile_test_reproduces_the_calibrated_tension_at_5_percent():
    spec = sheets.GRIDS["BG1"]
    saved = grids.calibrated_parameters("BG1")
    r = tensile.tensile_test("BG1", saved, stop_strain=0.0505, progress=False)
    # the calibration's tolerance is 1 %; the requirement 5 %
    assert r.tension_at_5pct_kN_per_m == pytest.approx(spec.tension_5pct_kN_m, rel=0.05)
    assert r.broken_bonds == 0
    assert r.clamp_force_mismatch < 0.02      # quasi-static: both clamps feel the same force


def test_a_calibration_saved_to_a_path_is_what_the_builders_read_through_the_environment(tmp_path, monkeypatch):
    path = str(tmp_path / "cal.json")
    result = dict(grid="BG2", pb_kn_Pa_m=1.5e8, pb_ks_Pa_m=1.5e8, tension_at_5pct_kN_per_m=17.4, target_kN_per_m=17.5,
                  tolerance=0.01, setup={})
    assert tensile.save_calibration(result, path) == path
    tensile.save_calibration(dict(result, grid="TG3", pb_kn_Pa_m=2.5e8, pb_ks_Pa_m=2.5e8), path)   # merged
    monkeypatch.setenv(grids.CALIBRATION_ENV, path)
    assert grids.calibration_path() == path
    assert grids.calibrated_parameters("BG2").pb_kn_Pa_m == 1.5e8
    assert grids.calibrated_parameters("TG3").pb_ks_Pa_m == 2.5e8
    with pytest.raises(KeyError, match=f"BG1 is not calibrated in {path}: run .*--save {path}"):
        grids.calibrated_parameters("BG1")
    monkeypatch.delenv(grids.CALIBRATION_ENV)
    assert grids.calibration_path().endswith(os.path.join("data", grids.CALIBRATION_FILE))
