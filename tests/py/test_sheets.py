"""Geogrid sheets in numpy alone (no YADE): counts, sphere sizes, apertures and open area
measured from the built sheets, and the error naming an unknown grid."""
import numpy as np
import pytest

from yade_geogrid.geometry import sheets


@pytest.fixture(scope="module")
def built():
    return {n: sheets.build_sheet(s) for n, s in sheets.GRIDS.items()}


def test_unknown_grid_lists_the_valid_ones():
    with pytest.raises(ValueError, match="'BG3'.*BG1, BG2, TG3"):
        sheets.grid("BG3")


@pytest.mark.parametrize("name", sorted(sheets.GRIDS))
def test_counts_apertures_and_open_area_of_the_built_sheet(built, name):
    sheet, spec = built[name], sheets.GRIDS[name]
    assert abs(sheet.n_spheres / spec.paper_spheres - 1) <= 0.10        # the issue's +-10 %
    d = 2000 * sheet.radii
    assert d.min() >= sheets.MIN_DIAMETER_MM - 1e-9 and d.max() <= sheets.MAX_DIAMETER_MM + 1e-9
    rep = sheets.measure_apertures(sheet)
    # 0.1 mm raster: an aperture of ~40 mm is measured to ~0.3 % (one pixel on each edge);
    # the spheres' scalloped rib edges open it a little more, so 2 % on size.
    assert np.median(rep.apertures_mm) == pytest.approx(spec.aperture_mm, rel=0.02)
    assert rep.open_area_percent == pytest.approx(spec.open_area_percent, abs=1.5)
    if spec.structure == "biaxial":      # every cell between two rib lines each way is enclosed
        nx, ny = (len(np.unique(np.round(sheet.nodes[:, k], 6))) for k in (0, 1))
        assert rep.n_apertures == (nx - 1) * (ny - 1)
    else:                                # most of the sheet's cells (the rest are cut by its edges)
        assert rep.n_apertures > 0.5 * 0.3 * 0.3 / (spec.cell_area_mm2 * 1e-6)
    # junctions larger than rib centres: spheres at the nodes are the junction diameter, those
    # half a pitch from any node the rib's
    dist = np.min(np.linalg.norm(sheet.centres[:, None, :2] - sheet.nodes[None, :, :], axis=2), axis=1) * 1000
    near, mid = d[dist < 1.0], d[dist > 0.45 * spec.pitch_mm]
    assert near.min() == pytest.approx(spec.junction_diameter_mm, rel=0.1)
    assert mid.max() < near.min()
