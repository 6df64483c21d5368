"""Open a run's outputs in QGIS, check them, and render a map: PyQGIS only.

Run by the *system* Python that has PyQGIS (Debian's python3-qgis), not the
project's venv:

    QT_QPA_PLATFORM=offscreen /usr/bin/python3 tests/qgis_check.py OUTDIR PNG \\
        [--dem DEM] [--title TEXT] [--width PIXELS]

Checks, for every GeoTIFF in OUTDIR and every layer of OUTDIR/results.gpkg:
the layer is valid, its CRS authid is the reference CRS, a raster's extent is
the reference bounds (within 1e-6 m) and a vector layer lies within them. The
reference is the DEM (--dem) or, without it, OUTDIR/max_flow_depth.tif (the
outputs share the DEM grid). The .qml beside a raster (error_classes.qml,
affected.qml) is applied with loadNamedStyle: it must load, leave a
'paletted' renderer and label every class. Then renders error_classes (over
a hillshade of the DEM when --dem is given) with the particle tracks and the
observed outline to PNG, with a small legend.

Prints a JSON summary to stdout; exits 1 when any check fails, 2 on bad
arguments or when QGIS cannot start. Used by tests/test_qgis.py, and to render
docs/img/qgis_*.png for docs/gis.md.
"""

import argparse
import gc
import json
import os
import sqlite3
import sys
from pathlib import Path

TOL = 1e-6
RENDER_ORDER = ("particle_tracks", "observed")  # drawn over error_classes


def parse_args(argv):
    ap = argparse.ArgumentParser(prog="qgis_check.py", description=__doc__)
    ap.add_argument("outdir", type=Path, help="a run's output folder")
    ap.add_argument("png", type=Path, help="the map to write")
    ap.add_argument("--dem", type=Path, help="the DEM: reference CRS and bounds")
    ap.add_argument(
        "--title",
        default=None,
        help="map title (default: folder name); parameters and accuracy index "
        "from scores.json follow it",
    )
    ap.add_argument("--width", type=int, default=800, help="map width (pixels)")
    return ap.parse_args(argv)


def gpkg_layers(path):
    """Names of the feature tables of a GeoPackage (stdlib sqlite3)."""
    con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        rows = con.execute(
            "SELECT table_name FROM gpkg_contents WHERE data_type = 'features' "
            "ORDER BY table_name"
        ).fetchall()
    finally:
        con.close()
    return [r[0] for r in rows]


def extent_tuple(rect):
    return [rect.xMinimum(), rect.yMinimum(), rect.xMaximum(), rect.yMaximum()]


def same_extent(a, b):
    return all(abs(x - y) <= TOL for x, y in zip(a, b, strict=True))


def within(a, b):
    return (
        a[0] >= b[0] - TOL
        and a[1] >= b[1] - TOL
        and a[2] <= b[2] + TOL
        and a[3] <= b[3] + TOL
    )


class Checker:
    """Collects the layers and the failures of the checks."""

    def __init__(self, ref_crs, ref_extent):
        self.ref_crs = ref_crs
        self.ref_extent = ref_extent
        self.errors = []
        self.rasters = {}
        self.vectors = {}
        self.layers = {}

    def fail(self, what, problem):
        self.errors.append(f"{what}: {problem}")

    def raster(self, path):
        from qgis.core import QgsRasterLayer

        layer = QgsRasterLayer(str(path), path.stem)
        info = {"valid": layer.isValid()}
        self.rasters[path.name] = info
        if not layer.isValid():
            self.fail(path.name, "not a valid raster layer in QGIS")
            return
        info["crs"] = layer.crs().authid()
        info["extent"] = extent_tuple(layer.extent())
        info["size"] = [layer.width(), layer.height()]
        if info["crs"] != self.ref_crs:
            self.fail(path.name, f"CRS {info['crs']}, the DEM's is {self.ref_crs}")
        if not same_extent(info["extent"], self.ref_extent):
            self.fail(path.name, f"extent {info['extent']} is not {self.ref_extent}")
        qml = path.with_suffix(".qml")
        if qml.is_file():
            msg, ok = layer.loadNamedStyle(str(qml))
            renderer = layer.renderer()
            info["style"] = {"qml": qml.name, "ok": bool(ok), "message": msg}
            info["renderer"] = renderer.type()
            if not ok:
                self.fail(qml.name, f"loadNamedStyle failed: {msg}")
            elif renderer.type() == "singlebandpseudocolor":
                shader = renderer.shader().rasterShaderFunction()
                items = [
                    {"value": i.value, "color": i.color.name(), "label": i.label}
                    for i in shader.colorRampItemList()
                ]
                info["ramp"] = items
                transparent = layer.renderer().rasterTransparency()
                info["zero_transparent"] = bool(
                    transparent is not None and transparent.alphaValue(0.0) == 0
                )
                if not items or not all(i["label"] for i in items):
                    self.fail(qml.name, "the colour ramp has no labels")
            elif renderer.type() != "paletted":
                self.fail(
                    qml.name,
                    f"renderer is {renderer.type()!r}, not 'paletted' "
                    "or 'singlebandpseudocolor'",
                )
            else:
                classes = [
                    {"value": c.value, "color": c.color.name(), "label": c.label}
                    for c in renderer.classes()
                ]
                info["classes"] = classes
                if not classes or not all(c["label"] for c in classes):
                    self.fail(qml.name, "the paletted classes have no labels")
        self.layers[path.stem] = layer

    def vector(self, gpkg, name):
        from qgis.core import QgsVectorLayer

        layer = QgsVectorLayer(f"{gpkg}|layername={name}", name, "ogr")
        info = {"valid": layer.isValid()}
        self.vectors[name] = info
        if not layer.isValid():
            self.fail(f"{gpkg.name}|{name}", "not a valid vector layer in QGIS")
            return
        info["crs"] = layer.crs().authid()
        info["features"] = layer.featureCount()
        info["geometry"] = layer.geometryType()
        from qgis.core import QgsWkbTypes

        info["wkb_type"] = QgsWkbTypes.displayString(layer.wkbType())
        info["has_m"] = QgsWkbTypes.hasM(layer.wkbType())
        info["datetime_fields"] = [
            f.name() for f in layer.fields() if f.typeName().lower() == "datetime"
        ]
        if info["crs"] != self.ref_crs:
            self.fail(f"{gpkg.name}|{name}", f"CRS {info['crs']}, not {self.ref_crs}")
        if info["features"]:
            info["extent"] = extent_tuple(layer.extent())
            if not within(info["extent"], self.ref_extent):
                self.fail(
                    f"{gpkg.name}|{name}",
                    f"extent {info['extent']} leaves the DEM {self.ref_extent}",
                )
        self.layers[name] = layer


def style_vectors(layers):
    from qgis.core import QgsFillSymbol, QgsLineSymbol, QgsSingleSymbolRenderer

    if "particle_tracks" in layers:
        line = QgsLineSymbol.createSimple(
            {"color": "40,40,40,170", "width": "0.15", "width_unit": "MM"}
        )
        layers["particle_tracks"].setRenderer(QgsSingleSymbolRenderer(line))
    if "observed" in layers:
        fill = QgsFillSymbol.createSimple(
            {
                "color": "0,0,0,0",
                "outline_color": "0,0,0,255",
                "outline_width": "0.5",
                "outline_width_unit": "MM",
            }
        )
        layers["observed"].setRenderer(QgsSingleSymbolRenderer(fill))


def hillshade(dem_path):
    from qgis.core import (
        QgsBilinearRasterResampler,
        QgsHillshadeRenderer,
        QgsRasterLayer,
    )

    layer = QgsRasterLayer(str(dem_path), "hillshade")
    if not layer.isValid():
        return None
    layer.setRenderer(QgsHillshadeRenderer(layer.dataProvider(), 1, 315, 45))
    # Shade at the DEM's cells and smooth the shade, rather than shading
    # nearest-neighbour steps when zoomed in.
    layer.resampleFilter().setZoomedInResampler(QgsBilinearRasterResampler())
    return layer


def draw_legend(image, titles, classes, has_tracks, has_observed):
    from qgis.PyQt.QtCore import QRectF, Qt
    from qgis.PyQt.QtGui import QColor, QFont, QFontMetrics, QPainter, QPen

    entries = [("fill", QColor(c["color"]), c["label"]) for c in classes]
    if has_observed:
        entries.append(("outline", QColor("black"), "observed"))
    if has_tracks:
        entries.append(("line", QColor(40, 40, 40), "particle tracks"))
    painter = QPainter(image)
    painter.setRenderHint(QPainter.Antialiasing)
    scale = image.width() / 800
    font = QFont("DejaVu Sans")
    font.setPixelSize(max(10, round(14 * scale)))
    painter.setFont(font)
    row = round(20 * scale)
    pad = round(8 * scale)
    metrics = QFontMetrics(font)
    text_w = max(
        [metrics.horizontalAdvance(t) for t in titles]
        + [row * 1.3 + metrics.horizontalAdvance(e[2]) for e in entries]
    )
    lines = len(titles) + len(entries)
    box = QRectF(pad, pad, text_w + 3 * pad, row * lines + pad)
    painter.setPen(QPen(QColor(90, 90, 90)))
    painter.setBrush(QColor(255, 255, 255, 225))
    painter.drawRect(box)
    painter.setPen(QColor("black"))
    for k, text in enumerate(titles):
        where = QRectF(2 * pad, pad + k * row + 2, box.width(), row)
        painter.drawText(where, Qt.AlignVCenter, text)
    for k, (kind, colour, label) in enumerate(entries, start=len(titles)):
        y = pad + k * row + 2
        swatch = QRectF(2 * pad, y + 0.2 * row, 0.9 * row, 0.6 * row)
        if kind == "fill":
            painter.setPen(QPen(QColor(90, 90, 90)))
            painter.setBrush(colour)
            painter.drawRect(swatch)
        elif kind == "outline":
            painter.setPen(QPen(colour, max(1.5, 2 * scale)))
            painter.setBrush(Qt.NoBrush)
            painter.drawRect(swatch)
        else:
            painter.setPen(QPen(colour, max(1.0, scale)))
            painter.drawLine(swatch.bottomLeft(), swatch.topRight())
        painter.setPen(QColor("black"))
        painter.drawText(
            QRectF(2 * pad + row * 1.3, y, box.width(), row), Qt.AlignVCenter, label
        )
    painter.end()


def run_line(outdir):
    """``"n 0.1, i_cr 6°: accuracy index 36.5 %"`` from scores.json, or None."""
    try:
        scores = json.loads((outdir / "scores.json").read_text())
        p = scores["parameters"]
        return (
            f"n {p['manning_n']:g}, i_cr {p['critical_angle_deg']:g}\u00b0: "
            f"accuracy index {scores['accuracy_index']:.1f} %"
        )
    except (OSError, ValueError, KeyError, TypeError):
        return None


def render(checker, png, *, dem, titles, width):
    from qgis.core import QgsMapRendererParallelJob, QgsMapSettings, QgsRectangle
    from qgis.PyQt.QtCore import QSize
    from qgis.PyQt.QtGui import QColor

    layers = checker.layers
    if "error_classes" not in layers:
        checker.fail("map", "no error_classes.tif to render")
        return None
    style_vectors(layers)
    stack = [layers[n] for n in RENDER_ORDER if n in layers]
    classes_layer = layers["error_classes"]
    stack.append(classes_layer)
    shade = hillshade(dem) if dem else None
    if shade is not None:
        classes_layer.renderer().setOpacity(0.7)
        stack.append(shade)
    x0, y0, x1, y1 = checker.ref_extent
    height = max(1, round(width * (y1 - y0) / (x1 - x0)))
    settings = QgsMapSettings()
    settings.setLayers(stack)
    settings.setDestinationCrs(classes_layer.crs())
    settings.setExtent(QgsRectangle(x0, y0, x1, y1))
    settings.setOutputSize(QSize(width, height))
    settings.setBackgroundColor(QColor("white"))
    job = QgsMapRendererParallelJob(settings)
    job.start()
    job.waitForFinished()
    image = job.renderedImage()
    classes = checker.rasters["error_classes.tif"].get("classes", [])
    draw_legend(
        image, titles, classes, "particle_tracks" in layers, "observed" in layers
    )
    png.parent.mkdir(parents=True, exist_ok=True)
    tmp = png.with_name(f".{png.name}.tmp.png")
    if not image.save(str(tmp), "PNG"):
        checker.fail(png.name, "QImage.save failed")
        return None
    os.replace(tmp, png)
    return [image.width(), image.height()]


def reference(args):
    from qgis.core import QgsRasterLayer

    path = args.dem or args.outdir / "max_flow_depth.tif"
    layer = QgsRasterLayer(str(path), "reference")
    if not layer.isValid():
        return None, None, str(path)
    return layer.crs().authid(), extent_tuple(layer.extent()), str(path)


def run(args):
    """The checks and the map; returns (summary or None, exit code)."""
    from qgis.core import Qgis

    ref_crs, ref_extent, ref_path = reference(args)
    if ref_crs is None:
        print(f"qgis_check.py: error: {ref_path}: not a raster", file=sys.stderr)
        return None, 2
    checker = Checker(ref_crs, ref_extent)
    for tif in sorted(args.outdir.glob("*.tif")):
        checker.raster(tif)
    gpkg = args.outdir / "results.gpkg"
    names = gpkg_layers(gpkg) if gpkg.is_file() else []
    if not names:
        checker.fail(gpkg.name, "missing or without feature layers")
    for name in names:
        checker.vector(gpkg, name)
    size = render(
        checker,
        args.png,
        dem=args.dem,
        titles=[args.title or args.outdir.name]
        + [t for t in [run_line(args.outdir)] if t],
        width=args.width,
    )
    summary = {
        "qgis_version": Qgis.QGIS_VERSION,
        "reference": {"path": ref_path, "crs": ref_crs, "extent": ref_extent},
        "rasters": checker.rasters,
        "vectors": checker.vectors,
        "png": str(args.png) if size else None,
        "png_size": size,
        "errors": checker.errors,
    }
    checker.layers.clear()  # QGIS layers must go before exitQgis
    return summary, 1 if checker.errors else 0


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    if not args.outdir.is_dir():
        print(f"qgis_check.py: error: {args.outdir}: not a folder", file=sys.stderr)
        return 2
    # A check must not write beside what it checks: no GDAL .aux.xml sidecars
    # (QGIS would save the statistics it computes next to the rasters).
    os.environ["GDAL_PAM_ENABLED"] = "NO"
    try:
        from qgis.core import QgsApplication
    except ImportError as exc:
        print(f"qgis_check.py: error: no PyQGIS ({exc})", file=sys.stderr)
        return 2
    app = QgsApplication([], False)
    app.setPrefixPath("/usr", True)
    app.initQgis()
    summary, code = run(args)
    gc.collect()
    if summary is not None:
        print(json.dumps(summary, indent=2), flush=True)
    app.exitQgis()
    return code


if __name__ == "__main__":
    code = main()
    sys.stdout.flush()
    sys.stderr.flush()
    # PyQGIS 3.22 may crash in Python's own teardown after exitQgis: leave now.
    os._exit(code)
