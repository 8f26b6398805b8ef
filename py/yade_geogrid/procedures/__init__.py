"""The experiment's procedures in a YADE scene: the split shear box and its servo (shearbox),
shearing it and its record (shearing), the subballast sample (subballast) and its
preparation (stages, stage_reports, preparation), the geogrids in the box (grids) and their
tensile test (tensile), the micromechanical recorders (micromechanics) and snapshots
(paraview), the bonded beam (beam)."""
