"""Cloud Optimized GeoTIFF outputs and the continuous-raster styles.

The COG check is rio-cogeo's ``cog_validate``: a pip-installable port of
GDAL's ``validate_cloud_optimized_geotiff.py`` (same rules: tiled, the IFDs
and overviews before the image data, overviews tiled and halving) that runs
on rasterio's own GDAL. GDAL's script needs the GDAL Python bindings
(``osgeo``), which rasterio wheels do not ship.
"""

import xml.etree.ElementTree as ET

import numpy as np
import pytest
import rasterio
from affine import Affine
from rio_cogeo.cogeo import cog_validate

from landlab_dipm.io.raster import RasterGeo
from landlab_dipm.io.styles import nice_maximum, write_ramp_qml
from landlab_dipm.io.writers import write_geotiff

CRS = "EPSG:6680"


def _geo(nrows, ncols):
    return RasterGeo(CRS, Affine(10, 0, 1000, 0, -10, 9000), (nrows, ncols), 10.0)


def test_cog_large_float_raster_is_valid_with_overviews(tmp_path):
    geo = _geo(300, 520)
    values = np.linspace(0, 5, 300 * 520)
    out = write_geotiff(
        tmp_path / "d.tif", values, geo, description="depth", units="m", cog=True
    )
    valid, errors, warnings = cog_validate(str(out), quiet=True)
    assert valid and errors == [] and warnings == []
    with rasterio.open(out) as src:
        assert src.tags(ns="IMAGE_STRUCTURE")["LAYOUT"] == "COG"
        assert src.block_shapes == [(256, 256)]
        assert src.overviews(1) == [2, 4]  # 520 columns: 260, then 130 <= 256
        assert src.descriptions == ("depth",) and src.units == ("m",)
        assert src.compression.name.lower() == "deflate"
        np.testing.assert_array_equal(
            src.read(1), np.flipud(values.reshape(300, 520)).astype("float32")
        )


def test_cog_uint8_keeps_colour_table_and_is_atomic(tmp_path):
    geo = _geo(6, 8)
    out = write_geotiff(
        tmp_path / "a.tif",
        np.arange(48) % 2,
        geo,
        dtype="uint8",
        nodata=255,
        colormap={1: "#e67814"},
        cog=True,
    )
    assert cog_validate(str(out), quiet=True)[0]
    with rasterio.open(out) as src:
        assert src.colormap(1)[1] == (230, 120, 20, 255)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.tif"]


def test_plain_geotiff_has_units_too(tmp_path):
    out = write_geotiff(tmp_path / "s.tif", np.ones(48), _geo(6, 8), units="m/s")
    with rasterio.open(out) as src:
        assert src.units == ("m/s",) and src.driver == "GTiff"


def test_ramp_qml_zero_transparent_units_in_labels(tmp_path):
    out = write_ramp_qml(tmp_path / "v.qml", maximum=5.0, units="m/s", steps=6)
    root = ET.parse(out).getroot()
    renderer = root.find("pipe/rasterrenderer")
    assert renderer.get("type") == "singlebandpseudocolor"
    entry = renderer.find("rasterTransparency/singleValuePixelList/pixelListEntry")
    assert (entry.get("min"), entry.get("max")) == ("0", "0")
    assert entry.get("percentTransparent") == "100"
    items = renderer.findall("rastershader/colorrampshader/item")
    assert [i.get("label") for i in items] == [
        "0 m/s",
        "1 m/s",
        "2 m/s",
        "3 m/s",
        "4 m/s",
        "5 m/s",
    ]
    assert len({i.get("color") for i in items}) == 6


def test_ramp_qml_refuses_bad_maximum(tmp_path):
    with pytest.raises(ValueError, match="maximum"):
        write_ramp_qml(tmp_path / "v.qml", maximum=0.0, units="m")
    assert not list(tmp_path.iterdir())


def test_nice_maximum_rounds_up():
    """Hand-picked: 3.1 -> 5, 0.026 -> 0.05, 1 -> 1, 251 -> 500."""
    assert [nice_maximum(v) for v in (3.1, 0.026, 1.0, 251.0)] == [5, 0.05, 1, 500]


def test_plain_tiled_geotiff_is_not_a_cog(tmp_path):
    """The control: the same data as a tiled GTiff with overviews built after
    the image (write_geotiff without cog) fails the validator."""
    geo = _geo(300, 520)
    out = write_geotiff(tmp_path / "p.tif", np.linspace(0, 5, 300 * 520), geo)
    valid, errors, _ = cog_validate(str(out), quiet=True)
    assert not valid and errors
