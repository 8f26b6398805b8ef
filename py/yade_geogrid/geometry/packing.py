"""Grains before they are bodies, with numpy alone: the clump shapes at a sphere count in
their principal frames, grain sizes drawn to a preset's gradation, and their random
placement without overlap in a box (random sequential addition of bounding spheres, clear
of a grid's slab). subballast turns them into clumps in a YADE scene."""
from dataclasses import dataclass

import numpy as np

from . import clumps, gradation


@dataclass
class GrainShape:
    """A template at a given sphere count: unit sieve size, centroid origin, principal axes."""
    name: str
    centres: np.ndarray
    radii: np.ndarray
    volume: float              # [unit^3]
    principal_inertia: np.ndarray  # unit density [unit^5]
    frame: np.ndarray          # rotation from the principal frame to the template frame
    bounding_radius: float

    @classmethod
    def of(cls, template: clumps.ShapeTemplate, k=None):
        c, r = template.first(k)
        mp = clumps.union_mass_properties(c, r)
        w, v = mp.principal()
        if np.linalg.det(v) < 0:
            v[:, 2] = -v[:, 2]
        c = c - mp.centroid
        return cls(template.name, c, r, mp.volume, w, v, float((np.linalg.norm(c, axis=1) + r).max()))


def grain_shapes(spheres_per_clump=None, library=None):
    lib = clumps.load_library() if library is None else library
    return [GrainShape.of(t, spheres_per_clump) for t in lib]


@dataclass
class Grain:
    shape: int          # index into the shapes
    size_m: float       # sieve size (intermediate dimension)


def draw_sample(p, box_volume_m3, shapes, rng):
    """Grains for one sample: the mass of box_volume_m3 at p.fill_solid_fraction, following
    p.curve by mass (see gradation.draw_grains)."""
    rho = p.params.density_kg_m3
    total = rho * p.fill_solid_fraction * box_volume_m3

    def new_grain(d_mm, rng):
        k = int(rng.integers(len(shapes)))
        return rho * shapes[k].volume * (d_mm / 1000) ** 3, k

    return [Grain(k, d / 1000) for d, k in gradation.draw_grains(p.curve, total, new_grain, rng)]


def _random_rotation(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def place(grains, shapes, lo, hi, scale, rng, tries=200, slab=None, max_blocks=50, progress=True):
    """Random non-overlapping centres and rotations for the grains at `scale` x their size,
    inside the box lo..hi [m] (random sequential addition of bounding spheres, largest
    first), none of them reaching into the horizontal slab (z0, z1) [m] if given (a grid and
    its guard walls). Returns a list of (centre, rotation) in the grains' order.

    Each grain gets candidate centres in blocks of `tries`, a new block only when the last
    one had no free place, up to `max_blocks` blocks; a grain that needs more than one block
    is reported (progress). A cloud close to the jamming limit of random sequential addition
    needs them for a few grains; where the first block suffices, the random draws, and so
    the cloud, are those of a single block."""
    if not (tries >= 1 and max_blocks >= 1):
        raise ValueError(f"tries = {tries}, max_blocks = {max_blocks} are invalid: expected both >= 1")
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    radii = np.array([shapes[g.shape].bounding_radius * g.size_m * scale for g in grains])
    cell = 2 * radii.max()
    dims = np.maximum(1, np.ceil((hi - lo) / cell).astype(int))
    buckets = {}
    centres = np.zeros((len(grains), 3))
    out = [None] * len(grains)
    offsets = [(dx, dy, dz) for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1)]

    def free(c, r):
        """The bucket of centre c if a grain of radius r fits there, else False."""
        if slab is not None and c[2] + r > slab[0] and c[2] - r < slab[1]:
            return False
        key = tuple(np.minimum(((c - lo) / cell).astype(int), dims - 1))
        near = [j for o in offsets for j in buckets.get((key[0] + o[0], key[1] + o[1], key[2] + o[2]), ())]
        if near:
            near = np.array(near)
            if (((centres[near] - c) ** 2).sum(axis=1) < (r + radii[near]) ** 2).any():
                return False
        return key

    for i in np.argsort(-radii):
        r = radii[i]
        found = None
        for block in range(max_blocks):
            for c in rng.uniform(lo + r, hi - r, size=(tries, 3)):
                key = free(c, r)
                if key:
                    found = c, key
                    break
            if found:
                break
        if not found:
            raise RuntimeError(f"could not place grain {i} (bounding radius {r * 1e3:.2f} mm) after {max_blocks} x "
                               f"{tries} tries: the cloud is too dense for random sequential addition; lower the "
                               "preset's start_scale or fill_solid_fraction")
        if block and progress:
            print(f"  placing: grain {i} (bounding radius {r * 1e3:.2f} mm) needed {block + 1} x {tries} tries", flush=True)
        c, key = found
        centres[i] = c
        out[i] = (c, _random_rotation(rng))
        buckets.setdefault(key, []).append(i)
    return out
