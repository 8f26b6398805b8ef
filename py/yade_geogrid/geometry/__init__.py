"""Numpy-only geometry: the grading curve (gradation), grain shapes as clumps of spheres
(clumps), the sample's sizes and placement without overlap (packing), the grids' sheets of
spheres with their apertures (sheets). Nothing here imports YADE."""
