"""load_area: a whole study-area folder, and every bad-input case end to end."""

from pathlib import Path

import geopandas as gpd
import numpy as np
import pytest
import shapely
from affine import Affine
from io_helpers import (
    AREA_TOML,
    DX,
    LEFT,
    NCOLS,
    NROWS,
    TOP,
    box_at,
    default_failures,
    dem_values,
    polygons,
    write_raster,
)

from landlab_dipm.io import AreaError, load_area
from landlab_dipm.io.area import default_samples_dir


def node(r, c):
    return (NROWS - 1 - r) * NCOLS + c


def error_of(folder, **kw):
    with pytest.raises(AreaError) as info:
        load_area(folder, **kw)
    message = str(info.value)
    assert "\n" not in message
    return message


def test_full_area(make_area):
    area = load_area(make_area())
    assert area.name == "tiny"
    assert area.grid.shape == (NROWS, NCOLS) and area.geo.dx == DX
    z = area.grid.at_node["topographic__elevation"]
    assert z[node(0, 0)] == 1000 and z[node(5, 7)] == 1507

    f = area.failures
    assert f["failure_id"].tolist() == [0, 1] and f["name"].tolist() == ["a", "b"]
    assert f["depth_m"].tolist() == [3.0, 1.5]  # null -> default_depth_m
    assert f.crs.equals(area.geo.crs)

    ids = area.failure_ids_at_node
    assert ids.dtype == np.int64 and ids.shape == (NROWS * NCOLS,)
    assert sorted(np.flatnonzero(ids == 0)) == sorted(
        node(r, c) for r in (1, 2) for c in (1, 2)
    )
    assert sorted(np.flatnonzero(ids == 1)) == sorted([node(3, 5), node(3, 6)])
    assert (ids == -1).sum() == NROWS * NCOLS - 6

    mask = area.observed_mask
    assert mask.dtype == np.uint8 and mask.sum() == 16
    assert mask[node(1, 0)] == 1 and mask[node(0, 0)] == 0
    assert len(area.observed) == 1

    assert area.covariate_kinds == {"landcover": "categorical", "soil": "continuous"}
    lc = area.covariates["landcover"]
    cols = np.arange(NROWS * NCOLS) % NCOLS
    np.testing.assert_array_equal(lc, np.where(cols < 4, 1.0, 2.0))
    assert area.grid.at_node["covariate__landcover"] is lc
    soil = area.grid.at_node["covariate__soil"]
    assert soil.dtype == np.float64 and np.isfinite(soil).all()
    assert area.config.extra["dipm"] == {"manning_n": 0.1}


def test_minimal_area_without_optional_parts(make_area):
    toml = 'name = "m"\n[inputs]\ndem = "dem.tif"\nfailures = "failures.gpkg"\n'
    area = load_area(make_area(toml=toml))
    assert area.observed is None and area.observed_mask is None
    assert area.covariates == {} and area.covariate_kinds == {}
    assert area.failures["depth_m"].tolist() == [2.0, 2.0]
    assert "depth_m_in_file" in area.failures  # the file's column, kept aside


def test_area_by_shipped_name(make_area, tmp_path):
    make_area(name="tiny")
    area = load_area("tiny", samples_dir=tmp_path)
    assert area.config.root == (tmp_path / "tiny").resolve()


def test_unknown_area_name_lists_shipped(make_area, tmp_path):
    make_area(name="beta")
    make_area(name="alpha")
    assert error_of("gamma", samples_dir=tmp_path) == (
        "gamma: is neither a folder nor the name of a shipped area "
        "(shipped: alpha, beta)"
    )


def test_default_samples_dir_is_package_data_linked_from_the_repo():
    repo = Path(__file__).resolve().parents[2]
    assert default_samples_dir() == repo / "landlab_dipm" / "data_samples"
    assert (repo / "data_samples").resolve() == default_samples_dir()
    assert (default_samples_dir() / "tomisato" / "area.toml").is_file()


# --- bad input, one case each: the message names the file and the problem ----


def test_missing_dem(make_area):
    folder = make_area()
    (folder / "dem.tif").unlink()
    assert error_of(folder) == "dem.tif: not found (named by 'inputs.dem' in area.toml)"


def test_unreadable_dem(make_area):
    folder = make_area()
    (folder / "dem.tif").write_bytes(b"not a tiff at all")
    assert error_of(folder).startswith("dem.tif: cannot be read as a raster")


def test_unreadable_failures(make_area):
    folder = make_area()
    (folder / "failures.gpkg").write_bytes(b"not a geopackage")
    assert error_of(folder).startswith("failures.gpkg: cannot be read as a vector")


def test_dem_without_crs(make_area):
    folder = make_area()
    write_raster(folder / "dem.tif", dem_values(), crs=None)
    assert error_of(folder).startswith("dem.tif: has no CRS")


def test_dem_in_degrees(make_area):
    folder = make_area()
    t = Affine(1e-4, 0, 140.5, 0, -1e-4, 35.2)
    write_raster(folder / "dem.tif", dem_values(), transform=t, crs="EPSG:4326")
    assert error_of(folder).startswith("dem.tif: is in a geographic CRS (degrees)")


def test_dem_non_square_cells(make_area):
    folder = make_area()
    t = Affine(DX, 0, LEFT, 0, -2 * DX, TOP)
    write_raster(folder / "dem.tif", dem_values(), transform=t)
    assert error_of(folder).startswith("dem.tif: has non-square cells (10 x 20)")


def test_failures_without_crs_while_dem_has_one(make_area):
    toml = AREA_TOML.replace("failures.gpkg", "failures.shp")
    folder = make_area(toml=toml)
    default_failures().to_file(folder / "failures.shp", engine="pyogrio")
    (folder / "failures.prj").unlink()
    assert error_of(folder) == (
        "failures.shp: the layer has no CRS and the DEM is in EPSG:32654: "
        "assign one (e.g. ogr2ogr -a_srs EPSG:... OUT IN)"
    )


def test_failures_in_another_crs_and_format(make_area):
    toml = AREA_TOML.replace("failures.gpkg", "failures.geojson")
    folder = make_area(toml=toml)
    default_failures().to_crs("EPSG:4326").to_file(
        folder / "failures.geojson", engine="pyogrio"
    )
    area = load_area(folder)
    assert (area.failure_ids_at_node == 0).sum() == 4


def test_failures_entirely_outside(make_area):
    far = [shapely.box(0, 0, 10, 10)] * 3
    fails = polygons([box_at(1, 1, 2, 2), *far, box_at(2, 2, 3, 3)])
    assert error_of(make_area(failures=fails)).startswith(
        "failures.gpkg: 3 of 5 features lie outside the DEM"
    )


def test_failures_partly_outside(make_area):
    fails = polygons([box_at(1, 1, 2, 2), box_at(7, 0, 9, 1)])
    assert error_of(make_area(failures=fails)).startswith(
        "failures.gpkg: feature 1 lies partly outside the DEM"
    )


def test_empty_failure_layer(make_area):
    empty = gpd.GeoDataFrame({"depth_m": []}, geometry=[], crs="EPSG:32654")
    folder = make_area(failures=polygons([box_at(1, 1, 2, 2)]))
    empty.to_file(folder / "failures.gpkg", engine="pyogrio", geometry_type="Polygon")
    assert error_of(folder) == (
        "failures.gpkg: has no features: the failures layer needs polygons"
    )


def test_empty_failure_geometry(make_area):
    fails = polygons([box_at(1, 1, 2, 2), shapely.Polygon()])
    assert error_of(make_area(failures=fails)) == (
        "failures.gpkg: feature 1 has no geometry"
    )


def test_self_intersecting_failure_repaired_with_warning(make_area):
    x0, y0 = LEFT + 10, TOP - 50
    bowtie = shapely.Polygon(
        [(x0, y0), (x0 + 30, y0 + 30), (x0 + 30, y0), (x0, y0 + 30)]
    )
    fails = polygons([bowtie, box_at(5, 3, 7, 4)], depth_m=[1.0, 1.0])
    folder = make_area(failures=fails)
    with pytest.warns(UserWarning, match=r"^failures.gpkg: repaired 1 invalid"):
        area = load_area(folder)
    assert area.failures.geometry.iloc[0].is_valid


def test_nodata_under_failure(make_area):
    dem = dem_values()
    dem[2, 2] = dem[1, 1] = -9999.0
    folder = make_area(dem=dem)
    assert error_of(folder) == "dem.tif: no elevation under failure 0 (2 cells)"


def test_nodata_under_failure_smaller_than_a_cell(make_area):
    dem = dem_values()
    dem[4, 4] = -9999.0
    tiny = shapely.box(LEFT + 42, TOP - 48, LEFT + 44, TOP - 46)  # in pixel (4, 4)
    fails = polygons([box_at(1, 1, 2, 2), tiny], depth_m=[1.0, 1.0])
    folder = make_area(dem=dem, failures=fails)
    assert error_of(folder) == "dem.tif: no elevation under failure 1 (1 cells)"


def test_nodata_elsewhere_is_fine(make_area):
    dem = dem_values()
    dem[0, 7] = -9999.0
    area = load_area(make_area(dem=dem))
    assert np.isnan(area.grid.at_node["topographic__elevation"]).sum() == 1


def test_bad_failure_depth(make_area):
    fails = polygons([box_at(1, 1, 2, 2), box_at(3, 3, 4, 4)], depth_m=[-1.0, 2.0])
    assert error_of(make_area(failures=fails)).startswith(
        "failures.gpkg: failure 0: depth must be a number > 0 m"
    )


def test_depth_attribute_absent_is_refused(make_area):
    toml = AREA_TOML.replace('depth_attribute = "depth_m"', 'depth_attribute = "thick"')
    assert error_of(make_area(toml=toml)) == (
        "failures.gpkg: has no attribute 'thick' (named by failures.depth_attribute "
        "in area.toml; attributes: failure_id, depth_m, name)"
    )


def test_depth_attribute_not_numeric(make_area):
    fails = polygons([box_at(1, 1, 2, 2)], depth_m=["deep"])
    assert error_of(make_area(failures=fails)) == (
        "failures.gpkg: attribute 'depth_m' is not numeric (failure depths in m)"
    )


def test_covariate_not_overlapping(make_area):
    folder = make_area()
    far = Affine(DX, 0, LEFT + 50_000, 0, -DX, TOP)
    write_raster(folder / "covariates" / "soil.tif", dem_values(), transform=far)
    assert error_of(folder) == "covariates/soil.tif: does not overlap the DEM"


def test_covariate_without_crs(make_area):
    folder = make_area()
    write_raster(folder / "covariates" / "soil.tif", dem_values(), crs=None)
    assert error_of(folder).startswith("covariates/soil.tif: has no CRS")


def test_observed_partly_outside(make_area):
    obs = polygons([box_at(-2, 0, 2, 2)])
    assert error_of(make_area(observed=obs)).startswith(
        "observed.gpkg: feature 0 lies partly outside the DEM"
    )


def test_toml_unknown_key(make_area):
    toml = AREA_TOML.replace('dem = "dem.tif"', 'demm = "dem.tif"')
    assert error_of(make_area(toml=toml)) == "area.toml: unknown key 'inputs.demm'"


def test_toml_wrong_type(make_area):
    toml = AREA_TOML.replace("default_depth_m = 1.5", 'default_depth_m = "1.5"')
    assert error_of(make_area(toml=toml)) == (
        "area.toml: 'failures.default_depth_m' must be a number, got str"
    )


def test_path_outside_the_folder_refused(make_area, tmp_path):
    folder = make_area()
    (tmp_path / "elsewhere.tif").write_bytes((folder / "dem.tif").read_bytes())
    toml = AREA_TOML.replace('dem = "dem.tif"', 'dem = "../elsewhere.tif"')
    (folder / "area.toml").write_text(toml)
    assert error_of(folder).startswith(
        "area.toml: 'inputs.dem' = '../elsewhere.tif' points outside the area folder"
    )
    area = load_area(folder, allow_outside=True)
    assert area.grid.shape == (NROWS, NCOLS)
