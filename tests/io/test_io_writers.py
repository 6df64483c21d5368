"""Atomic writers: GeoTIFF, QML, GeoPackage, output folder."""

import xml.etree.ElementTree as ET

import geopandas as gpd
import numpy as np
import pyogrio
import pytest
import rasterio
from affine import Affine
from io_helpers import CRS, DX, NCOLS, NROWS, TRANSFORM, box_at, dem_values, polygons
from io_helpers import write_raster as write_input

import landlab_dipm.io.writers as writers
from landlab_dipm.io.raster import RasterGeo, read_dem
from landlab_dipm.io.writers import (
    OutputFolder,
    atomic_path,
    write_geopackage,
    write_geotiff,
    write_qml,
)

GEO = RasterGeo(CRS, TRANSFORM, (NROWS, NCOLS), DX)


def listing(folder):
    return sorted(p.name for p in folder.iterdir())


class Boom(Exception):
    pass


# --- atomic_path -------------------------------------------------------------


def test_atomic_path_temp_name_and_replace(tmp_path):
    final = tmp_path / "out" / "depth.tif"
    with atomic_path(final) as tmp:
        assert tmp.parent == final.parent
        assert tmp.name.startswith(".depth.tif.") and tmp.name.endswith(".tmp.tif")
        tmp.write_text("new")
        assert not final.exists()
    assert final.read_text() == "new" and listing(final.parent) == ["depth.tif"]


@pytest.mark.parametrize("exc", [Boom, KeyboardInterrupt])
def test_atomic_path_failure_keeps_previous(tmp_path, exc):
    final = tmp_path / "a.txt"
    final.write_text("old")
    with pytest.raises(exc):
        with atomic_path(final) as tmp:
            tmp.write_text("half")
            raise exc()
    assert final.read_text() == "old" and listing(tmp_path) == ["a.txt"]


def test_atomic_path_nothing_written(tmp_path):
    with pytest.raises(FileNotFoundError):
        with atomic_path(tmp_path / "a.txt"):
            pass
    assert listing(tmp_path) == []


# --- write_geotiff ------------------------------------------------------------


def test_geotiff_overlays_the_input_exactly(tmp_path):
    dem = write_input(tmp_path / "dem.tif", dem_values(), nodata=-9999.0)
    grid, geo = read_dem(dem)
    z = grid.at_node["topographic__elevation"]
    out = write_geotiff(tmp_path / "copy.tif", z, geo, dtype="float64")
    with rasterio.open(dem) as a, rasterio.open(out) as b:
        assert b.transform == a.transform and b.crs == a.crs
        assert b.shape == a.shape
        np.testing.assert_array_equal(b.read(1), a.read(1))
    grid2, geo2 = read_dem(out)
    assert geo2 == geo
    np.testing.assert_array_equal(grid2.at_node["topographic__elevation"], z)


def test_geotiff_gdal_properties(tmp_path):
    values = np.arange(NROWS * NCOLS, dtype=float)
    values[3] = np.nan
    out = write_geotiff(tmp_path / "h.tif", values, GEO, description="flow depth (m)")
    with rasterio.open(out) as src:
        assert src.crs.to_epsg() == 32654 and src.transform == TRANSFORM
        assert src.dtypes == ("float32",) and np.isnan(src.nodata)
        assert src.compression.value == "DEFLATE"
        assert src.profile["tiled"] is True
        assert src.block_shapes == [(16, 16)]
        assert src.overviews(1) == [2, 4]  # 8 does not fit 6 rows
        assert src.descriptions == ("flow depth (m)",)
        assert src.tags(ns="rio_overview")["resampling"] == "average"
        band = src.read(1)
    back = GEO.to_node_order(band)
    assert np.isnan(back[3])
    np.testing.assert_array_equal(np.delete(back, 3), np.delete(values, 3))


def test_geotiff_large_raster_uses_256_tiles(tmp_path):
    geo = RasterGeo(CRS, TRANSFORM, (300, 520), DX)
    out = write_geotiff(tmp_path / "big.tif", np.zeros(300 * 520), geo)
    with rasterio.open(out) as src:
        assert src.block_shapes == [(256, 256)]
        assert src.overviews(1) == [2, 4, 8]


def test_geotiff_uint8_colormap_nearest(tmp_path):
    classes = np.arange(NROWS * NCOLS) % 3 + 1.0
    classes[0] = np.nan
    out = write_geotiff(
        tmp_path / "c.tif",
        classes,
        GEO,
        dtype="uint8",
        colormap={1: "#ff0000", 2: (0, 255, 0), 3: (0, 0, 255, 128)},
    )
    with rasterio.open(out) as src:
        assert src.dtypes == ("uint8",) and src.nodata == 255
        cmap = src.colormap(1)
        # GeoTIFF colour tables hold RGB only: alpha reads back as 255.
        assert cmap[1] == (255, 0, 0, 255) and cmap[3][:3] == (0, 0, 255)
        assert src.tags(ns="rio_overview")["resampling"] == "nearest"
        assert set(np.unique(src.read(1, out_shape=(3, 4)))) <= {1, 2, 3, 255}
        back = GEO.to_node_order(src.read(1))
    assert back[0] == 255
    np.testing.assert_array_equal(back[1:], classes[1:])


def test_geotiff_refuses_bad_input(tmp_path):
    with pytest.raises(ValueError, match="values for a grid of 6 x 8"):
        write_geotiff(tmp_path / "x.tif", np.zeros(5), GEO)
    with pytest.raises(ValueError, match="do not fit in uint8"):
        write_geotiff(tmp_path / "x.tif", np.full(48, 300.0), GEO, dtype="uint8")
    with pytest.raises(ValueError, match="colour table"):
        write_geotiff(tmp_path / "x.tif", np.zeros(48), GEO, colormap={0: "#000000"})
    assert listing(tmp_path) == []


def test_geotiff_failure_mid_write_keeps_previous(tmp_path, monkeypatch):
    final = write_geotiff(tmp_path / "h.tif", np.ones(48), GEO)

    def broken(self, *args, **kwargs):
        raise Boom("disk full")

    monkeypatch.setattr(rasterio.io.DatasetWriter, "build_overviews", broken)
    with pytest.raises(Boom):
        write_geotiff(final, np.full(48, 2.0), GEO)
    assert listing(tmp_path) == ["h.tif"]
    with rasterio.open(final) as src:
        assert (src.read(1) == 1).all()


# --- write_qml ----------------------------------------------------------------


def test_qml_paletted_renderer(tmp_path):
    out = write_qml(
        tmp_path / "c.qml", {2: ("grass", "#00ff00"), 1: ("forest", "#1B9E77")}
    )
    root = ET.parse(out).getroot()
    assert root.tag == "qgis"
    renderer = root.find("pipe/rasterrenderer")
    assert renderer.get("type") == "paletted" and renderer.get("band") == "1"
    entries = [e.attrib for e in renderer.find("colorPalette")]
    assert entries == [
        {"value": "1", "color": "#1b9e77", "label": "forest", "alpha": "255"},
        {"value": "2", "color": "#00ff00", "label": "grass", "alpha": "255"},
    ]


def test_qml_escapes_labels_and_checks_colours(tmp_path):
    out = write_qml(tmp_path / "c.qml", {1: ('a < b & "c"', "#000000")})
    entry = ET.parse(out).getroot().find("pipe/rasterrenderer/colorPalette")[0]
    assert entry.get("label") == 'a < b & "c"'
    with pytest.raises(ValueError, match="colour"):
        write_qml(tmp_path / "d.qml", {1: ("x", "red")})
    assert not (tmp_path / "d.qml").exists()


# --- write_geopackage -----------------------------------------------------------


def test_geopackage_all_layers(tmp_path):
    a = polygons([box_at(0, 0, 1, 1)], kind=["a"])
    b = polygons([box_at(1, 1, 2, 2), box_at(2, 2, 3, 3)], kind=["b", "c"])
    out = write_geopackage(tmp_path / "r.gpkg", {"first": a, "second": b})
    assert listing(tmp_path) == ["r.gpkg"]
    assert len(gpd.read_file(out, layer="second")) == 2
    assert gpd.read_file(out, layer="first").crs.to_epsg() == 32654


def test_geopackage_failure_mid_write_keeps_previous(tmp_path):
    final = write_geopackage(
        tmp_path / "r.gpkg", {"old": polygons([box_at(0, 0, 1, 1)])}
    )

    class Exploding:
        def to_file(self, *args, **kwargs):
            raise Boom("half way")

    with pytest.raises(Boom):
        write_geopackage(
            final, {"new": polygons([box_at(1, 1, 2, 2)]), "x": Exploding()}
        )
    assert listing(tmp_path) == ["r.gpkg"]

    assert [str(n) for n, _ in pyogrio.list_layers(final)] == ["old"]


# --- OutputFolder ---------------------------------------------------------------


def test_output_folder_replaces_previous_on_success(tmp_path):
    final = tmp_path / "outputs" / "tiny"
    with OutputFolder(final) as work:
        (work / "stale.txt").write_text("old")
    with OutputFolder(final) as work:
        assert work.parent == final.parent and work.name.startswith(".tiny.")
        (work / "new.txt").write_text("new")
        assert (final / "stale.txt").exists()  # untouched until the end
    assert listing(final) == ["manifest.json", "new.txt"]
    assert listing(final.parent) == ["tiny"]


def test_output_folder_failure_keeps_previous(tmp_path):
    final = tmp_path / "tiny"
    with OutputFolder(final) as work:
        (work / "depth.tif").write_text("previous run")
    with pytest.raises(Boom):
        with OutputFolder(final) as work:
            write_geotiff(work / "depth.tif", np.ones(48), GEO)
            raise Boom("crash after the first file")
    assert listing(final) == ["depth.tif", "manifest.json"]
    assert (final / "depth.tif").read_text() == "previous run"
    assert listing(tmp_path) == ["tiny"]


def test_output_folder_swap_failure_restores_previous(tmp_path, monkeypatch):
    final = tmp_path / "tiny"
    with OutputFolder(final) as work:
        (work / "a.txt").write_text("previous")
    real_replace = writers.os.replace

    def replace(src, dst):
        if str(src).endswith(".tmp"):
            raise OSError("rename refused")
        return real_replace(src, dst)

    monkeypatch.setattr(writers.os, "replace", replace)
    with pytest.raises(OSError, match="rename refused"):
        with OutputFolder(final) as work:
            (work / "a.txt").write_text("new")
    assert (final / "a.txt").read_text() == "previous"
    assert listing(tmp_path) == ["tiny"]


def test_output_folder_new(tmp_path):
    with OutputFolder(tmp_path / "a" / "b") as work:
        (work / "x").write_text("1")
    assert listing(tmp_path / "a" / "b") == ["manifest.json", "x"]


def test_geotiff_written_on_a_non_grid_geo(tmp_path):
    geo = RasterGeo("EPSG:6691", Affine(5, 0, 400000, 0, -5, 3950000), (2, 2), 5)
    out = write_geotiff(tmp_path / "g.tif", [1, 2, 3, 4], geo, dtype="int16")
    with rasterio.open(out) as src:
        assert src.read(1).tolist() == [[3, 4], [1, 2]] and src.nodata == -32768
        assert src.overviews(1) == [2]
