"""Geogrids BG1, BG2 and TG3 as bonded spheres: their geometry, the measured open area and
apertures of a built sheet, and the sheet in a YADE scene.

Geometry (methods brief Table 1 and §3.2; Ngo et al. 2017). The aperture a and the open
area OA fix the pitch p of the rib centrelines and the rib width w:
- biaxial (BG1, BG2): square apertures, OA = (a / p)^2, so p = a / sqrt(OA), w = p - a
  (BG1: p = 45.03 mm, w = 5.03 mm; BG2: p = 70.92 mm, w = 5.92 mm);
- triaxial (TG3): three families of ribs at 0, 60 and 120 degrees through the nodes of a
  triangular lattice of side p; every aperture is an equilateral triangle of side a (the
  "largest 37 mm"), inset w/2 from the centreline triangle, so OA = (a / p)^2 again and
  w = (p - a) / sqrt(3) (p = 45.63 mm, w = 4.98 mm).
MD ribs (machine direction) run along x, the shear direction; for TG3 one family runs
along x.

Spheres (this package's discretisation; the paper gives only the diameter range 1.5-3 mm,
"larger spheres at junctions, smaller at rib centres", and the counts):
- a rib is `rows` parallel rows of spheres across its width, the outer rows' surfaces on
  the rib edges; the rib-centre diameter is the rib thickness of Table 1 brought into
  1.5-3 mm (BG's 1.3 mm CMD ribs become 1.5 mm spheres);
- along a rib the diameter grows linearly from the rib-centre value to
  `junction_diameter_mm` (3 mm) at the node over the taper length `taper_pitch` x p from
  the node, and the spheres follow each other at a centre spacing of `spacing` x their
  diameter (overlapping, so the rib has no holes); where ribs cross, the spheres of the
  MD (first) family are kept and the others stop at its edge;
- `rows` and `spacing` per grid are chosen so that the total count is close to the paper's
  (BG1 13,248; BG2 7,170; TG3 15,804) for the sheet of the 300 x 300 mm box; the grids
  module prints the achieved counts (GridSheet.n_spheres).
The sphere centres lie in one plane (z = 0 of the sheet frame); the sheet's thickness is
that of its spheres.

Open area and apertures are measured from a built sheet (measure_apertures): the plan view
of the spheres (their discs) is rasterised at 0.1 mm, each enclosed opening not touching
the sheet's edge is an aperture; its size is the side of the square (BG) or equilateral
triangle (TG) of the same area, and the open area is the apertures' total area over that
of their unit cells (p^2 for BG, sqrt(3)/4 p^2 for TG).
"""
import math
from dataclasses import dataclass
from typing import Tuple

import numpy as np


from .masks import GRID_GROUP_MASK, GRID_MASK, MOVING_WALL_MASK  # noqa: F401  (the bodies' groupMasks)
MIN_DIAMETER_MM = 1.5
MAX_DIAMETER_MM = 3.0


@dataclass(frozen=True)
class GridSpec:
    """One geogrid: Table 1's properties and this package's sphere discretisation."""
    name: str
    structure: str                    # "biaxial" or "triaxial"
    aperture_mm: float                # square side (BG) or triangle side (TG)
    open_area_percent: float          # Table 1
    rib_thickness_md_mm: float
    rib_thickness_cmd_mm: float
    tension_5pct_kN_m: float          # Table 1, tensile strength at 5 % strain
    ultimate_kN_m: float              # Table 1, ultimate strength (MD = CMD)
    paper_spheres: int                # §3.2
    rows: int = 3                     # spheres across a rib
    spacing: float = 0.6              # centre spacing along a rib / local sphere diameter
    taper_pitch: float = 0.25         # length over which the diameter grows to the junction's, / pitch
    junction_diameter_mm: float = MAX_DIAMETER_MM

    def __post_init__(self):
        if self.structure not in ("biaxial", "triaxial"):
            raise ValueError(f"GridSpec.structure = {self.structure!r} is invalid: expected 'biaxial' or 'triaxial'")
        for k in ("aperture_mm", "rib_thickness_md_mm", "rib_thickness_cmd_mm", "spacing", "taper_pitch",
                  "junction_diameter_mm"):
            if not getattr(self, k) > 0:
                raise ValueError(f"GridSpec.{k} = {getattr(self, k)} is invalid: expected a value > 0")
        if not 0 < self.open_area_percent < 100:
            raise ValueError(f"GridSpec.open_area_percent = {self.open_area_percent} is invalid: expected 0-100")
        if not self.spacing < 1:
            raise ValueError(f"GridSpec.spacing = {self.spacing} is invalid: expected < 1 (overlapping spheres)")
        if self.rows < 1:
            raise ValueError(f"GridSpec.rows = {self.rows} is invalid: expected >= 1")

    @property
    def pitch_mm(self):
        return self.aperture_mm / math.sqrt(self.open_area_percent / 100)

    @property
    def rib_width_mm(self):
        gap = self.pitch_mm - self.aperture_mm
        return gap if self.structure == "biaxial" else gap / math.sqrt(3)

    @property
    def families(self):
        """(direction angle [rad], rib thickness [mm]) of each rib family, MD first."""
        if self.structure == "biaxial":
            return [(0.0, self.rib_thickness_md_mm), (math.pi / 2, self.rib_thickness_cmd_mm)]
        t = self.rib_thickness_md_mm
        return [(0.0, t), (math.pi / 3, t), (2 * math.pi / 3, t)]

    @property
    def cell_area_mm2(self):
        p = self.pitch_mm
        return p * p if self.structure == "biaxial" else math.sqrt(3) / 4 * p * p


GRIDS = {
    "BG1": GridSpec("BG1", "biaxial", 40.0, 78.9, 2.2, 1.3, 16.5, 30.0, 13248, rows=3, spacing=0.45),
    "BG2": GridSpec("BG2", "biaxial", 65.0, 84.01, 2.3, 1.3, 17.5, 30.0, 7170, rows=3, spacing=0.58),
    "TG3": GridSpec("TG3", "triaxial", 37.0, 65.74, 2.0, 2.0, 11.0, 19.0, 15804, rows=3, spacing=0.53),
}


def grid(name):
    """The GridSpec of a grid name; ValueError listing the valid names otherwise."""
    if name not in GRIDS:
        raise ValueError(f"grid {name!r} is unknown: expected one of {', '.join(sorted(GRIDS))}")
    return GRIDS[name]


def _rib_diameter_mm(thickness_mm):
    return min(max(thickness_mm, MIN_DIAMETER_MM), MAX_DIAMETER_MM)


@dataclass
class GridSheet:
    """Spheres of a sheet in its own frame [m]: centres (N, 3) with z = 0, radii (N,), the
    rib family of each sphere, and the lattice nodes (junction centres, (K, 2))."""
    spec: GridSpec
    centres: np.ndarray
    radii: np.ndarray
    family: np.ndarray
    nodes: np.ndarray
    extent_m: Tuple[float, float]

    @property
    def n_spheres(self):
        return len(self.radii)


def _nodes(spec, length_mm, width_mm, origin_mm=None):
    """Lattice nodes covering the sheet (and a pitch beyond), one of them at origin_mm
    (default: the sheet's middle)."""
    p = spec.pitch_mm
    cx, cy = (length_mm / 2, width_mm / 2) if origin_mm is None else origin_mm
    n = int(math.ceil(max(length_mm, width_mm) / p)) + 2
    pts = []
    for i in range(-n, n + 1):
        for j in range(-n, n + 1):
            if spec.structure == "biaxial":
                x, y = cx + i * p, cy + j * p
            else:
                x, y = cx + (i + 0.5 * j) * p, cy + j * p * math.sqrt(3) / 2
            if -p <= x <= length_mm + p and -p <= y <= width_mm + p:
                pts.append((x, y))
    return np.array(pts)


def _lines(spec, nodes, theta):
    """Distinct rib centrelines of a family: (point on line, unit direction)."""
    e = np.array([math.cos(theta), math.sin(theta)])
    nrm = np.array([-e[1], e[0]])
    offs = np.unique(np.round(nodes @ nrm, 6))
    return [(o * nrm, e) for o in offs]


def _clip(point, e, length_mm, width_mm, margin):
    """Parameter range [t0, t1] of point + t e inside [margin, L - margin] x [margin, W - margin]."""
    lo = np.array([margin, margin])
    hi = np.array([length_mm - margin, width_mm - margin])
    t0, t1 = -np.inf, np.inf
    for k in range(2):
        if abs(e[k]) < 1e-12:
            if not lo[k] <= point[k] <= hi[k]:
                return None
            continue
        a, b = (lo[k] - point[k]) / e[k], (hi[k] - point[k]) / e[k]
        t0, t1 = max(t0, min(a, b)), min(t1, max(a, b))
    return (t0, t1) if t1 > t0 else None


def build_sheet(spec: GridSpec, length_mm=300.0, width_mm=300.0, clearance_mm=0.5, origin_mm=None):
    """The spheres of a sheet of `length_mm` x `width_mm` (the box's inner plan by default),
    every sphere at least `clearance_mm` inside its edges, a junction at origin_mm (default:
    the sheet's middle). See the module doc."""
    if not (length_mm > 0 and width_mm > 0):
        raise ValueError(f"sheet size {length_mm} x {width_mm} mm is invalid: expected positive lengths")
    if not clearance_mm >= 0:
        raise ValueError(f"clearance_mm = {clearance_mm} is invalid: expected >= 0")
    p, w = spec.pitch_mm, spec.rib_width_mm
    dj = spec.junction_diameter_mm
    nodes = _nodes(spec, length_mm, width_mm, origin_mm)
    inside = (nodes[:, 0] >= 0) & (nodes[:, 0] <= length_mm) & (nodes[:, 1] >= 0) & (nodes[:, 1] <= width_mm)
    centres, radii, fam = [], [], []
    kept_strips = []  # (point, e, half width) of families already laid
    for f, (theta, thick) in enumerate(spec.families):
        d0 = _rib_diameter_mm(thick)
        lateral = np.linspace(-(w - d0) / 2, (w - d0) / 2, spec.rows) if spec.rows > 1 else np.array([0.0])
        for point, e in _lines(spec, nodes, theta):
            nrm = np.array([-e[1], e[0]])
            on_line = nodes[np.abs((nodes - point) @ nrm) < 1e-6]
            tn = np.sort((on_line - point) @ e)     # node positions along the line
            for off in lateral:
                q = point + off * nrm
                rng = _clip(q, e, length_mm, width_mm, clearance_mm + MIN_DIAMETER_MM / 2)
                if rng is None:
                    continue
                t = rng[0]
                while True:
                    dist = np.min(np.abs(tn - t)) if len(tn) else np.inf
                    grade = max(0.0, 1.0 - dist / (spec.taper_pitch * p))
                    d = d0 + (dj - d0) * grade
                    x = q + t * e
                    edge = min(x[0], length_mm - x[0], x[1], width_mm - x[1]) - clearance_mm
                    if edge < d / 2:   # shrink at the sheet's edge rather than cross it
                        d = 2 * edge
                    if t > rng[1] + 1e-9:
                        break
                    covered = any(abs((x - sp) @ np.array([-se[1], se[0]])) < hw for sp, se, hw in kept_strips)
                    if not covered:
                        centres.append((x[0], x[1], 0.0))
                        radii.append(d / 2)
                        fam.append(f)
                    t += spec.spacing * d
        kept_strips.extend((pt, e, w / 2) for pt, e in _lines(spec, nodes, theta))
    c = np.array(centres) / 1000
    r = np.array(radii) / 1000
    fam = np.array(fam)
    # pieces of rib cut off by the sheet's corners that reach no junction are dropped
    keep = _largest_component(c, r)
    return GridSheet(spec, c[keep], r[keep], fam[keep], nodes[inside] / 1000, (length_mm / 1000, width_mm / 1000))


def neighbour_pairs(centres, radii, factor=1.0):
    """Pairs (i < j) whose surfaces touch or overlap: |xi - xj| <= factor (ri + rj)."""
    from scipy.spatial import cKDTree
    tree = cKDTree(centres)
    pairs = tree.query_pairs(2 * factor * radii.max(), output_type="ndarray")
    if len(pairs) == 0:
        return pairs
    d = np.linalg.norm(centres[pairs[:, 0]] - centres[pairs[:, 1]], axis=1)
    return pairs[d <= factor * (radii[pairs[:, 0]] + radii[pairs[:, 1]])]


def _components(n, pairs):
    """(number of connected components, component label of each vertex) of the graph of n
    vertices and the given edges."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    pairs = np.asarray(pairs).reshape(-1, 2)
    m = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    return connected_components(m, directed=False)


def _largest_component(centres, radii):
    _, lab = _components(len(radii), neighbour_pairs(centres, radii))
    return lab == np.argmax(np.bincount(lab))


def n_components(n, pairs):
    """Number of connected components of the graph of n vertices and the given edges."""
    return _components(n, pairs)[0] if n else 0


@dataclass
class ApertureReport:
    apertures_mm: np.ndarray         # equivalent size of each enclosed aperture [mm]
    spans_mm: np.ndarray             # BG: clear spans along x and y through each aperture's centroid [mm]
    open_area_percent: float
    n_apertures: int
    resolution_mm: float = 0.1

    def as_dict(self):
        a = self.apertures_mm
        return dict(n_apertures=self.n_apertures, open_area_percent=self.open_area_percent,
                    aperture_mm=float(np.median(a)) if len(a) else float("nan"),
                    aperture_min_mm=float(a.min()) if len(a) else float("nan"),
                    aperture_max_mm=float(a.max()) if len(a) else float("nan"),
                    span_x_mm=float(np.median(self.spans_mm[:, 0])) if len(self.spans_mm) else float("nan"),
                    span_y_mm=float(np.median(self.spans_mm[:, 1])) if len(self.spans_mm) else float("nan"))


def measure_apertures(sheet: GridSheet, resolution_mm=0.1):
    """Apertures and open area measured from the sheet's plan view (see the module doc)."""
    from scipy import ndimage
    L, W = (e * 1000 for e in sheet.extent_m)
    nx, ny = int(round(L / resolution_mm)), int(round(W / resolution_mm))
    solid = np.zeros((nx, ny), dtype=bool)
    c = sheet.centres[:, :2] * 1000
    r = sheet.radii * 1000
    for (x, y), rr in zip(c, r):
        i0, i1 = int((x - rr) / resolution_mm), int((x + rr) / resolution_mm) + 1
        j0, j1 = int((y - rr) / resolution_mm), int((y + rr) / resolution_mm) + 1
        i0, j0 = max(i0, 0), max(j0, 0)
        i1, j1 = min(i1, nx), min(j1, ny)
        xs = (np.arange(i0, i1) + 0.5) * resolution_mm
        ys = (np.arange(j0, j1) + 0.5) * resolution_mm
        solid[i0:i1, j0:j1] |= ((xs[:, None] - x) ** 2 + (ys[None, :] - y) ** 2) <= rr * rr
    labels, n = ndimage.label(~solid)
    edge = set(np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]])))
    areas, sizes, spans = [], [], []
    pix = resolution_mm ** 2
    counts = np.bincount(labels.ravel(), minlength=n + 1)
    objects = ndimage.find_objects(labels)
    cell = sheet.spec.cell_area_mm2
    for k in range(1, n + 1):
        if k in edge:
            continue
        a = counts[k] * pix
        if a < 0.05 * cell:      # a pinhole between spheres, not an aperture
            continue
        areas.append(a)
        sizes.append(math.sqrt(a) if sheet.spec.structure == "biaxial" else math.sqrt(4 * a / math.sqrt(3)))
        sl = objects[k - 1]
        sub = labels[sl] == k
        ci, cj = (int(round(v)) for v in ndimage.center_of_mass(sub))
        spans.append((sub[:, cj].sum() * resolution_mm, sub[ci, :].sum() * resolution_mm))
    open_pct = 100 * sum(areas) / (len(areas) * cell) if areas else float("nan")
    return ApertureReport(np.array(sizes), np.array(spans).reshape(-1, 2), open_pct, len(areas), resolution_mm)


# ---------------------------------------------------------------- calibrated stiffness
CALIBRATION_FILE = "grid_calibration.json"
CALIBRATION_ENV = "GEOGRID_CALIBRATION"


def calibration_path():
    """The calibration file the grid builders read: $GEOGRID_CALIBRATION when set (one that
    `scripts/geogrid calibrate --save PATH` wrote), else the package's own
    (data/grid_calibration.json)."""
    import os
    return os.environ.get(CALIBRATION_ENV) or os.path.join(os.path.dirname(__file__), "data", CALIBRATION_FILE)


def calibrated_parameters(name, path=None):
    """Table 2's parameters with the bond stiffnesses of the saved calibration of grid `name`
    in `path` (default calibration_path()). FileNotFoundError/KeyError with the command to run
    when there is none."""
    import json
    import os
    from . import materials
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
    from . import materials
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
    from . import materials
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
    from . import bonds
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


def cap_grid_mass(ids):
    """Set the grid's mass scale anew for the grains' present time step (after the contact
    stiffness or the grains' masses changed): the grains' step is taken with the grid held
    for two steps (the time stepper's, without the grid's cap), then the sheet's mass is
    scaled by max(1, (dt_grains / dt_grid)^2), dt_grid its true critical step, its weight kept
    true (scale_grid_mass), and the time step capped at the sheet's (refresh_timestep).
    Returns the figures for the run's summary."""
    from yade import O
    from . import bonds
    ts = bonds.engines_of("GlobalStiffnessTimeStepper")
    if not ts:
        raise RuntimeError("cap_grid_mass: no GlobalStiffnessTimeStepper in O.engines to take the grains' time step from")
    ts = ts[0]
    held = {i: O.bodies[i].state.blockedDOFs for i in ids}
    for i in ids:
        O.bodies[i].dynamic = False
    cap, every = ts.maxDt, ts.timeStepUpdateInterval
    ts.maxDt, ts.timeStepUpdateInterval = math.inf, 1
    O.run(2, True)
    dt_grains = O.dt
    ts.maxDt, ts.timeStepUpdateInterval = cap, every
    for i, dofs in held.items():
        O.bodies[i].dynamic = True
        O.bodies[i].state.blockedDOFs = dofs
    scale_grid_mass(ids, 1.0)
    dt_grid = bonded_timestep(ids, ts.timestepSafetyCoefficient)
    scale = max(1.0, (dt_grains / dt_grid) ** 2)
    scale_grid_mass(ids, scale)
    refresh_timestep(ids)
    return dict(grid_mass_scale=scale, grains_timestep_s=dt_grains, grid_true_timestep_s=dt_grid)


def refresh_timestep(ids):
    """Cap the scene's time step at the bonded spheres' critical one (bonded_timestep, for
    their current masses): as the maxDt of its GlobalStiffnessTimeStepper when there is one
    (replacing an earlier cap), else directly on O.dt."""
    from yade import O
    from . import bonds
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
