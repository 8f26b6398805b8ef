"""Micromechanics of a sample: fabric and polar-histogram recorders, stress in a
measurement sphere, contact-force profile against height, and the strain field of a
bonded geogrid.

The recorders are C++ engines (``FabricTensorRecorder``, ``PolarHistogramRecorder``) that
append to CSV files; the functions here are snapshots of the current scene. Contacts are
selected by the recorders' rule everywhere: real contacts carrying a normal force, between
two spheres (walls never count), never between members of one clump; grid bodies are
those whose ``groupMask`` has the bit ``GRID_MASK``.
"""
import math
from dataclasses import dataclass

import numpy as np
from yade import O
from yade.wrapper import FabricTensorRecorder, PolarHistogramRecorder

from ..scene.masks import GRID_MASK  # the grid's groupMask bit
# the records a snapshot writes (numpy only)
from ..analysis.records import BondStrains, ForceProfile

CONTACT_CLASSES = ("grainGrain", "grainGrid", "all")


def _strain_settings(strain):
    if strain is None:
        return {}
    body, length_m = strain[0], strain[1]
    axis = strain[2] if len(strain) > 2 else (1, 0, 0)
    if not length_m > 0:
        raise ValueError(f"strain length = {length_m!r} m is invalid: expected a length > 0 (e.g. the box length)")
    return dict(strainBody=int(body), strainLength=float(length_m), strainAxis=tuple(axis))


def _region(region):
    if region is None:
        return {}
    lo, hi = region
    return dict(regionMin=tuple(lo), regionMax=tuple(hi))


def fabric_recorder(file, period_steps=1000, contacts="all", region=None, strain=None, label="fabric"):
    """A FabricTensorRecorder appending a row to `file` at its first call (initRun) and then
    every `period_steps` steps.

    contacts  'grainGrain', 'grainGrid' or 'all'
    region    ((xmin, ymin, zmin), (xmax, ymax, zmax)) [m] the contact point must lie in, or None
    strain    (body id, length [m], axis) giving the shear strain written with each row, or None
    """
    return FabricTensorRecorder(file=str(file), iterPeriod=int(period_steps), initRun=True, contacts=contacts, label=label,
                                **_region(region), **_strain_settings(strain))


def polar_recorder(file, period_steps=1000, bin_width_deg=10.0, contacts="all", region=None, strain=None,
                   label="polar"):
    """A PolarHistogramRecorder (xz plane, theta from +z towards +x) appending a snapshot to
    `file` at its first call and then every `period_steps` steps."""
    return PolarHistogramRecorder(file=str(file), iterPeriod=int(period_steps), initRun=True, binWidth=float(bin_width_deg),
                                  contacts=contacts, label=label, **_region(region), **_strain_settings(strain))


def selected_contacts(contacts="all", region=None, grid_grid=False):
    """Arrays of the contacts counted by the recorders in the current scene:
    dict with 'normal' (N, 3), 'point' (N, 3) [m], 'normalForce' (N,) [N], 'force' (N,) [N]."""
    if contacts not in CONTACT_CLASSES:
        raise ValueError(f"contacts = {contacts!r} is invalid: expected one of {', '.join(CONTACT_CLASSES)}")
    sel = FabricTensorRecorder(contacts=contacts, gridGrid=grid_grid, gridMask=GRID_MASK, **_region(region))
    d = sel.selectedContacts()
    return {
        "normal": np.array([tuple(v) for v in d["normal"]], dtype=float).reshape(-1, 3),
        "point": np.array([tuple(v) for v in d["point"]], dtype=float).reshape(-1, 3),
        "normalForce": np.array(d["normalForce"], dtype=float),
        "force": np.array(d["force"], dtype=float),
    }


def contact_force_profile(z_min_m, z_max_m, slice_m, contacts="all", region=None):
    """Mean contact-force magnitude against height for the current scene (the paper's Fig. 9
    quantity): contacts binned by the height of their contact point in slices of `slice_m`
    from `z_min_m` to `z_max_m` (the last slice may be thinner)."""
    if not slice_m > 0:
        raise ValueError(f"slice_m = {slice_m!r} is invalid: expected a slice thickness > 0 [m]")
    if not z_max_m > z_min_m:
        raise ValueError(f"z_max_m = {z_max_m!r} is invalid: expected a height above z_min_m = {z_min_m!r} [m]")
    edges = np.arange(z_min_m, z_max_m, slice_m)
    edges = np.append(edges, z_max_m) if edges[-1] < z_max_m - 1e-12 * slice_m else edges
    if len(edges) < 2:
        edges = np.array([z_min_m, z_max_m])
    c = selected_contacts(contacts, region)
    z = c["point"][:, 2]
    inside = (z >= edges[0]) & (z <= edges[-1])
    k = np.clip(np.searchsorted(edges, z[inside], side="right") - 1, 0, len(edges) - 2)
    n = np.bincount(k, minlength=len(edges) - 1)
    s = np.bincount(k, weights=c["force"][inside], minlength=len(edges) - 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(n > 0, s / np.maximum(n, 1), np.nan)
    return ForceProfile(edges[:-1], edges[1:], mean, n)


def measurement_stress(centre, radius_m, porosity=None):
    """Stress [Pa, tension positive] in a measurement sphere from contact forces (Potyondy &
    Cundall 2004, the paper's Eq. 4): sigma_ij = ((1 - n) / sum V_p) sum_p sum_c
    (x^c - x^p)_i f^c_j over the particles p (clumps or free spheres) whose centre lies in the
    sphere and all their contacts c, f^c the force on p.

    porosity  n in the sphere; None: n = 1 - sum V_p / V_sphere from the same particles, with
              which the prefactor is 1 / V_sphere. For the whole sample (every particle inside)
              this is what YADE's utils.getStress(volume) computes, up to the transpose.
    """
    if not radius_m > 0:
        raise ValueError(f"radius_m = {radius_m!r} is invalid: expected a radius > 0 [m]")
    c = np.asarray(centre, dtype=float)
    volume_sphere = 4.0 / 3.0 * math.pi * radius_m ** 3

    def particle(i):
        b = O.bodies[i]
        return O.bodies[b.clumpId] if b.isClumpMember else b

    from yade.wrapper import Sphere
    inside, volumes = {}, 0.0
    for b in O.bodies:
        if b is None or b.isClumpMember:
            continue
        if not (b.isClump or isinstance(b.shape, Sphere)):
            continue
        if np.linalg.norm(np.array(tuple(b.state.pos)) - c) <= radius_m:
            inside[b.id] = np.array(tuple(b.state.pos))
            if b.isClump:  # clump mass is the density times the volume of the union of its members
                member = O.bodies[next(iter(b.shape.members.keys()))]
                volumes += b.state.mass / member.material.density
            else:
                volumes += 4.0 / 3.0 * math.pi * b.shape.radius ** 3
    total = np.zeros((3, 3))
    for I in O.interactions:
        if not I.isReal or not hasattr(I.phys, "shearForce"):
            continue
        f2 = np.array(tuple(I.phys.normalForce + I.phys.shearForce))  # force on body 2
        xc = np.array(tuple(I.geom.contactPoint))
        for bid, f in ((I.id1, -f2), (I.id2, f2)):
            p = particle(bid)
            if p.id in inside:
                total += np.outer(xc - inside[p.id], f)
    if porosity is None:
        return total / volume_sphere
    if not 0 <= porosity < 1:
        raise ValueError(f"porosity = {porosity!r} is invalid: expected a value in [0, 1)")
    return (1 - porosity) / volumes * total if volumes > 0 else total * 0


# ---------------------------------------------------------------- geogrid strain field

@dataclass
class GridReference:
    """Positions of the grid spheres in the reference (unstrained) state."""
    ids: np.ndarray         # body ids (N,)
    positions_m: np.ndarray  # (N, 3)
    radii_m: np.ndarray      # (N,)

    def save(self, path):
        np.savez(path, ids=self.ids, positions_m=self.positions_m, radii_m=self.radii_m)

    @classmethod
    def load(cls, path):
        with np.load(path) as d:
            return cls(d["ids"], d["positions_m"], d["radii_m"])


def grid_bodies(mask=GRID_MASK):
    """Ids of the bodies whose groupMask has the grid bit."""
    return [b.id for b in O.bodies if b is not None and b.groupMask & mask]


def grid_reference(ids=None):
    """Snapshot of the current positions of the grid spheres (default: every body with the
    grid bit) as the reference of the strain field."""
    ids = grid_bodies() if ids is None else list(ids)
    if not ids:
        raise ValueError("no grid bodies: expected bodies whose groupMask has the bit GRID_MASK = %d" % GRID_MASK)
    pos = np.array([tuple(O.bodies[i].state.pos) for i in ids], dtype=float)
    rad = np.array([O.bodies[i].shape.radius for i in ids], dtype=float)
    return GridReference(np.array(ids, dtype=int), pos, rad)


def _current_positions(ref):
    return np.array([tuple(O.bodies[int(i)].state.pos) for i in ref.ids], dtype=float)


def bond_strains(ref):
    """Axial strain of each bonded pair of grid spheres from current vs reference positions."""
    index = {int(i): k for k, i in enumerate(ref.ids)}
    cur = _current_positions(ref)
    pairs = []
    for I in O.interactions:
        if not I.isReal or getattr(I.phys, "pbState", 0) == 0:
            continue
        if I.id1 in index and I.id2 in index:
            pairs.append((index[I.id1], index[I.id2]))
    if not pairs:
        e = np.zeros(0)
        return BondStrains(e.astype(int), e.astype(int), np.zeros((0, 3)), np.zeros((0, 3)), e, e)
    a, b = np.array(pairs).T
    d0 = ref.positions_m[b] - ref.positions_m[a]
    d = cur[b] - cur[a]
    l0 = np.linalg.norm(d0, axis=1)
    return BondStrains(ref.ids[a], ref.ids[b], 0.5 * (ref.positions_m[a] + ref.positions_m[b]), d0 / l0[:, None],
                       l0, np.linalg.norm(d, axis=1) / l0 - 1)


@dataclass
class StrainField:
    """In-plane small-strain components at the grid spheres (reference positions), from the
    least-squares displacement gradient over each sphere's neighbours; NaN where the
    neighbours do not span the plane (e.g. inside a straight rib one sphere wide)."""
    positions_m: np.ndarray  # (N, 3) reference positions
    radii_m: np.ndarray
    exx: np.ndarray
    eyy: np.ndarray
    exy: np.ndarray

    def _weights(self, values):
        ok = np.isfinite(values)
        return ok, self.radii_m[ok] ** 2

    @property
    def defined_fraction(self):
        return float(np.mean(np.isfinite(self.exx))) if len(self.exx) else 0.0

    def maximum(self, component="exx"):
        v = getattr(self, component)
        return float(np.nanmax(v)) if np.isfinite(v).any() else math.nan

    def area_average(self, component="exx"):
        """Mean weighted by each sphere's plan area pi r^2 (the grid material it stands for)."""
        v = getattr(self, component)
        ok, w = self._weights(v)
        return float(np.average(v[ok], weights=w)) if ok.any() else math.nan


def strain_field(ref, neighbour_radius_m=None, min_spread=0.05):
    """Strain field of a horizontal grid (plane xy) from current vs reference positions.

    neighbour_radius_m  neighbours of a sphere: grid spheres within this distance in the
                        reference state; default 2.5 x the mean sphere diameter
    min_spread          a sphere's gradient is computed only if the smaller eigenvalue of its
                        neighbours' in-plane second-moment matrix is at least this fraction
                        of the larger one (neighbours spread over the plane); NaN otherwise
    """
    from scipy.spatial import cKDTree
    if neighbour_radius_m is None:
        neighbour_radius_m = 2.5 * 2 * float(np.mean(ref.radii_m))
    if not neighbour_radius_m > 0:
        raise ValueError(f"neighbour_radius_m = {neighbour_radius_m!r} is invalid: expected a distance > 0 [m]")
    x0 = ref.positions_m[:, :2]
    u = (_current_positions(ref) - ref.positions_m)[:, :2]
    tree = cKDTree(x0)
    n = len(x0)
    exx, eyy, exy = (np.full(n, np.nan) for _ in range(3))
    for i, nb in enumerate(tree.query_ball_point(x0, neighbour_radius_m)):
        nb = [j for j in nb if j != i]
        if len(nb) < 2:
            continue
        dx = x0[nb] - x0[i]
        du = u[nb] - u[i]
        m = dx.T @ dx
        ev = np.linalg.eigvalsh(m)
        if ev[0] < min_spread * ev[1]:
            continue
        g = np.linalg.solve(m, dx.T @ du).T  # du = G dx, G[a, b] = d u_a / d x_b
        exx[i], eyy[i], exy[i] = g[0, 0], g[1, 1], 0.5 * (g[0, 1] + g[1, 0])
    return StrainField(ref.positions_m, ref.radii_m, exx, eyy, exy)
