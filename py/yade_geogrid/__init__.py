"""yade-geogrid: DEM of geogrid-reinforced granular layers in YADE.

The C++ plugin (loaded by YADE at start-up) provides ParallelBondMat, ParallelBondPhys,
Ip2_ParallelBondMat_ParallelBondMat_ParallelBondPhys and
Law2_ScGeom6D_ParallelBondPhys_ParallelBond. This package holds the Python side:

- ``materials``: the micromechanical parameters of the reproduced study (Tables 2 and 3);
- ``bonds``: engines and helpers to build and bond sphere assemblies;
- ``beam``: bonded-sphere cantilever and its discrete Euler-Bernoulli solution;
- ``shearbox``: the split direct shear box, its servo-controlled plate and the shear record;
- ``micromechanics``: fabric and polar-histogram recorders, stress in a measurement
  sphere, contact-force profile, geogrid strain field;
- ``clumps``: grain shapes as clumps of overlapping spheres and the exact mass properties
  of a union of spheres; ``gradation``: the grading curve and mass-based size draws;
- ``subballast``: sample generation, compaction and relaxation in the box;
- ``estimate``: memory and cost of a full-size sample from a measured sub-volume;
  ``machine``: the processor a benchmark ran on, for its report;
- ``grids``: the BG1, BG2 and TG3 geogrid sheets as bonded spheres and their installation
  in the box; ``tensile``: their DEM tensile test and bond-stiffness calibration;
- ``masks``: the bodies' groupMask bits; ``records``: a shear record's figures (peak,
  windowed mean, dilation at 10 %) and the snapshots' readers, numpy only;
  ``plots``: figures (PNG) from the CSV records; ``cli``: the command line (scripts/geogrid).

The plugin also provides NormalStressServo (the constant-normal-stress plate servo),
FabricTensorRecorder, PolarHistogramRecorder and ClumpInertia.
"""

__version__ = "0.1.0"
