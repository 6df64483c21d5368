"""DEM reading into a Landlab grid, and covariates resampled onto it."""

import numpy as np
import pytest
from affine import Affine
from io_helpers import (
    BOTTOM,
    CRS,
    DX,
    LEFT,
    NCOLS,
    NROWS,
    RIGHT,
    TOP,
    TRANSFORM,
    dem_values,
    write_raster,
)
from pyproj import Transformer

from landlab_dipm.io.errors import AreaError
from landlab_dipm.io.raster import RasterGeo, read_dem, read_raster_on

GEO = RasterGeo(CRS, TRANSFORM, (NROWS, NCOLS), DX)


def error_of(path, **kw):
    with pytest.raises(AreaError) as info:
        read_dem(path, **kw)
    return str(info.value)


@pytest.fixture
def dem_path(tmp_path):
    return write_raster(tmp_path / "dem.tif", dem_values(), nodata=-9999.0)


def test_asymmetric_dem_pixel_lands_on_its_node(dem_path):
    grid, geo = read_dem(dem_path)
    assert grid.shape == (NROWS, NCOLS) and geo.shape == (NROWS, NCOLS)
    assert grid.dx == DX and geo.dx == DX
    z = grid.at_node["topographic__elevation"]
    assert z.dtype == np.float64
    for r, c in [(0, 0), (1, 6), (5, 7), (4, 2)]:
        node = (NROWS - 1 - r) * NCOLS + c
        assert z[node] == 1000 + 100 * r + c
        assert grid.x_of_node[node] == LEFT + (c + 0.5) * DX
        assert grid.y_of_node[node] == TOP - (r + 0.5) * DX
    assert (geo.x0, geo.y0) == (LEFT + DX / 2, BOTTOM + DX / 2)
    assert geo.grid_geometry == (LEFT + 5, BOTTOM + 5, DX, NROWS, NCOLS)
    assert geo.bounds == (LEFT, BOTTOM, RIGHT, TOP)
    assert geo.crs.to_epsg() == 32654 and geo.transform == TRANSFORM


def test_nodata_is_nan_and_closed(tmp_path):
    band = dem_values()
    band[2, 3] = -9999.0
    grid, _ = read_dem(write_raster(tmp_path / "d.tif", band, nodata=-9999.0))
    node = (NROWS - 1 - 2) * NCOLS + 3
    z = grid.at_node["topographic__elevation"]
    assert np.isnan(z[node]) and np.isnan(z).sum() == 1
    assert grid.status_at_node[node] == grid.BC_NODE_IS_CLOSED
    assert grid.status_at_node[node + 1] != grid.BC_NODE_IS_CLOSED


def test_esri_ascii_with_prj(tmp_path):
    path = write_raster(tmp_path / "dem.asc", dem_values(), driver="AAIGrid")
    assert (tmp_path / "dem.prj").exists()
    grid, geo = read_dem(path)
    assert geo.crs.to_epsg() == 32654
    assert grid.at_node["topographic__elevation"][0] == 1000 + 100 * (NROWS - 1)


def test_esri_ascii_without_prj(tmp_path):
    path = write_raster(tmp_path / "dem.asc", dem_values(), driver="AAIGrid")
    (tmp_path / "dem.prj").unlink()
    assert error_of(path, label="dem.asc").startswith("dem.asc: has no CRS")
    grid, geo = read_dem(path, assume_crs=CRS)
    assert geo.crs.to_epsg() == 32654


def test_multiband_uses_band_1(tmp_path):
    bands = np.stack([dem_values(), -dem_values()])
    grid, _ = read_dem(write_raster(tmp_path / "d.tif", bands))
    assert grid.at_node["topographic__elevation"].min() == 1000


def test_south_up_raster_is_flipped(tmp_path):
    south_up = Affine(DX, 0, LEFT, 0, DX, BOTTOM)
    path = write_raster(tmp_path / "d.tif", dem_values()[::-1], transform=south_up)
    grid, geo = read_dem(path)
    assert geo.transform == TRANSFORM
    assert grid.at_node["topographic__elevation"][0] == 1000 + 100 * (NROWS - 1)


def test_missing_file(tmp_path):
    assert error_of(tmp_path / "dem.tif", label="dem.tif") == "dem.tif: file not found"


def test_unreadable_file(tmp_path):
    path = tmp_path / "dem.tif"
    path.write_bytes(b"this is not a raster")
    message = error_of(path, label="dem.tif")
    assert message.startswith("dem.tif: cannot be read as a raster")
    assert "\n" not in message


def test_no_crs(tmp_path):
    path = write_raster(tmp_path / "dem.tif", dem_values(), crs=None)
    assert error_of(path, label="dem.tif").startswith("dem.tif: has no CRS")


def test_all_nodata(tmp_path):
    path = write_raster(tmp_path / "dem.tif", np.full((3, 3), -9999.0), nodata=-9999.0)
    assert error_of(path, label="dem.tif") == "dem.tif: band 1 holds only no-data"


def test_non_square_cells(tmp_path):
    path = write_raster(
        tmp_path / "dem.tif", dem_values(), transform=Affine(10, 0, LEFT, 0, -5, TOP)
    )
    message = error_of(path, label="dem.tif")
    assert message.startswith("dem.tif: has non-square cells (10 x 5)")


def test_rotated_transform(tmp_path):
    path = write_raster(
        tmp_path / "dem.tif", dem_values(), transform=Affine(10, 1, LEFT, 1, -10, TOP)
    )
    assert "rotated" in error_of(path, label="dem.tif")


def test_feet_are_refused(tmp_path):
    path = write_raster(tmp_path / "dem.tif", dem_values(), crs="EPSG:2965")
    assert "projected CRS in US survey foot" in error_of(path, label="dem.tif")


def geographic_dem(tmp_path):
    # 0.0001 deg cells near 140.5 E, 35.5 N; a plane of elevation
    # 100 + 1000 (lon - 140.5) m (real elevations: 100..104 m).
    d = 1e-4
    lon = 140.5 + d * (np.arange(40) + 0.5)
    band = np.tile(100.0 + 1000.0 * (lon - 140.5), (30, 1))
    t = Affine(d, 0, 140.5, 0, -d, 35.5)
    return write_raster(tmp_path / "dem.tif", band, transform=t, crs="EPSG:4326")


def test_geographic_dem_refused(tmp_path):
    assert error_of(geographic_dem(tmp_path), label="dem.tif") == (
        "dem.tif: is in a geographic CRS (degrees): reproject it to a projected "
        "CRS in metres (e.g. gdalwarp -t_srs EPSG:...)"
    )


def test_geographic_dem_reprojected_on_request(tmp_path):
    grid, geo = read_dem(geographic_dem(tmp_path), reproject_geographic=True)
    assert geo.crs.to_epsg() == 32654
    assert geo.transform.a == -geo.transform.e == geo.dx
    assert 5 < geo.dx < 15
    z = grid.at_node["topographic__elevation"]
    lon, _ = Transformer.from_crs(geo.crs, "EPSG:4326", always_xy=True).transform(
        grid.x_of_node, grid.y_of_node
    )
    ok = np.isfinite(z)
    assert ok.sum() > 0.5 * z.size
    # bilinear warp: within 2 cm (the tolerance the plane at 140 500 m had)
    np.testing.assert_allclose(z[ok], 100.0 + 1000.0 * (lon[ok] - 140.5), atol=0.02)


# --- covariates --------------------------------------------------------------


def test_categorical_nearest_keeps_classes(tmp_path):
    # 20 m cells: classes 1..4 by column; each DEM node falls inside one.
    classes = np.tile(np.array([1, 2, 3, 4], dtype="uint8"), (3, 1))
    path = write_raster(
        tmp_path / "lc.tif", classes, transform=Affine(20, 0, LEFT, 0, -20, TOP)
    )
    values = read_raster_on(path, GEO, kind="categorical")
    assert values.dtype == np.float64
    cols = np.arange(NROWS * NCOLS) % NCOLS
    np.testing.assert_array_equal(values, 1 + cols // 2)


def test_continuous_bilinear_interpolates(tmp_path):
    # 20 m cells whose centres are at DEM pixel corners' midpoints: a linear
    # ramp in x is reproduced exactly away from the edges.
    ncols = 6
    ramp = np.tile(np.arange(ncols, dtype=float) * 20.0, (5, 1))  # value = x - x00
    t = Affine(20, 0, LEFT - 20, 0, -20, TOP + 20)
    path = write_raster(tmp_path / "soil.tif", ramp, transform=t)
    values = read_raster_on(path, GEO, kind="continuous")
    x = LEFT + (np.arange(NROWS * NCOLS) % NCOLS + 0.5) * DX
    expected = x - (LEFT - 10)  # the ramp: 0 at the first source pixel centre
    np.testing.assert_allclose(values, expected, atol=1e-9)
    assert len(np.unique(values)) > 4  # interpolated, not stepped


def test_covariate_in_another_crs_lands_correctly(tmp_path):
    # A covariate in EPSG:4326 equal to 1e5 * lon + 1e4 * lat, on fine cells.
    to_ll = Transformer.from_crs(CRS, "EPSG:4326", always_xy=True)
    lon0, lat0 = to_ll.transform(LEFT - 50, BOTTOM - 50)
    lon1, lat1 = to_ll.transform(RIGHT + 50, TOP + 50)
    d = 2e-5
    n_lon, n_lat = int((lon1 - lon0) / d) + 1, int((lat1 - lat0) / d) + 1
    lon = lon0 + d * (np.arange(n_lon) + 0.5)
    lat = lat1 - d * (np.arange(n_lat) + 0.5)
    band = 1e5 * lon[np.newaxis, :] + 1e4 * lat[:, np.newaxis]
    t = Affine(d, 0, lon0, 0, -d, lat1)
    path = write_raster(tmp_path / "c.tif", band, transform=t, crs="EPSG:4326")
    values = read_raster_on(path, GEO)
    k = np.arange(NROWS * NCOLS)
    x = LEFT + (k % NCOLS + 0.5) * DX
    y = BOTTOM + (k // NCOLS + 0.5) * DX
    node_lon, node_lat = to_ll.transform(x, y)
    np.testing.assert_allclose(values, 1e5 * node_lon + 1e4 * node_lat, atol=1e-3)


def test_covariate_partly_covering_gives_nan_outside(tmp_path):
    half = np.full((NROWS, NCOLS // 2), 7.0)
    path = write_raster(tmp_path / "c.tif", half)
    values = read_raster_on(path, GEO, kind="categorical")
    cols = np.arange(NROWS * NCOLS) % NCOLS
    assert (values[cols < NCOLS // 2] == 7).all()
    assert np.isnan(values[cols >= NCOLS // 2]).all()


def test_covariate_not_overlapping(tmp_path):
    far = Affine(DX, 0, LEFT + 10_000, 0, -DX, TOP)
    path = write_raster(tmp_path / "c.tif", dem_values(), transform=far)
    with pytest.raises(AreaError) as info:
        read_raster_on(path, GEO, label="covariates/c.tif")
    assert str(info.value) == "covariates/c.tif: does not overlap the DEM"


def test_covariate_without_crs(tmp_path):
    path = write_raster(tmp_path / "c.tif", dem_values(), crs=None)
    with pytest.raises(AreaError, match=r"^covariates/c.tif: has no CRS"):
        read_raster_on(path, GEO, label="covariates/c.tif")


def test_covariate_missing_file(tmp_path):
    with pytest.raises(AreaError, match=r"^c.tif: file not found$"):
        read_raster_on(tmp_path / "c.tif", GEO, label="c.tif")
