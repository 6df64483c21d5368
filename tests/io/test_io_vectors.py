"""Polygon layers onto the DEM: checks, repair, reprojection, rasterising."""

import warnings

import geopandas as gpd
import numpy as np
import pytest
import shapely
from io_helpers import CRS, DX, LEFT, NCOLS, NROWS, TOP, TRANSFORM, box_at, polygons

from landlab_dipm.io.errors import AreaError
from landlab_dipm.io.raster import RasterGeo
from landlab_dipm.io.vectors import nodes_under, rasterize_polygons, read_polygons

GEO = RasterGeo(CRS, TRANSFORM, (NROWS, NCOLS), DX)


def node(r, c):
    return (NROWS - 1 - r) * NCOLS + c


def write(gdf, path, **kw):
    gdf.to_file(path, engine="pyogrio", **kw)
    return path


def error_of(path, label="failures.gpkg", **kw):
    with pytest.raises(AreaError) as info:
        read_polygons(path, GEO, label=label, **kw)
    return str(info.value)


def two_failures():
    return polygons([box_at(1, 1, 3, 3), box_at(5, 3, 7, 4)], depth=[3.0, 1.0])


@pytest.mark.parametrize("name", ["f.gpkg", "f.geojson", "f.shp"])
def test_read_any_ogr_format(tmp_path, name):
    gdf = read_polygons(write(two_failures(), tmp_path / name), GEO)
    assert gdf.crs.equals(GEO.crs)
    assert gdf["failure_id"].tolist() == [0, 1]
    assert gdf["failure_id"].dtype == np.int64
    assert gdf["depth"].tolist() == [3.0, 1.0]
    assert gdf.geometry.iloc[0].equals(box_at(1, 1, 3, 3))


def test_observed_gets_feature_id(tmp_path):
    gdf = read_polygons(
        write(two_failures(), tmp_path / "o.gpkg"), GEO, what="observed"
    )
    assert gdf["feature_id"].tolist() == [0, 1] and "failure_id" not in gdf


def test_reprojected_from_another_crs(tmp_path):
    path = write(two_failures().to_crs("EPSG:4326"), tmp_path / "f.geojson")
    gdf = read_polygons(path, GEO)
    assert gdf.crs.equals(GEO.crs)
    assert gdf.geometry.iloc[0].symmetric_difference(box_at(1, 1, 3, 3)).area < 1e-3
    ids = rasterize_polygons(gdf, GEO, values="failure_id")
    assert ids[node(1, 1)] == 0 and ids[node(3, 6)] == 1


def test_no_crs(tmp_path):
    path = write(two_failures(), tmp_path / "f.shp")
    (tmp_path / "f.prj").unlink()
    assert error_of(path, label="f.shp") == (
        "f.shp: the layer has no CRS and the DEM is in EPSG:32654: "
        "assign one (e.g. ogr2ogr -a_srs EPSG:... OUT IN)"
    )


def test_missing_file(tmp_path):
    assert error_of(tmp_path / "f.gpkg") == "failures.gpkg: file not found"


def test_unreadable_file(tmp_path):
    path = tmp_path / "f.gpkg"
    path.write_bytes(b"garbage")
    message = error_of(path)
    assert message.startswith("failures.gpkg: cannot be read as a vector layer")
    assert "\n" not in message


def test_empty_layer(tmp_path):
    empty = gpd.GeoDataFrame({"a": []}, geometry=[], crs=CRS)
    path = write(empty, tmp_path / "f.gpkg", geometry_type="Polygon")
    assert error_of(path) == (
        "failures.gpkg: has no features: the failures layer needs polygons"
    )


def test_non_polygon_geometries(tmp_path):
    gdf = polygons(
        [box_at(1, 1, 2, 2), shapely.LineString([(LEFT, TOP), (LEFT + 5, TOP)])]
    )
    message = error_of(write(gdf, tmp_path / "f.geojson"))
    assert message == (
        "failures.gpkg: feature 1 are not polygons (LineString): "
        "failures must be Polygon or MultiPolygon"
    ) or message.startswith("failures.gpkg: feature 1 ")


def test_empty_geometry(tmp_path):
    gdf = polygons([box_at(1, 1, 2, 2), None])
    assert error_of(write(gdf, tmp_path / "f.gpkg")) == (
        "failures.gpkg: feature 1 has no geometry"
    )


def test_features_entirely_outside(tmp_path):
    far = [shapely.box(0, 0, 10, 10)] * 3
    gdf = polygons([box_at(1, 1, 2, 2), *far, box_at(2, 2, 3, 3)])
    message = error_of(write(gdf, tmp_path / "f.gpkg"))
    assert message.startswith("failures.gpkg: 3 of 5 features lie outside the DEM")


def test_features_partly_outside_named(tmp_path):
    gdf = polygons([box_at(1, 1, 2, 2), box_at(-1, 0, 1, 1), box_at(6, 4, 9, 5)])
    message = error_of(write(gdf, tmp_path / "f.gpkg"))
    assert message.startswith("failures.gpkg: features 1, 2 lie partly outside the DEM")
    assert "not clipped" in message


def test_feature_on_the_dem_edge_is_inside(tmp_path):
    gdf = polygons([box_at(0, 0, NCOLS, NROWS)])
    assert len(read_polygons(write(gdf, tmp_path / "f.gpkg"), GEO)) == 1


def test_self_intersecting_polygon_repaired_with_warning(tmp_path):
    x0, y0 = LEFT + 10, TOP - 50
    bowtie = shapely.Polygon(
        [(x0, y0), (x0 + 30, y0 + 30), (x0 + 30, y0), (x0, y0 + 30)]
    )
    assert not bowtie.is_valid
    path = write(polygons([box_at(1, 1, 2, 2), bowtie]), tmp_path / "f.gpkg")
    with pytest.warns(UserWarning, match=r"failures.gpkg: repaired 1 invalid geometry"):
        gdf = read_polygons(path, GEO, label="failures.gpkg")
    fixed = gdf.geometry.iloc[1]
    assert fixed.is_valid and fixed.geom_type in ("Polygon", "MultiPolygon")
    assert fixed.area == pytest.approx(2 * 0.25 * 30 * 30)


def test_unrepairable_polygon(tmp_path):
    x0, y0 = LEFT + 10, TOP - 50
    flat = shapely.Polygon([(x0, y0), (x0 + 30, y0), (x0 + 10, y0)])  # zero area
    path = write(polygons([box_at(1, 1, 2, 2), flat]), tmp_path / "f.gpkg")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        message = error_of(path)
    assert message.startswith("failures.gpkg: feature 1 ")
    assert "cannot repair" in message


def test_existing_failure_id_renumbered(tmp_path):
    gdf = two_failures().assign(failure_id=[10, 20])
    with pytest.warns(UserWarning, match="failure_id_in_file"):
        out = read_polygons(write(gdf, tmp_path / "f.gpkg"), GEO)
    assert out["failure_id"].tolist() == [0, 1]
    assert out["failure_id_in_file"].tolist() == [10, 20]


def test_rasterize_mask_in_node_order():
    gdf = polygons([box_at(1, 1, 3, 3)])  # rows 1-2, cols 1-2 from the top
    mask = rasterize_polygons(gdf, GEO)
    assert mask.dtype == np.uint8 and mask.sum() == 4
    for r, c in [(1, 1), (1, 2), (2, 1), (2, 2)]:
        assert mask[node(r, c)] == 1


def test_rasterize_pixel_centre_rule_and_all_touched():
    # The northern 40 % of pixel (0, 0): touches it, misses its centre.
    geom = shapely.box(LEFT, TOP - 4, LEFT + 10, TOP)
    gdf = polygons([geom])
    assert rasterize_polygons(gdf, GEO).sum() == 0
    touched = rasterize_polygons(gdf, GEO, all_touched=True)
    assert touched.sum() == 1 and touched[node(0, 0)] == 1


def test_rasterize_values_and_fill():
    gdf = two_failures().assign(failure_id=[0, 1])
    ids = rasterize_polygons(gdf, GEO, values="failure_id")
    assert ids.dtype == np.int64
    assert ids[node(2, 2)] == 0 and ids[node(3, 5)] == 1 and ids[node(0, 0)] == -1
    assert (ids >= 0).sum() == 6
    depth = rasterize_polygons(gdf, GEO, values=gdf["depth"].to_numpy())
    assert depth.dtype == np.float64 and depth[node(3, 6)] == 1.0
    assert np.isnan(depth[node(0, 0)])


def test_nodes_under_matches_rasterize():
    geom = shapely.Polygon(
        [(LEFT + 3, TOP - 3), (LEFT + 57, TOP - 12), (LEFT + 20, TOP - 55)]
    )
    mask = rasterize_polygons(polygons([geom]), GEO)
    np.testing.assert_array_equal(nodes_under(geom, GEO), np.flatnonzero(mask))
    touched = rasterize_polygons(polygons([geom]), GEO, all_touched=True)
    np.testing.assert_array_equal(
        nodes_under(geom, GEO, all_touched=True), np.flatnonzero(touched)
    )


def test_several_layers_refused_unless_named(tmp_path):
    path = tmp_path / "f.gpkg"
    write(two_failures(), path, layer="main")
    write(polygons([box_at(0, 0, 1, 1)]), path, layer="other")
    with pytest.raises(AreaError, match=r"has 2 layers \(main, other\): name"):
        read_polygons(path, GEO)
    assert len(read_polygons(path, GEO, layer="main")) == 2
    assert len(read_polygons(path, GEO, layer="other")) == 1
    with pytest.raises(AreaError, match=r"^f.gpkg: has no layer 'nope'"):
        read_polygons(path, GEO, layer="nope", label="f.gpkg")
