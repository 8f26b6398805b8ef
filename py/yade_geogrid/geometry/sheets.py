"""Geogrids BG1, BG2 and TG3 as sheets of spheres, in numpy alone: their geometry, and the
measured open area and apertures of a built sheet (grids puts a sheet in a YADE scene).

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
