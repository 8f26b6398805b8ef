"""The ParaView files: grains, walls and grid read back with an independent reader."""
import math

import numpy as np
import pytest
from yade import O, Quaternion, Vector3, utils

from yade_geogrid.procedures import paraview

import vtk_legacy


@pytest.fixture
def scene():
    O.reset()
    cid, ids = O.bodies.appendClumped([utils.sphere((0, 0, 0), 0.01), utils.sphere((0.015, 0, 0), 0.008)])
    loose = O.bodies.append(utils.sphere((0.1, 0.2, 0.3), 0.005))
    O.bodies[loose].state.vel = (1.0, -2.0, 0.5)
    wall = O.bodies.append(utils.box(center=(1, 2, 3), extents=(0.1, 0.2, 0.3), fixed=True))
    # a quarter turn about z swaps the x and y extents
    O.bodies[wall].state.ori = Quaternion(Vector3(0, 0, 1), math.pi / 2)
    yield cid, ids, loose, wall
    O.reset()


def test_grains_file_holds_every_sphere_with_radius_clump_and_velocity(scene, tmp_path):
    cid, ids, loose, wall = scene
    n = paraview.write_grains(str(tmp_path / "g.vtk"))
    d = vtk_legacy.read(str(tmp_path / "g.vtk"))
    assert n == 3 and d["VERTICES"] == [[0], [1], [2]]
    order = ids + [loose]
    assert np.allclose(d["POINTS"], [tuple(O.bodies[i].state.pos) for i in order])
    assert np.allclose(d["point"]["radius_m"], [0.01, 0.008, 0.005])
    assert list(d["point"]["clump_id"]) == [cid, cid, -1]
    assert np.allclose(d["point"]["velocity_m_s"][2], (1.0, -2.0, 0.5))


def test_walls_are_hexahedra_at_the_rotated_box_corners(scene, tmp_path):
    wall = scene[3]
    assert paraview.write_walls(str(tmp_path / "w.vtk")) == 1
    d = vtk_legacy.read(str(tmp_path / "w.vtk"))
    assert list(d["CELL_TYPES"]) == [paraview.VTK_HEXAHEDRON] and d["CELLS"] == [list(range(8))]
    p = d["POINTS"]
    assert np.allclose(p.min(axis=0), (1 - 0.2, 2 - 0.1, 3 - 0.3))
    assert np.allclose(p.max(axis=0), (1 + 0.2, 2 + 0.1, 3 + 0.3))
    # VTK's hexahedron order: the first four corners are the bottom face, counter-clockwise
    # seen from above (+z), the last four the top face above them
    bottom, top = p[:4], p[4:]
    assert np.allclose(bottom[:, 2], 2.7) and np.allclose(top[:, 2], 3.3) and np.allclose(bottom[:, :2], top[:, :2])
    area2 = sum(bottom[k, 0] * bottom[(k + 1) % 4, 1] - bottom[(k + 1) % 4, 0] * bottom[k, 1] for k in range(4))
    assert area2 / 2 == pytest.approx(0.4 * 0.2)
    assert list(d["cell"]["body_id"]) == [wall]
