"""yade-geogrid: DEM of geogrid-reinforced granular layers in YADE.

The C++ plugin (loaded by YADE at start-up) provides ParallelBondMat, ParallelBondPhys,
Ip2_ParallelBondMat_ParallelBondMat_ParallelBondPhys and
Law2_ScGeom6D_ParallelBondPhys_ParallelBond. This package holds the Python side:

- ``materials``: the micromechanical parameters of the reproduced study (Tables 2 and 3);
- ``bonds``: engines and helpers to build and bond sphere assemblies;
- ``beam``: bonded-sphere cantilever and its discrete Euler-Bernoulli solution;
- ``shearbox``: the split direct shear box, its servo-controlled plate and the shear record;
- ``plots``: figures (PNG) from the CSV records.

The plugin also provides NormalStressServo (the constant-normal-stress plate servo).
"""

__version__ = "0.1.0"
