"""The experiment's procedures in a YADE scene: the split shear box, its servo and record
(shearbox), the subballast sample (subballast) and its preparation in stages (preparation),
the geogrids in the box (grids) and their tensile test (tensile), the micromechanical
recorders (micromechanics) and snapshots (paraview), the bonded beam (beam)."""
