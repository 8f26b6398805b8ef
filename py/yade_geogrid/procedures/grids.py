"""Geogrids in a YADE scene: a sheet (sheets.build_sheet) as spheres bonded by parallel bonds,
the saved calibration of their bond stiffness, the critical step and mass cap of the bonded
spheres, and the sheet installed in the shear box.
"""
import math
from dataclasses import dataclass
from typing import Tuple

import numpy as np

from .. import DATA_DIR
from ..scene.masks import GRID_GROUP_MASK, GRID_MASK, MOVING_WALL_MASK  # noqa: F401  (the bodies' groupMasks)
from ..geometry.sheets import GridSheet, GridSpec, build_sheet, grid, measure_apertures, n_components


# ---------------------------------------------------------------- calibrated stiffness
CALIBRATION_FILE = "grid_calibration.json"
CALIBRATION_ENV = "GEOGRID_CALIBRATION"


def calibration_path():
    """The calibration file the grid builders read: $GEOGRID_CALIBRATION when set (one that
    `scripts/geogrid calibrate --save PATH` wrote), else the package's own
    (data/grid_calibration.json)."""
    import os
    return os.environ.get(CALIBRATION_ENV) or os.path.join(DATA_DIR, CALIBRATION_FILE)


def calibrated_parameters(name, path=None):
    """Table 2's parameters with the bond stiffnesses of the saved calibration of grid `name`
    in `path` (default calibration_path()). FileNotFoundError/KeyError with the command to run
    when there is none."""
    import json
    import os
    from ..scene import materials
    spec = grid(name)
    path = path or calibration_path()
    todo = f"run `scripts/geogrid calibrate --grid {spec.name} --save {path}`"
    if not os.path.exists(path):
        raise FileNotFoundError(f"{path} not found: {todo}")
    with open(path) as fh:
        data = json.load(fh)
    if spec.name not in data:
        raise KeyError(f"grid {spec.name} is not calibrated in {path}: {todo}")
    c = data[spec.name]
    return materials.GEOGRID.replace(pb_kn_Pa_m=c["pb_kn_Pa_m"], pb_ks_Pa_m=c["pb_ks_Pa_m"])


def materials_for(name, uncalibrated=False):
    """Parameters of grid `name`: Table 2's as they are (uncalibrated) or with the saved
    calibrated bond stiffness."""
    from ..scene import materials
    grid(name)
    return materials.GEOGRID if uncalibrated else calibrated_parameters(name)


# ---------------------------------------------------------------- the sheet in a scene
@dataclass
class GridBodies:
    """Bodies of a sheet in the scene."""
    spec: GridSpec
    ids: list
    material: int
    z_m: float

    def positions(self):
        from yade import O
        return np.array([tuple(O.bodies[i].state.pos) for i in self.ids])


def add_sheet(sheet: GridSheet, z_m, params=None, offset_m=(0.0, 0.0), label=None):
    """Append the sheet's spheres to the current scene, centres at height z_m [m], shifted by
    offset_m in plan, with groupMask GRID_GROUP_MASK. params: a
    materials.LinearBondParameters (default: Table 2 with the saved calibrated stiffness).
    The spheres are not bonded yet: call bond_sheet() once the engines are set."""
    from yade import O, utils
    from ..scene import materials
    params = params or calibrated_parameters(sheet.spec.name)
    mat = O.materials.append(materials.make_material(params, label=label or f"grid-{sheet.spec.name}"))
    ids = []
    for (x, y, _), r in zip(sheet.centres, sheet.radii):
        b = utils.sphere((x + offset_m[0], y + offset_m[1], z_m), float(r), material=mat)
        b.groupMask = GRID_GROUP_MASK
        ids.append(O.bodies.append(b))
    return GridBodies(sheet.spec, ids, mat, z_m)


def bond_sheet(grid_bodies: GridBodies, gap_factor=1.001):
    """Bond every pair of touching or overlapping grid spheres (bonds.bond_all: one step with
    setBondsNow; only the grid's material has a bond stiffness, so nothing else bonds).
    Returns the number of bonds; RuntimeError if the bonded sheet falls in pieces."""
    from yade import O
    from ..scene import bonds
    n = bonds.bond_all(gap_factor=gap_factor)
    ids = set(grid_bodies.ids)
    index = {b: k for k, b in enumerate(grid_bodies.ids)}
    pairs = np.array([(index[i.id1], index[i.id2]) for i in O.interactions
                      if i.isReal and i.id1 in ids and i.id2 in ids and i.phys.pbState == 3]).reshape(-1, 2)
    parts = n_components(len(grid_bodies.ids), pairs)
    if parts != 1:
        raise RuntimeError(f"the bonded {grid_bodies.spec.name} sheet has {parts} separate pieces: expected one")
    refresh_timestep(grid_bodies.ids)
    return n


def bonded_timestep(ids, safety=0.8):
    """Critical time step of the bonded spheres `ids` [s], by the formula of YADE's
    GlobalStiffnessTimeStepper (sqrt(2) x safety x sqrt(min(m / K, I / K_rot)), with each
    body's stiffness summed over its bonds). That time stepper skips contacts that carry no
    force, so it does not see a freshly bonded, stress-free sheet at all."""
    from yade import O
    ids = set(ids)
    k, kr = {}, {}
    for i in O.interactions:
        if not (i.isReal and getattr(i.phys, "pbState", 0) == 3 and i.id1 in ids and i.id2 in ids):
            continue
        for b, r in ((i.id1, i.geom.refR1), (i.id2, i.geom.refR2)):
            k[b] = k.get(b, 0.0) + max(i.phys.kn, i.phys.ks)
            kr[b] = kr.get(b, 0.0) + i.phys.ks * r * r + max(i.phys.kr, i.phys.ktw)
    dt = math.inf
    for b in k:
        st = O.bodies[b].state
        dt = min(dt, st.mass / k[b], min(st.inertia) / kr[b])
    return 1.41044 * safety * math.sqrt(dt)


def grains_timestep(ids):
    """The grains' critical time step: the scene's GlobalStiffnessTimeStepper computed afresh
    over two steps with the grid spheres `ids` held (not dynamic, so that the stepper leaves
    them out), without the grid's cap (maxDt) and without the stepper's limit on how fast the
    step may grow (at most 5 % per update from previousDt, which would measure the old step x
    1.1025 instead). The spheres' dynamic flag and blocked DOFs, the cap and the update
    interval are restored; O.dt is left at the measured step (s)."""
    from yade import O
    from ..scene import bonds
    ts = bonds.engines_of("GlobalStiffnessTimeStepper")
    if not ts:
        raise RuntimeError("grains_timestep: no GlobalStiffnessTimeStepper in O.engines to take the grains' time step from")
    ts = ts[0]
    held = {i: (O.bodies[i].dynamic, O.bodies[i].state.blockedDOFs) for i in ids}
    for i in ids:
        O.bodies[i].dynamic = False
    cap, every = ts.maxDt, ts.timeStepUpdateInterval
    ts.maxDt, ts.timeStepUpdateInterval, ts.previousDt = math.inf, 1, math.inf
    O.run(2, True)
    ts.maxDt, ts.timeStepUpdateInterval = cap, every
    for i, (dynamic, dofs) in held.items():
        O.bodies[i].dynamic = dynamic
        O.bodies[i].state.blockedDOFs = dofs
    return O.dt


def cap_grid_mass(ids):
    """Set the grid's mass scale anew for the grains' present time step (after the contact
    stiffness or the grains' masses changed): the grains' step (grains_timestep), then the
    sheet's mass scaled by max(1, (dt_grains / dt_grid)^2), dt_grid its true critical step, its
    weight kept true (scale_grid_mass), and the time step capped at the sheet's
    (refresh_timestep). Returns the figures for the run's summary."""
    from ..scene import bonds
    dt_grains = grains_timestep(ids)
    scale_grid_mass(ids, 1.0)
    dt_grid = bonded_timestep(ids, bonds.engines_of("GlobalStiffnessTimeStepper")[0].timestepSafetyCoefficient)
    scale = max(1.0, (dt_grains / dt_grid) ** 2)
    scale_grid_mass(ids, scale)
    refresh_timestep(ids)
    return dict(grid_mass_scale=scale, grains_timestep_s=dt_grains, grid_true_timestep_s=dt_grid)


def refresh_timestep(ids):
    """Cap the scene's time step at the bonded spheres' critical one (bonded_timestep, for
    their current masses): as the maxDt of its GlobalStiffnessTimeStepper when there is one
    (replacing an earlier cap), else directly on O.dt."""
    from yade import O
    from ..scene import bonds
    ts = bonds.engines_of("GlobalStiffnessTimeStepper")
    cap = bonded_timestep(ids, ts[0].timestepSafetyCoefficient if ts else 0.8)
    if ts:
        ts[0].maxDt = cap
    O.dt = min(O.dt, cap)
    return O.dt


GRID_WEIGHT_LABEL = "gridWeight"


def scale_grid_mass(ids, scale):
    """Set the mass and inertia of the grid spheres `ids` to `scale` (>= 1) x their true values
    (density x 4/3 pi r^3, 2/5 m r^2): mass scaling of the light sheet only, which raises its
    critical time step by sqrt(scale). Their weight stays the true one: for scale > 1 a
    TrueWeight engine labelled gridWeight over the grid's spheres, placed before
    NewtonIntegrator, adds (m_true - m) x NewtonIntegrator.gravity to each (scale 1 removes
    it; it replaces a GravityEngine of that label, which visited every body of the scene for
    the grid's mask bit). Call refresh_timestep afterwards."""
    from yade import O
    from yade.wrapper import NewtonIntegrator, TrueWeight
    if not scale >= 1:
        raise ValueError(f"grid mass scale = {scale} is invalid: expected a factor >= 1")
    true = []
    for i in ids:
        b = O.bodies[i]
        r = b.shape.radius
        m = b.material.density * 4.0 / 3.0 * math.pi * r ** 3
        true.append(m)
        b.state.mass = scale * m
        b.state.inertia = (0.4 * scale * m * r * r,) * 3
    eng = [e for e in O.engines if getattr(e, "label", "") != GRID_WEIGHT_LABEL]
    if scale > 1:
        newton = [k for k, e in enumerate(eng) if isinstance(e, NewtonIntegrator)]
        if not newton:
            raise RuntimeError("scale_grid_mass: no NewtonIntegrator in O.engines to take the gravity from")
        eng.insert(newton[0], TrueWeight(ids=list(ids), trueMasses=true, gravity=eng[newton[0]].gravity,
                                         label=GRID_WEIGHT_LABEL))
    O.engines = eng


@dataclass
class Installation:
    """A grid at the shear plane of a box, with its temporary guard walls."""
    grid: GridBodies
    guards: list            # body ids of the two temporary walls (empty once removed)
    secured: list           # ids of the grid spheres held at the walls
    slab_m: Tuple[float, float]   # z range kept free of grains while the guards are in
    n_bonds: int = 0

    def remove_guards(self):
        """Erase the temporary walls (before shearing; §3.4 step 3)."""
        from yade import O
        for i in self.guards:
            O.bodies.erase(i)
        self.guards = []


SECURE_MODES = ("walls", "none")
SECURED_DOFS = "xy"      # what secure="walls" blocks of the spheres at the walls


def install_in_box(box, name, params=None, secure="walls", secure_margin_m=0.004, guard_gap_m=5e-5,
                   guard_thickness_m=2e-4, sheet=None):
    """Place grid `name` at the shear plane of the box (§3.4 step 3), bond it, and put the two
    temporary rigid walls just above and below it.

    secure         'walls': the grid spheres within secure_margin_m of the box's side walls
                   have their horizontal translations blocked (the sheet's ends are held by
                   the walls, as a grid clamped to the box, yet free to settle vertically
                   with the layer beneath: a sheet pinned at a fixed height would carry the
                   upper layer as a drum, over an unloaded lower layer), 'none': the sheet is
                   free.
    guard_gap_m    clear gap between the grid's spheres and each guard wall [m] (0.05 mm) and
    guard_thickness_m  their thickness (0.2 mm): the guards hold the grains just off the
                   grid, so that once they are removed the layers close in by a fraction of
                   a millimetre (a wider slab leaves the upper layer to fall onto the grid
                   and the grid to sag onto the lower one, which at the bonded grid's time
                   step costs many thousands of steps).
    sheet          a GridSheet (default: build_sheet of the box's plan).
    The grid lies across the gap between the two halves, held by the fixed half: the moving
    half's walls are given groupMask MOVING_WALL_MASK, so that they slide past the sheet's
    ends instead of ploughing into them. Grains then need that bit in their groupMask to
    touch those walls: subballast's grains have it (GRAIN_MASK), and the bodies already in
    the scene other than walls get it here; a body added later with YADE's default mask 1
    would pass through the moving half's walls.
    Returns an Installation (call remove_guards() before shearing)."""
    from yade import O, utils
    spec = grid(name)
    if secure not in SECURE_MODES:
        raise ValueError(f"secure = {secure!r} is invalid: expected one of {', '.join(SECURE_MODES)}")
    for k, v in (("secure_margin_m", secure_margin_m), ("guard_gap_m", guard_gap_m), ("guard_thickness_m", guard_thickness_m)):
        if not v > 0:
            raise ValueError(f"{k} = {v} is invalid: expected a value > 0")
    g = box.geometry
    sheet = sheet or build_sheet(spec, g.length_m * 1000, g.width_m * 1000)
    z = g.shear_plane_z_m
    gb = add_sheet(sheet, z, params)
    if not O.engines:
        raise ValueError("the scene has no engines: set them (shearbox.engines) before installing a grid")
    n_bonds = bond_sheet(gb)
    half = float(sheet.radii.max())
    lo, hi = z - half - guard_gap_m, z + half + guard_gap_m
    mat = O.bodies[box.lower[0]].material
    guards = []
    for z0, z1 in ((lo - guard_thickness_m, lo), (hi, hi + guard_thickness_m)):
        guards.append(O.bodies.append(utils.box(center=(g.length_m / 2, g.width_m / 2, (z0 + z1) / 2),
                                                extents=(g.length_m / 2, g.width_m / 2, (z1 - z0) / 2),
                                                fixed=True, material=mat)))
    for i in box.moving:
        O.bodies[i].groupMask = MOVING_WALL_MASK
    walls = set(box.lower) | set(box.upper) | {box.plate} | set(guards)
    for b in O.bodies:
        if b is not None and b.id not in walls and not b.groupMask & GRID_MASK:
            b.groupMask |= MOVING_WALL_MASK
    secured = []
    if secure == "walls":
        for i in gb.ids:
            x, y, _ = O.bodies[i].state.pos
            r = O.bodies[i].shape.radius
            if min(x, g.length_m - x, y, g.width_m - y) - r < secure_margin_m:
                O.bodies[i].state.blockedDOFs = SECURED_DOFS
                O.bodies[i].state.vel = (0, 0, 0)     # blocked DOFs keep their velocity
                secured.append(i)
    box.anchors = secured       # the fixed half holds them: their reaction is part of its own
    return Installation(gb, guards, secured, (lo - guard_thickness_m, hi + guard_thickness_m), n_bonds)


def grid_summary(sheet: GridSheet, n_bonds):
    """The figures `scripts/geogrid grid` writes: counts, apertures, open area, against Table 1."""
    spec = sheet.spec
    ap = measure_apertures(sheet).as_dict()
    return dict(grid=spec.name, structure=spec.structure, n_spheres=sheet.n_spheres, n_bonds=int(n_bonds),
                paper_spheres=spec.paper_spheres, sphere_count_ratio=sheet.n_spheres / spec.paper_spheres,
                open_area_percent=ap["open_area_percent"], target_open_area_percent=spec.open_area_percent,
                aperture_mm=ap["aperture_mm"], aperture_min_mm=ap["aperture_min_mm"], aperture_max_mm=ap["aperture_max_mm"],
                aperture_span_x_mm=ap["span_x_mm"], aperture_span_y_mm=ap["span_y_mm"],
                target_aperture_mm=spec.aperture_mm, n_apertures=ap["n_apertures"],
                pitch_mm=spec.pitch_mm, rib_width_mm=spec.rib_width_mm,
                sphere_diameter_min_mm=float(2000 * sheet.radii.min()), sphere_diameter_max_mm=float(2000 * sheet.radii.max()),
                sheet_mm=[1000 * e for e in sheet.extent_m], rows=spec.rows, spacing=spec.spacing)
