"""The groupMask bits of the package's bodies, in one place (no YADE needed). YADE lets two
bodies interact only when their groupMasks share a bit.

- DEFAULT_MASK (1): every body: walls, plate, grains and grid (YADE's default);
- MOVING_WALL_MASK (2): the moving half's walls once a grid is installed carry this bit alone,
  so that they touch the grains (which carry it too) but not the grid (which lacks it) and
  slide past the sheet's ends;
- GRID_MASK (4): the geogrid's spheres; the recorders and the snapshots tell grid from grain
  by it.
"""
DEFAULT_MASK = 1
MOVING_WALL_MASK = 2
GRID_MASK = 4
#: groupMask of grains
GRAIN_MASK = DEFAULT_MASK | MOVING_WALL_MASK
#: groupMask of grid spheres
GRID_GROUP_MASK = DEFAULT_MASK | GRID_MASK
