"""The quasi-static levers of a shear test on a small unreinforced sample: the stiffness
number, the small grains' mass scaling with their weight kept true, the contact dashpots,
the shear band, and the store of prepared samples through which tests differing only in
their levers shear the same grains; a test resumed from its checkpoint goes on with them."""
import dataclasses
import os

import pytest
from yade import O, utils
from yade.wrapper import TrueWeight

from yade_geogrid.analysis.run_folder import RunFolder
from yade_geogrid.scene import bonds, levers, materials
from yade_geogrid.procedures import shearbox as sb, shearing, subballast as sbl
from yade_geogrid.runs import direct_shear

from test_subballast import SMALL, SMALL_BOX

KAPPA = 2e4
LEVERS = direct_shear.ShearCase(grid="none", normal_stress_Pa=6.7e3, preset="quick", seed=4, distance_m=0.002,
                            velocity_m_s=0.2, checkpoint_mm=1.0, servo_integral_steps=100, stiffness_number=KAPPA,
                            mass_scaling=True, contact_damping_ratio=0.2)
PLAIN = dataclasses.replace(LEVERS, stiffness_number=None, mass_scaling=None, contact_damping_ratio=None)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = str(tmp_path_factory.mktemp("levers"))
    store = os.path.join(root, "samples")
    plain = direct_shear.run_shear(PLAIN, os.path.join(root, "plain"), preset=SMALL, geometry=SMALL_BOX, progress=False,
                               samples_dir=store)
    out = os.path.join(root, "levers")
    first = direct_shear.run_shear(LEVERS, out, preset=SMALL, geometry=SMALL_BOX, progress=False, samples_dir=store,
                               stop_after_m=0.001)
    state = RunFolder(out).read_state()
    # what the checkpoint holds, as the resumed run loads it
    sb.load_scene(os.path.join(out, "checkpoint.yade.gz"))
    resumed = scene_levers(state)
    summary = direct_shear.run_shear(LEVERS, out, preset=SMALL, geometry=SMALL_BOX, progress=False, samples_dir=store)
    return root, store, plain, first, state, resumed, summary


def scene_levers(state):
    """The levers as the current scene holds them."""
    grain = [m for m in O.materials if m.label == "grains"][0]
    kn = sorted({round(i.phys.linearKn, 6) for i in O.interactions if i.isReal
                 and O.bodies[i.id1].isClumpMember and O.bodies[i.id2].isClumpMember})
    tw = [e for e in O.engines if isinstance(e, TrueWeight)]
    return dict(grain_contact_kn=kn, damping=grain.normalDampingRatio, true_weight=len(tw[0].ids) if tw else 0)


def test_tests_differing_in_levers_shear_the_same_prepared_sample(runs):
    root, store, plain, first, state, resumed, summary = runs
    assert state.sample_from_store == os.path.join(store, direct_shear.sample_key(LEVERS, SMALL))
    with open(os.path.join(root, "plain", "prepared.yade.gz"), "rb") as a, \
            open(os.path.join(root, "levers", "prepared.yade.gz"), "rb") as b:
        assert a.read() == b.read()
    assert plain["levers"]["stiffness_number"] is None and not plain["levers"]["small_grain_mass_scaling"]


def test_stiffness_number_sets_every_grain_contact(runs):
    root, store, plain, first, state, resumed, summary = runs
    lev = summary["levers"]
    d50 = state.d50_m
    # kappa x sigma_n x d50 for a grain-grain contact, to rounding
    assert lev["grain_contact_kn_N_m"] == pytest.approx(KAPPA * 6.7e3 * d50, rel=1e-12)
    assert lev["stiffness_number_at_normal_stress"] == pytest.approx(KAPPA, rel=1e-12)
    assert resumed["grain_contact_kn"] and all(k == pytest.approx(KAPPA * 6.7e3 * d50, rel=1e-9)
                                               for k in resumed["grain_contact_kn"])
    # without the lever, the preset's factor on Table 3 at every normal stress
    assert plain["levers"]["stiffness_factor"] == SMALL.stiffness_factor


def test_a_resumed_test_goes_on_with_its_levers(runs):
    root, store, plain, first, state, resumed, summary = runs
    assert first is None and summary is not None
    assert resumed["damping"] == pytest.approx(0.2) and resumed["true_weight"] == summary["levers"]["mass_scaled_grains"] > 0
    assert summary["levers"]["contact_damping_ratio"] == pytest.approx(0.2)


def test_mass_scaling_of_the_finer_grains_only(runs):
    root, store, plain, first, state, resumed, summary = runs
    lev = summary["levers"]
    finer = [d for d in state.sizes_m if d < state.d50_m]
    assert lev["mass_scaled_grains"] == len(finer)
    # d50 passes half the mass: the scaled grains are about half the sample's mass (the
    # sample follows its curve within a few %, test_subballast)
    assert lev["mass_scaled_share_of_mass"] == pytest.approx(0.5, abs=0.05)
    assert lev["max_mass_scale"] == pytest.approx(max((state.d50_m / d) ** 3 for d in finer), rel=1e-12)


def test_shear_band_is_the_sample_height_when_10_d50_exceed_it(runs):
    root, store, plain, first, state, resumed, summary = runs
    h = state.sample["sample_height_m"]
    assert summary["shear_band_m"] == pytest.approx(min(10 * state.d50_m, h))
    assert summary["max_inertial_number"] == pytest.approx(
        shearing.inertial_number(0.2, state.d50_m, state.density_kg_m3, 6.7e3,
                           band_thickness_d50=summary["shear_band_m"] / state.d50_m), rel=1e-9)


def test_true_weight_keeps_a_scaled_grain_at_its_true_weight():
    # a clump of two spheres resting on a fixed box, its mass and inertia x 8: at rest the
    # box carries the true weight, and in free fall the clump accelerates at g / 8
    mat = O.materials.append(materials.make_material(materials.SUBBALLAST.replace(kn_N_m=1e6, ks_N_m=5e5)))
    O.bodies.append(utils.box((0, 0, -1e-3), (0.05, 0.05, 1e-3), fixed=True, material=mat))
    c, _ = O.bodies.appendClumped([utils.sphere((0, 0, 5e-3), 5e-3, material=mat),
                                   utils.sphere((4e-3, 0, 5e-3), 5e-3, material=mat)])
    O.engines = bonds.engines(damping=0.7, gravity=(0, 0, -9.81))
    true_mass = O.bodies[c].state.mass
    info = levers.scale_small_grain_masses([c], [0.005], 0.010)
    assert info["mass_scaled_grains"] == 1 and info["max_mass_scale"] == pytest.approx(8.0)
    assert O.bodies[c].state.mass == pytest.approx(8 * true_mass)
    O.dt = 1e-5
    O.run(20000, True)
    fz = O.forces.f(0)[2]
    assert -fz == pytest.approx(true_mass * 9.81, rel=1e-3)   # at rest: the box carries m_true g
    assert levers.true_masses() == pytest.approx({c: true_mass})
    O.bodies.erase(0)   # free fall, undamped
    bonds.labelled("newton").damping = 0.0
    v0 = O.bodies[c].state.vel[2]
    O.run(100, True)
    a = (O.bodies[c].state.vel[2] - v0) / (100 * O.dt)
    assert a == pytest.approx(-9.81 / 8, rel=1e-6)
    with pytest.raises(RuntimeError, match="scaled already"):
        levers.scale_small_grain_masses([c], [0.005], 0.010)


def test_stiffness_number_factor_and_bad_levers():
    p = dataclasses.replace(SMALL, stiffness_number=1e4)
    d50 = p.curve.size_at(50) / 1000
    for s in (6.7e3, 45e3):
        assert sbl.contact_stiffness_factor(p, s) * p.params.kn_N_m / 2 == pytest.approx(1e4 * s * d50, rel=1e-12)
    with pytest.raises(ValueError, match="stiffness_number = -1"):
        dataclasses.replace(SMALL, stiffness_number=-1.0)
    with pytest.raises(ValueError, match="contact_damping_ratio = 1.5"):
        dataclasses.replace(SMALL, contact_damping_ratio=1.5)
    with pytest.raises(ValueError, match="stiffness number = 0"):
        direct_shear.ShearCase(stiffness_number=0.0)
    with pytest.raises(ValueError, match="inertial number = 2"):
        direct_shear.ShearCase(inertial_number=2.0)


def test_a_mass_scaled_grid_weighs_its_true_weight():
    # three bonded grid spheres on a fixed box, their mass x 40 (the TG3 sheet's scale in the
    # quick box): at rest the box carries their true weight, and the grid's weight engine is
    # a TrueWeight over the grid's spheres alone
    from yade_geogrid.procedures import grids
    grid = O.materials.append(materials.make_material(materials.GEOGRID))
    r = 1e-3
    ids = [O.bodies.append(utils.sphere((2 * r * k, 0, r), r, material=grid)) for k in range(3)]
    O.bodies.append(utils.box((2 * r, 0, -1e-3), (0.01, 0.01, 1e-3), fixed=True, material=grid))
    O.engines = bonds.engines(damping=0.7, gravity=(0, 0, -9.81))
    bonds.bond_all()
    true = sum(O.bodies[i].state.mass for i in ids)
    grids.scale_grid_mass(ids, 40.0)
    assert sum(O.bodies[i].state.mass for i in ids) == pytest.approx(40 * true, rel=1e-12)
    w = [e for e in O.engines if getattr(e, "label", "") == grids.GRID_WEIGHT_LABEL]
    assert len(w) == 1 and isinstance(w[0], TrueWeight) and list(w[0].ids) == ids
    O.dt = 2e-6
    O.run(20000, True)
    assert -O.forces.f(len(O.bodies) - 1)[2] == pytest.approx(true * 9.81, rel=1e-3)
    grids.scale_grid_mass(ids, 1.0)   # scale 1: the true masses, no weight engine
    assert not [e for e in O.engines if getattr(e, "label", "") == grids.GRID_WEIGHT_LABEL]


def test_a_stiffness_number_stiffer_than_table_3_is_refused_before_any_step(tmp_path):
    case = dataclasses.replace(LEVERS, stiffness_number=1e9)
    with pytest.raises(ValueError, match=r"stiffness number 1000000000.0 at 6700.0 Pa asks for .* expected at most 1 x"):
        direct_shear.run_shear(case, str(tmp_path / "run"), preset=SMALL, geometry=SMALL_BOX, progress=False)
    assert not os.path.exists(str(tmp_path / "run" / "prepared.yade.gz"))


def test_a_presets_levers_act_in_its_preparation_and_a_case_can_undo_its_mass_scaling(tmp_path):
    # a preset with a stiffness number and the mass scaling prepares with them: its sample
    # (a store entry of its own) holds the stiffness number's contacts at the compaction
    # stress and the finer grains' scaled masses with their TrueWeight engine; a test that
    # keeps the preset's scaling carries it over, one that turns it off gets true masses back
    p = dataclasses.replace(SMALL, stiffness_number=KAPPA, small_grain_mass_scaling=True)
    store = str(tmp_path / "samples")
    keep = dataclasses.replace(PLAIN, distance_m=0.001)
    off = dataclasses.replace(keep, mass_scaling=False)
    assert direct_shear.sample_key(keep, p) == direct_shear.sample_key(off, p) == f"small_none_s4_k{KAPPA:g}_ms"
    assert direct_shear.sample_key(keep, SMALL) == "small_none_s4"
    kept = direct_shear.run_shear(keep, str(tmp_path / "keep"), preset=p, geometry=SMALL_BOX, progress=False,
                              samples_dir=store)
    sample = kept["sample"]
    assert sample["small_grain_mass_scaling"] and sample["mass_scaled_grains"] > 0
    assert kept["levers"]["mass_scaled_grains"] == sample["mass_scaled_grains"]
    d50 = p.curve.size_at(50) / 1000
    assert sample["stiffness_factor"] * p.params.kn_N_m / 2 == pytest.approx(KAPPA * p.compaction_stress_Pa * d50,
                                                                            rel=1e-12)
    sb.load_scene(str(tmp_path / "keep" / "prepared.yade.gz"))
    tw = levers.small_grain_true_weight()
    assert tw is not None and len(tw.ids) == sample["mass_scaled_grains"]
    state = RunFolder(str(tmp_path / "keep")).read_state()
    sizes = dict(zip(state.clump_ids, state.sizes_m))
    for c, m in zip(tw.ids, tw.trueMasses):
        assert O.bodies[c].state.mass == pytest.approx(m * (d50 / sizes[c]) ** 3, rel=1e-12)
    true = dict(zip(tw.ids, tw.trueMasses))
    # the kept test's scene (its last checkpoint): scaled masses, one TrueWeight
    sb.load_scene(str(tmp_path / "keep" / "checkpoint.yade.gz"))
    assert sum(1 for e in O.engines if isinstance(e, TrueWeight)) == 1
    assert all(O.bodies[c].state.mass > true[c] for c in true)
    undone = direct_shear.run_shear(off, str(tmp_path / "off"), preset=p, geometry=SMALL_BOX, progress=False,
                                samples_dir=store)
    assert undone["levers"]["mass_scaling_undone_grains"] == len(true) and not undone["levers"]["small_grain_mass_scaling"]
    sb.load_scene(str(tmp_path / "off" / "checkpoint.yade.gz"))
    assert not [e for e in O.engines if isinstance(e, TrueWeight)]
    assert all(O.bodies[c].state.mass == pytest.approx(m, rel=1e-12) for c, m in true.items())


def _sheet_beside_grains(sheet_mass_scale):
    """A bonded 6 x 6 sheet on a fixed box with four grains beside it, after 3000 steps from
    O.dt = 1e-7 under a GlobalStiffnessTimeStepper (safety 0.8, updated every 50 steps). With
    a mass scale the sheet is dynamic and its step caps the time step, as in a prepared sample;
    with None it is held still, as through the preparation's soft stages, and the step is
    still growing from 1e-7 s at the stepper's 5 % per update. Returns the sheet's ids."""
    from yade.wrapper import GlobalStiffnessTimeStepper
    from yade_geogrid.procedures import grids
    grid = O.materials.append(materials.make_material(materials.GEOGRID))
    grain = O.materials.append(materials.make_material(materials.SUBBALLAST.replace(kn_N_m=1e7, ks_N_m=5e6)))
    r, R = 1e-3, 4e-3
    ids = [O.bodies.append(utils.sphere((2 * r * i, 2 * r * j, r), r, material=grid)) for i in range(6) for j in range(6)]
    O.bodies.append(utils.box((5 * r, 5 * r, -1e-3), (0.02, 0.02, 1e-3), fixed=True, material=grain))
    for i in range(2):
        for j in range(2):
            O.bodies.append(utils.sphere((16 * r + 3 * R * i, 3 * R * j, R - 2e-9), R, material=grain))
    eng = bonds.engines(damping=0.7, gravity=(0, 0, -9.81))
    eng.insert(3, GlobalStiffnessTimeStepper(timestepSafetyCoefficient=0.8, timeStepUpdateInterval=50, label="timestepper"))
    O.engines = eng
    bonds.bond_all()
    if sheet_mass_scale is None:
        for i in ids:
            O.bodies[i].dynamic = False
    else:
        grids.scale_grid_mass(ids, sheet_mass_scale)
        grids.refresh_timestep(ids)
    O.dt = 1e-7
    if sheet_mass_scale is None:   # the step grows from 1e-7 s by the stepper's 5 % per update
        bonds.labelled("timestepper").previousDt = O.dt
    O.run(3000, True)   # the grains rest on the box (overlap about their weight / kn)
    return ids


def _converged_grains_step(ids):
    """The reference for the grains' step: the time stepper left to converge over 200 steps,
    updated every step, with the sheet held (left so) and no cap."""
    import math
    ts = bonds.labelled("timestepper")
    for i in ids:
        O.bodies[i].dynamic = False
    ts.maxDt, ts.timeStepUpdateInterval = math.inf, 1
    O.run(200, True)
    return O.dt


def test_the_grids_mass_cap_follows_the_grains_step_after_the_stiffness_changed():
    # the sheet's mass scaled so that its step caps the time step, as a prepared sample holds
    # it; then the contacts 100 x softer, as a stiffness number does before the consolidation.
    # The grains' step is then about 10 x the old cap, and cap_grid_mass must measure it (not
    # the old cap raised by the time stepper's 5 % per update) and scale the sheet's mass to match.
    from yade_geogrid.procedures import grids
    ids = _sheet_beside_grains(sheet_mass_scale=2.0)
    old = O.dt
    assert old == pytest.approx(grids.bonded_timestep(ids, 0.8), rel=1e-9)
    levers.scale_contact_stiffness(0.01)
    got = grids.cap_grid_mass(ids)
    assert all(O.bodies[i].dynamic for i in ids)
    cap = grids.bonded_timestep(ids, 0.8)
    reference = _converged_grains_step(ids)
    assert reference > 5 * old   # softer contacts: a longer step for the grains
    # 2 %: the stepper's step after two updates against after 200, the grains barely moving
    assert got["grains_timestep_s"] == pytest.approx(reference, rel=0.02)
    assert got["grid_mass_scale"] == pytest.approx((got["grains_timestep_s"] / got["grid_true_timestep_s"]) ** 2, rel=1e-9)
    assert got["grid_mass_scale"] > 10
    assert cap == pytest.approx(got["grains_timestep_s"], rel=1e-9)


def test_the_grids_release_measures_the_grains_step_afresh():
    # the sheet held still through the soft stages while the time step is still growing by the
    # stepper's 5 % per update (from 1e-7 s: 1.05^60 after 3000 steps, still far below the
    # grains' step); the release must scale the sheet for the grains' own step, not for the
    # step the stepper has reached
    from types import SimpleNamespace
    from yade_geogrid.procedures import grids, stages
    ids = _sheet_beside_grains(sheet_mass_scale=None)
    before = O.dt
    run = SimpleNamespace(grid=SimpleNamespace(grid=SimpleNamespace(ids=ids), secured=[]),
                          preset=SimpleNamespace(grid_mass_scale=None))
    got = stages.release_grid(run)
    assert all(O.bodies[i].dynamic for i in ids)
    assert got.timestep_after_release_s == pytest.approx(grids.bonded_timestep(ids, 0.8), rel=1e-9)
    assert got.grid_mass_scale == pytest.approx((got.grains_timestep_s / got.grid_true_timestep_s) ** 2, rel=1e-9)
    reference = _converged_grains_step(ids)
    assert reference > 2 * before
    assert got.grains_timestep_s == pytest.approx(reference, rel=0.02)   # as for the mass cap above
