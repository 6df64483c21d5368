"""QGIS styles (.qml): class rasters (paletted) and continuous ones (a ramp).

:func:`write_qml` styles class rasters (paletted);
:func:`write_ramp_qml` styles a quantity (flow depth, speed, deposit): a
QGIS "singleband pseudocolor" renderer whose interpolated ramp is sampled
from a Matplotlib colour map, whose legend labels carry the units, and where
the value 0 (never reached) is fully transparent so the hillshade or basemap
shows through. Saved beside a raster with the same stem, QGIS applies it when
the raster is opened.
"""

import math
import xml.etree.ElementTree as ET
from pathlib import Path

from matplotlib import colormaps
from matplotlib.colors import to_hex

from .atomic import atomic_path, parse_color

__all__ = ["write_qml", "write_ramp_qml", "nice_maximum", "qml_renderer", "save_qml"]


def write_qml(path, classes):
    """Write a QGIS 3 style (.qml) for a paletted raster, atomically.

    Save it beside a raster with the same stem (``landcover.tif`` +
    ``landcover.qml``) and QGIS applies it when the raster is opened.

    Parameters
    ----------
    path : path-like
    classes : dict
        ``{value: (label, "#rrggbb")}``.

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> import tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = write_qml(pathlib.Path(tmp) / "x.qml", {1: ("forest", "#1b9e77")})
    ...     lines = out.read_text().splitlines()
    ...     print([line.strip() for line in lines if "paletteEntry" in line])
    ['<paletteEntry value="1" color="#1b9e77" label="forest" alpha="255" />']
    """
    qgis, renderer = qml_renderer("paletted")
    ET.SubElement(renderer, "rasterTransparency")
    palette = ET.SubElement(renderer, "colorPalette")
    for value, (label, color) in sorted(classes.items()):
        r, g, b, a = parse_color(color)
        ET.SubElement(
            palette,
            "paletteEntry",
            value=str(int(value)),
            color=f"#{r:02x}{g:02x}{b:02x}",
            label=str(label),
            alpha=str(a),
        )
    return save_qml(path, qgis)


def qml_renderer(kind, **attributes):
    """A QGIS 3 style document and its ``rasterrenderer`` of type ``kind``.

    Fill the renderer, then write the document with :func:`save_qml`.

    Returns
    -------
    qgis, renderer : xml.etree.ElementTree.Element
    """
    qgis = ET.Element("qgis", version="3.28", styleCategories="AllStyleCategories")
    pipe = ET.SubElement(qgis, "pipe")
    renderer = ET.SubElement(
        pipe,
        "rasterrenderer",
        type=kind,
        band="1",
        opacity="1",
        alphaBand="-1",
        **attributes,
        nodataColor="",
    )
    return qgis, renderer


def save_qml(path, qgis):
    """Close the pipe of a :func:`qml_renderer` document and write it atomically."""
    pipe = qgis.find("pipe")
    ET.SubElement(pipe, "brightnesscontrast", brightness="0", contrast="0", gamma="1")
    ET.SubElement(pipe, "huesaturation", saturation="0", grayscaleMode="0")
    ET.SubElement(pipe, "rasterresampler", maxOversampling="2")
    ET.SubElement(qgis, "blendMode").text = "0"
    ET.indent(qgis)
    text = "<!DOCTYPE qgis PUBLIC 'http://mrcc.com/qgis.dtd' 'SYSTEM'>\n"
    text += ET.tostring(qgis, encoding="unicode") + "\n"
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def nice_maximum(value):
    """The smallest of 1, 2, 2.5, 5 x 10**k at or above ``value`` (> 0).

    The top of a colour ramp; 1 for a raster with nothing above 0.

    Examples
    --------
    >>> [nice_maximum(v) for v in (0.0, 0.3, 2.2, 7.0, 12.0)]
    [1.0, 0.5, 2.5, 10.0, 20.0]
    """
    value = float(value)
    if not math.isfinite(value) or value <= 0:
        return 1.0
    scale = 10.0 ** math.floor(math.log10(value))
    for step in (1.0, 2.0, 2.5, 5.0, 10.0):
        if step * scale >= value * (1 - 1e-12):
            return float(step * scale)
    return float(10.0 * scale)  # pragma: no cover - the loop always returns


def _label(value, units):
    text = f"{value:.3g}"
    return f"{text} {units}" if units else text


def write_ramp_qml(path, *, maximum, units, cmap="viridis", steps=6):
    """Write a QGIS 3 pseudocolour style for a continuous raster, atomically.

    Parameters
    ----------
    path : path-like
    maximum : float
        Top of the ramp (values above get its last colour); see
        :func:`nice_maximum`.
    units : str
        Units, written into every legend label (``"0.5 m"``) and as the
        legend's suffix.
    cmap : str, optional
        A Matplotlib colour map name.
    steps : int, optional
        Colour stops from 0 to ``maximum``.

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> import tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = write_ramp_qml(pathlib.Path(tmp) / "d.qml", maximum=2.0,
    ...                          units="m", steps=3)
    ...     text = out.read_text()
    >>> [line.split('label="')[1].split('"')[0]
    ...  for line in text.splitlines() if "<item " in line]
    ['0 m', '1 m', '2 m']
    >>> 'percentTransparent="100"' in text
    True
    """
    maximum = float(maximum)
    if not (math.isfinite(maximum) and maximum > 0):
        raise ValueError(f"{path}: ramp maximum must be > 0, got {maximum!r}")
    if int(steps) < 2:
        raise ValueError(f"{path}: a ramp needs at least 2 steps, got {steps!r}")
    ramp = colormaps[cmap]
    qgis, renderer = qml_renderer(
        "singlebandpseudocolor",
        classificationMin="0",
        classificationMax=repr(maximum),
    )
    transparency = ET.SubElement(renderer, "rasterTransparency")
    single = ET.SubElement(transparency, "singleValuePixelList")
    ET.SubElement(single, "pixelListEntry", min="0", max="0", percentTransparent="100")
    origin = ET.SubElement(renderer, "minMaxOrigin")
    for tag, text in (
        ("limits", "None"),
        ("extent", "WholeRaster"),
        ("statAccuracy", "Estimated"),
        ("cumulativeCutLower", "0.02"),
        ("cumulativeCutUpper", "0.98"),
        ("stdDevFactor", "2"),
    ):
        ET.SubElement(origin, tag).text = text
    shader = ET.SubElement(ET.SubElement(renderer, "rastershader"), "colorrampshader")
    shader.attrib.update(
        {
            "colorRampType": "INTERPOLATED",
            "classificationMode": "1",
            "clip": "0",
            "minimumValue": "0",
            "maximumValue": repr(maximum),
            "labelPrecision": "3",
        }
    )
    n = int(steps)
    for i in range(n):
        value = maximum * i / (n - 1)
        ET.SubElement(
            shader,
            "item",
            value=repr(value),
            color=to_hex(ramp(i / (n - 1))),
            alpha="255",
            label=_label(value, units),
        )
    legend = ET.SubElement(shader, "rampLegendSettings")
    legend.attrib.update(
        {
            "minimumLabel": "",
            "maximumLabel": "",
            "prefix": "",
            "suffix": f" {units}" if units else "",
            "orientation": "2",
            "direction": "0",
            "useContinuousLegend": "1",
        }
    )
    return save_qml(path, qgis)
