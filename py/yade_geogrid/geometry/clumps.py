"""Angular grain shapes as clumps of overlapping spheres: generation, mass properties of the
union of spheres, and shape descriptors. Pure numpy/scipy (no YADE).

Generation of one shape (deterministic for a seed):
1. a random convex polyhedron: the convex hull of 24 random directions on an ellipsoid of
   axes 1 : e : e*f (e, f the target elongation and flatness), each pulled in by a random
   factor in [0.75, 1] so that faces and edges are irregular, as on crushed rock;
2. the polyhedron is filled by spheres greedily: candidate centres on a lattice inside it,
   each with the largest radius that stays inside (distance to the nearest face plane); at
   each step the candidate that covers most of the still-uncovered volume (sample points
   inside the polyhedron) is taken. Spheres are thus ordered by their contribution, so the
   first k of a template are the best k-sphere approximation it offers (used by coarse
   presets);
3. the result is moved to its centre of mass and principal axes (x the longest) and scaled
   so that its intermediate dimension (the sieve size, see gradation.py) is 1.

Mass properties of a union of spheres (no double counting of overlaps): along each vertical
column of a fine (x, y) grid, the union of the spheres' chords is an exact set of intervals;
the volume, first and second moments are integrated exactly along z and by the midpoint rule
over (x, y). With 200 x 200 columns the error is below 1e-4 of the volume (tests compare with
Monte Carlo integration).
"""
import json
import math
from dataclasses import dataclass

import numpy as np

from .. import DATA_DIR


@dataclass
class MassProperties:
    volume: float                 # [length^3]
    centroid: np.ndarray          # (3,)
    inertia: np.ndarray           # (3, 3) about the centroid, unit density [length^5]

    def principal(self):
        """Principal moments (ascending) and axes (columns)."""
        w, v = np.linalg.eigh(self.inertia)
        return w, v


def union_mass_properties(centres, radii, columns=200):
    """Volume, centroid and inertia tensor (unit density) of the union of spheres."""
    c = np.asarray(centres, dtype=float).reshape(-1, 3)
    r = np.asarray(radii, dtype=float).ravel()
    lo = (c - r[:, None]).min(axis=0)
    hi = (c + r[:, None]).max(axis=0)
    hx, hy = (hi[0] - lo[0]) / columns, (hi[1] - lo[1]) / columns
    x = lo[0] + (np.arange(columns) + 0.5) * hx
    y = lo[1] + (np.arange(columns) + 0.5) * hy
    X, Y = np.meshgrid(x, y, indexing="ij")
    X, Y = X.ravel(), Y.ravel()
    # chords: half-length h of each sphere on each column (0 where it misses)
    d2 = (X[:, None] - c[None, :, 0]) ** 2 + (Y[:, None] - c[None, :, 1]) ** 2
    h = np.sqrt(np.clip(r[None, :] ** 2 - d2, 0, None))
    a, b = c[None, :, 2] - h, c[None, :, 2] + h
    hit = h > 0
    a = np.where(hit, a, np.inf)
    b = np.where(hit, b, np.inf)
    # union of intervals per column: sort by start, running maximum of ends
    order = np.argsort(a, axis=1)
    a = np.take_along_axis(a, order, axis=1)
    b = np.take_along_axis(b, order, axis=1)
    m0 = np.zeros(len(X))
    m1 = np.zeros(len(X))
    m2 = np.zeros(len(X))
    reach = np.full(len(X), -np.inf)
    for k in range(a.shape[1]):
        ak, bk = a[:, k], b[:, k]
        valid = np.isfinite(ak)
        start = np.maximum(ak, reach)
        end = np.where(valid, np.maximum(bk, reach), reach)
        add = valid & (end > start)
        s, e = start[add], end[add]
        m0[add] += e - s
        m1[add] += (e ** 2 - s ** 2) / 2
        m2[add] += (e ** 3 - s ** 3) / 3
        reach = np.where(valid, np.maximum(reach, bk), reach)
    dA = hx * hy
    V = m0.sum() * dA
    Sx, Sy, Sz = (X * m0).sum() * dA, (Y * m0).sum() * dA, m1.sum() * dA
    cen = np.array([Sx, Sy, Sz]) / V
    # second moments about the origin, then shift to the centroid
    xx, yy, zz = (X ** 2 * m0).sum() * dA, (Y ** 2 * m0).sum() * dA, m2.sum() * dA
    xy, xz, yz = (X * Y * m0).sum() * dA, (X * m1).sum() * dA, (Y * m1).sum() * dA
    # midpoint rule in x, y misses the within-cell variance of x^2, y^2: add h^2/12 per unit
    xx += V * hx ** 2 / 12
    yy += V * hy ** 2 / 12
    S = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]) - V * np.outer(cen, cen)
    inertia = np.trace(S) * np.eye(3) - S
    return MassProperties(V, cen, inertia)


def inside_union(points, centres, radii):
    p = np.asarray(points)[:, None, :]
    return (((p - np.asarray(centres)[None]) ** 2).sum(axis=2) <= np.asarray(radii)[None] ** 2).any(axis=1)


def _fibonacci_sphere(n):
    k = np.arange(n) + 0.5
    phi = np.arccos(1 - 2 * k / n)
    theta = math.pi * (1 + 5 ** 0.5) * k
    return np.stack([np.cos(theta) * np.sin(phi), np.sin(theta) * np.sin(phi), np.cos(phi)], axis=1)


def union_surface_area(centres, radii, points_per_sphere=4000):
    """Exposed surface area of the union: each sphere's area times the fraction of evenly
    spread points on it that lie inside no other sphere."""
    c, r = np.asarray(centres, dtype=float), np.asarray(radii, dtype=float)
    u = _fibonacci_sphere(points_per_sphere)
    area = 0.0
    for i in range(len(r)):
        pts = c[i] + r[i] * u
        others = np.delete(np.arange(len(r)), i)
        if len(others):
            d2 = ((pts[:, None, :] - c[others][None]) ** 2).sum(axis=2)
            exposed = ~(d2 < (r[others][None] ** 2) * (1 - 1e-12)).any(axis=1)
        else:
            exposed = np.ones(len(pts), bool)
        area += 4 * math.pi * r[i] ** 2 * exposed.mean()
    return area


@dataclass
class ShapeDescriptors:
    n_spheres: int
    dimensions: tuple   # (L, I, S) principal extents, largest first [length]
    elongation: float   # I / L
    flatness: float     # S / I
    sphericity: float   # Wadell: area of the equal-volume sphere / actual area
    volume: float

    def as_dict(self):
        return dict(n_spheres=self.n_spheres, dimensions=list(self.dimensions), elongation=self.elongation,
                    flatness=self.flatness, sphericity=self.sphericity, volume=self.volume)


def principal_dimensions(centres, radii, axes=None):
    """Extents of the union along the columns of `axes` (default x, y, z)."""
    c = np.asarray(centres)
    axes = np.eye(3) if axes is None else axes
    proj = c @ axes
    r = np.asarray(radii)[:, None]
    return tuple(float(v) for v in ((proj + r).max(axis=0) - (proj - r).min(axis=0)))


def describe(centres, radii):
    mp = union_mass_properties(centres, radii)
    _, axes = mp.principal()
    dims = sorted(principal_dimensions(centres, radii, axes), reverse=True)
    area = union_surface_area(centres, radii)
    sph = math.pi ** (1 / 3) * (6 * mp.volume) ** (2 / 3) / area
    return ShapeDescriptors(len(radii), tuple(dims), dims[1] / dims[0], dims[2] / dims[1], sph, mp.volume)


def normalise(centres, radii):
    """Move to the centroid and principal axes (x longest, z shortest extent), scale to
    intermediate dimension 1. Returns (centres, radii)."""
    c, r = np.asarray(centres, dtype=float), np.asarray(radii, dtype=float)
    mp = union_mass_properties(c, r)
    _, axes = mp.principal()
    c = (c - mp.centroid) @ axes
    dims = np.array(principal_dimensions(c, r))
    order = np.argsort(-dims)
    c = c[:, order]
    if np.linalg.det(np.eye(3)[:, order]) < 0:   # keep a right-handed frame
        c[:, 2] = -c[:, 2]
    scale = 1.0 / np.sort(dims)[1]
    return c * scale, r * scale


def random_polyhedron(rng, elongation, flatness, n_vertices=24):
    """Face planes (normals n, offsets d: inside where n.x <= d) of a random convex
    polyhedron inscribed in the ellipsoid of axes 1 : elongation : elongation*flatness."""
    from scipy.spatial import ConvexHull
    u = rng.normal(size=(n_vertices, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    pts = u * np.array([1.0, elongation, elongation * flatness]) * rng.uniform(0.75, 1.0, size=(n_vertices, 1))
    hull = ConvexHull(pts)
    eq = hull.equations  # n.x + d0 <= 0 inside
    return eq[:, :3], -eq[:, 3], pts


def fill_polyhedron(normals, offsets, n_spheres, rng, lattice=24, samples=8000, min_radius_fraction=0.12):
    """Greedy sphere filling of a convex polyhedron (see the module doc). Returns (centres,
    radii) ordered by contribution; radii at least min_radius_fraction x the largest."""
    # the polyhedron lies inside the unit cube (it is inscribed in an ellipsoid of semi-axes <= 1)
    grid = np.linspace(-1, 1, lattice)
    G = np.stack(np.meshgrid(grid, grid, grid, indexing="ij"), axis=-1).reshape(-1, 3)
    depth = (offsets[None, :] - G @ normals.T).min(axis=1)   # distance to the nearest face
    cand, crad = G[depth > 0], depth[depth > 0]
    pts = rng.uniform(-1, 1, size=(samples * 8, 3))
    pts = pts[((pts @ normals.T) <= offsets[None, :]).all(axis=1)][:samples]
    uncovered = np.ones(len(pts), bool)
    keep = crad >= min_radius_fraction * crad.max()
    cand, crad = cand[keep], crad[keep]
    centres, radii = [], []
    for _ in range(n_spheres):
        # gain of each candidate = uncovered sample points it would cover
        P = pts[uncovered]
        if len(P) == 0:
            break
        gain = np.zeros(len(cand))
        for s in range(0, len(cand), 512):
            d2 = ((cand[s:s + 512, None, :] - P[None]) ** 2).sum(axis=2)
            gain[s:s + 512] = (d2 <= crad[s:s + 512, None] ** 2).sum(axis=1)
        k = int(np.argmax(gain))
        if gain[k] == 0:
            break
        centres.append(cand[k].copy())
        radii.append(float(crad[k]))
        uncovered &= ((pts - cand[k]) ** 2).sum(axis=1) > crad[k] ** 2
        cand, crad = np.delete(cand, k, axis=0), np.delete(crad, k)
    return np.array(centres), np.array(radii), 1 - uncovered.mean()


@dataclass
class ShapeTemplate:
    """A grain shape: spheres (unit intermediate dimension, centroid at the origin,
    principal axes along x, y, z) ordered by their contribution to the shape."""
    name: str
    seed: int
    centres: np.ndarray
    radii: np.ndarray
    coverage: float = float("nan")   # fraction of the polyhedron's volume covered by all spheres

    def first(self, k=None):
        """The first k spheres (all by default), re-normalised (centroid, axes, sieve size 1)."""
        k = len(self.radii) if k is None else int(k)
        if not 1 <= k <= len(self.radii):
            raise ValueError(f"k = {k} is invalid: expected 1..{len(self.radii)} spheres for shape {self.name}")
        return normalise(self.centres[:k], self.radii[:k])

    def to_dict(self):
        return dict(name=self.name, seed=self.seed, coverage=self.coverage,
                    centres=np.round(self.centres, 9).tolist(), radii=np.round(self.radii, 9).tolist())

    @classmethod
    def from_dict(cls, d):
        return cls(d["name"], int(d["seed"]), np.array(d["centres"], dtype=float), np.array(d["radii"], dtype=float),
                   float(d.get("coverage", float("nan"))))


def generate_library(seed=2017, n_shapes=9, spheres=(25, 50)):
    """The nine grain shapes: for shape k, elongation and flatness drawn uniformly in
    [0.55, 0.9] and the sphere count uniformly in `spheres`, all from `seed`."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n_shapes):
        e, f = rng.uniform(0.55, 0.9, size=2)
        n = int(rng.integers(spheres[0], spheres[1] + 1))
        shape_seed = int(rng.integers(2 ** 31))
        srng = np.random.default_rng(shape_seed)
        normals, offsets, _ = random_polyhedron(srng, e, f)
        c, r, cov = fill_polyhedron(normals, offsets, n, srng)
        c, r = normalise(c, r)
        out.append(ShapeTemplate(f"S{k + 1}", shape_seed, c, r, float(cov)))
    return out


def save_library(shapes, path, seed):
    with open(path, "w") as fh:
        json.dump(dict(seed=seed, note="generated by yade_geogrid.geometry.clumps.generate_library",
                       shapes=[s.to_dict() for s in shapes]), fh, indent=0)


def load_library(path=None):
    import os
    if path is None:
        path = os.path.join(DATA_DIR, "subballast_shapes.json")
    if not os.path.exists(path):
        raise FileNotFoundError(f"{path} not found: expected a shape library written by clumps.save_library")
    with open(path) as fh:
        return [ShapeTemplate.from_dict(d) for d in json.load(fh)["shapes"]]
