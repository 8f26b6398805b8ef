"""yade-geogrid: DEM of geogrid-reinforced granular layers in YADE.

The C++ plugin (loaded by YADE at start-up) provides the parallel-bond law
(ParallelBondMat, ParallelBondPhys, Ip2_ParallelBondMat_ParallelBondMat_ParallelBondPhys,
Law2_ScGeom6D_ParallelBondPhys_ParallelBond), NormalStressServo, the fabric, polar and
force recorders, VerletInsertionSortCollider, TrueWeight and ClumpInertia. This package
is the Python side, in layers; a module imports only from its own layer or those above it
in this list:

- ``geometry`` (numpy, scipy; no YADE): the grading curve, grain shapes as clumps of
  spheres, the sample's sizes and placement, the grids' sheets of spheres;
- ``analysis`` (numpy, matplotlib; no YADE): a run's folder and state, its records and
  their statistics, the figures and the campaign's report;
- ``scene`` (YADE): materials (Tables 2 and 3), group masks, engine lists and bonding,
  the quasi-static levers;
- ``procedures`` (YADE): the shear box, the sample and its preparation, the grids in a
  scene and their tensile test, the micromechanical recorders, the bonded beam;
- ``runs`` (YADE): one direct shear test, the campaign, the command line.
"""
import os

__version__ = "0.1.0"

DATA_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data")
"""The package's data: the grain-shape library and the saved bond-stiffness calibration."""
