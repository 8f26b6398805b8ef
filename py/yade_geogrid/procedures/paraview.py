"""3D snapshots for ParaView: grains, geogrid (with the axial strain of every bond) and walls
of the current scene as legacy VTK files.

The package writes these files itself instead of using YADE's VTKRecorder: that recorder
needs YADE built with its VTK feature (and the VTK development libraries), which this
package's YADE build leaves out, and it knows nothing of the grid's reference state, so it
cannot colour the bonds by their strain. Legacy ASCII VTK needs no library to write and
ParaView (and VisIt, and the `vtk` Python module) read it directly.

Files written by ``write_snapshot(prefix, grid_ref)``:

- ``prefix_grains.vtk``: POLYDATA, one vertex per grain sphere (clump members and loose
  spheres) with point data ``radius_m``, ``clump_id`` (-1 for a loose sphere) and
  ``velocity_m_s``; show them with ParaView's Glyph filter (sphere, scale by ``radius_m``,
  scale factor 2 as the glyph's size is a diameter).
- ``prefix_grid.vtk`` (only with a grid): POLYDATA, the grid spheres as points (point data
  ``radius_m``) and every intact bond as a line with cell data ``axial_strain`` (-), from
  ``micromechanics.bond_strains`` against ``grid_ref``.
- ``prefix_walls.vtk``: UNSTRUCTURED_GRID, every box body (walls, plate) as a hexahedron,
  cell data ``body_id``.
"""
import numpy as np
from yade import O

from . import micromechanics as mm

VTK_HEXAHEDRON = 12


def _header(out, title, kind):
    out.write(f"# vtk DataFile Version 3.0\n{title}\nASCII\nDATASET {kind}\n")


def _points(out, xyz):
    out.write(f"POINTS {len(xyz)} double\n")
    np.savetxt(out, np.asarray(xyz, dtype=float).reshape(-1, 3), fmt="%.9g")


def _scalars(out, name, values, fmt="%.9g", dtype="double"):
    out.write(f"SCALARS {name} {dtype} 1\nLOOKUP_TABLE default\n")
    np.savetxt(out, np.asarray(values).reshape(-1, 1), fmt=fmt)


def grain_spheres():
    """(positions (N, 3) [m], radii (N,) [m], clump ids (N,), velocities (N, 3) [m/s]) of
    the spheres that are not part of the grid."""
    pos, rad, cid, vel = [], [], [], []
    for b in O.bodies:
        if b is None or b.shape.__class__.__name__ != "Sphere" or b.groupMask & mm.GRID_MASK:
            continue
        pos.append(tuple(b.state.pos))
        rad.append(b.shape.radius)
        cid.append(b.clumpId if b.isClumpMember else -1)
        vel.append(tuple(b.state.vel))
    return (np.array(pos, dtype=float).reshape(-1, 3), np.array(rad, dtype=float),
            np.array(cid, dtype=int), np.array(vel, dtype=float).reshape(-1, 3))


def write_grains(path):
    """Write the grain spheres (see the module doc); returns their number."""
    pos, rad, cid, vel = grain_spheres()
    n = len(rad)
    with open(path, "w") as out:
        _header(out, "yade-geogrid grains", "POLYDATA")
        _points(out, pos)
        out.write(f"VERTICES {n} {2 * n}\n")
        np.savetxt(out, np.column_stack([np.ones(n, dtype=int), np.arange(n)]), fmt="%d")
        out.write(f"POINT_DATA {n}\n")
        _scalars(out, "radius_m", rad)
        _scalars(out, "clump_id", cid, fmt="%d", dtype="int")
        out.write("VECTORS velocity_m_s double\n")
        np.savetxt(out, vel, fmt="%.9g")
    return n


def write_grid(path, grid_ref):
    """Write the grid spheres and its intact bonds coloured by axial strain; returns the
    number of bonds."""
    strains = mm.bond_strains(grid_ref)
    index = {int(i): k for k, i in enumerate(grid_ref.ids)}
    pos = np.array([tuple(O.bodies[int(i)].state.pos) for i in grid_ref.ids], dtype=float)
    m = len(strains.strain)
    with open(path, "w") as out:
        _header(out, "yade-geogrid geogrid: spheres and bonds", "POLYDATA")
        _points(out, pos)
        out.write(f"LINES {m} {3 * m}\n")
        lines = np.column_stack([np.full(m, 2, dtype=int), [index[int(i)] for i in strains.id1],
                                 [index[int(i)] for i in strains.id2]]) if m else np.zeros((0, 3), dtype=int)
        np.savetxt(out, lines, fmt="%d")
        out.write(f"POINT_DATA {len(pos)}\n")
        _scalars(out, "radius_m", grid_ref.radii_m)
        out.write(f"CELL_DATA {m}\n")
        _scalars(out, "axial_strain", strains.strain)
    return m


def box_corners(body):
    """The 8 corners (VTK hexahedron order) of a Box body in the scene frame [m]."""
    e = np.array(tuple(body.shape.extents), dtype=float)
    c = np.array(tuple(body.state.pos), dtype=float)
    rot = np.array([tuple(body.state.ori.toRotationMatrix().row(k)) for k in range(3)], dtype=float)
    signs = [(-1, -1, -1), (1, -1, -1), (1, 1, -1), (-1, 1, -1), (-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1)]
    return np.array([c + rot @ (np.array(s) * e) for s in signs])


def write_walls(path):
    """Write every Box body as a hexahedron; returns their number."""
    boxes = [b for b in O.bodies if b is not None and b.shape.__class__.__name__ == "Box"]
    n = len(boxes)
    with open(path, "w") as out:
        _header(out, "yade-geogrid walls", "UNSTRUCTURED_GRID")
        _points(out, np.vstack([box_corners(b) for b in boxes]) if n else np.zeros((0, 3)))
        out.write(f"CELLS {n} {9 * n}\n")
        np.savetxt(out, np.column_stack([np.full(n, 8, dtype=int), np.arange(8 * n).reshape(n, 8)]), fmt="%d")
        out.write(f"CELL_TYPES {n}\n")
        np.savetxt(out, np.full(n, VTK_HEXAHEDRON, dtype=int), fmt="%d")
        out.write(f"CELL_DATA {n}\n")
        _scalars(out, "body_id", [b.id for b in boxes], fmt="%d", dtype="int")
    return n


def write_snapshot(prefix, grid_ref=None):
    """Write prefix_grains.vtk, prefix_walls.vtk and (with grid_ref, a
    micromechanics.GridReference) prefix_grid.vtk. Returns the list of files written."""
    files = [prefix + "_grains.vtk", prefix + "_walls.vtk"]
    write_grains(files[0])
    write_walls(files[1])
    if grid_ref is not None:
        files.append(prefix + "_grid.vtk")
        write_grid(files[2], grid_ref)
    return files
