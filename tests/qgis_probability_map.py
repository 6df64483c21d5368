"""Check a probability folder in QGIS and render its reach map: PyQGIS only.

Run by the *system* Python that has PyQGIS (Debian's python3-qgis):

    QT_QPA_PLATFORM=offscreen /usr/bin/python3 tests/qgis_probability_map.py \\
        PROBDIR PNG --dem DEM [--observed GPKG] [--title TEXT] [--width PIXELS]

PROBDIR is a ``probability/`` folder (landlab_dipm.probability). Every
GeoTIFF in it is checked as tests/qgis_check.py checks a run's (valid, the
DEM's CRS and extent, its .qml loads; here it must give a pseudocolour ramp
with labels and a transparent 0). Then reach_probability.tif is drawn over a
hillshade of the DEM with the observed outline (every layer of GPKG) and a
legend of the ramp. Prints a JSON summary; exits 1 when a check fails, 2 on
bad arguments or when QGIS cannot start. Renders docs/img/qgis_probability_*.png.
Its checks and drawing are tests/qgis_check.py's, imported from beside it
(the script's folder is the first entry of ``sys.path``).
"""

import argparse
import gc
import json
import os
import sys
from pathlib import Path


def parse_args(argv):
    ap = argparse.ArgumentParser(prog="qgis_probability_map.py", description=__doc__)
    ap.add_argument("probdir", type=Path)
    ap.add_argument("png", type=Path)
    ap.add_argument("--dem", type=Path, required=True)
    ap.add_argument("--observed", type=Path, default=None)
    ap.add_argument("--title", default=None)
    ap.add_argument("--width", type=int, default=800)
    return ap.parse_args(argv)


def check(args):
    from qgis.core import QgsRasterLayer
    from qgis_check import Checker, extent_tuple, gpkg_layers

    dem = QgsRasterLayer(str(args.dem), "dem")
    if not dem.isValid():
        return None

    checker = Checker(dem.crs().authid(), extent_tuple(dem.extent()))
    for tif in sorted(args.probdir.glob("*.tif")):
        checker.raster(tif)
        info = checker.rasters[tif.name]
        if info.get("valid") and info.get("renderer") != "singlebandpseudocolor":
            checker.fail(tif.name, f"renderer {info.get('renderer')!r}, not a ramp")
        elif info.get("valid") and not info.get("zero_transparent"):
            checker.fail(tif.name, "the value 0 is not transparent")
    if args.observed is not None:
        for name in gpkg_layers(args.observed):
            checker.vector(args.observed, name)
            checker.layers["observed"] = checker.layers.pop(name)
    return checker


def render(checker, args, titles):
    from qgis.core import QgsMapRendererParallelJob, QgsMapSettings, QgsRectangle
    from qgis.PyQt.QtCore import QSize
    from qgis.PyQt.QtGui import QColor
    from qgis_check import draw_legend, hillshade, style_vectors

    layers = checker.layers
    if "reach_probability" not in layers:
        checker.fail("map", "no reach_probability.tif to render")
        return None
    style_vectors(layers)
    stack = [layers[n] for n in ("observed",) if n in layers]
    stack.append(layers["reach_probability"])
    shade = hillshade(args.dem)
    if shade is not None:
        layers["reach_probability"].renderer().setOpacity(0.85)
        stack.append(shade)
    x0, y0, x1, y1 = checker.ref_extent
    height = max(1, round(args.width * (y1 - y0) / (x1 - x0)))
    settings = QgsMapSettings()
    settings.setLayers(stack)
    settings.setDestinationCrs(layers["reach_probability"].crs())
    settings.setExtent(QgsRectangle(x0, y0, x1, y1))
    settings.setOutputSize(QSize(args.width, height))
    settings.setBackgroundColor(QColor("white"))
    job = QgsMapRendererParallelJob(settings)
    job.start()
    job.waitForFinished()
    image = job.renderedImage()
    ramp = checker.rasters["reach_probability.tif"].get("ramp", [])
    legend = [
        {"color": r["color"], "label": f"{'> 0' if not r['value'] else r['label']}"}
        for r in ramp
    ]
    draw_legend(image, titles, legend, False, "observed" in layers)
    args.png.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.png.with_name(f".{args.png.name}.tmp.png")
    if not image.save(str(tmp), "PNG"):
        checker.fail(args.png.name, "QImage.save failed")
        return None
    os.replace(tmp, args.png)
    return [image.width(), image.height()]


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    if not (args.probdir / "probability.json").is_file():
        print(f"qgis_probability_map.py: error: {args.probdir}: no probability.json")
        return 2
    os.environ["GDAL_PAM_ENABLED"] = "NO"
    from qgis.core import Qgis, QgsApplication

    app = QgsApplication([], False)
    app.setPrefixPath("/usr", True)
    app.initQgis()
    checker = check(args)
    if checker is None:
        print(f"qgis_probability_map.py: error: {args.dem}: not a raster")
        return 2
    meta = json.loads((args.probdir / "probability.json").read_text())
    auc = (meta.get("auroc") or {}).get("reached")
    titles = [args.title or meta["area"]]
    titles.append(
        f"fraction of {meta['runs']} runs that reach the cell"
        + ("" if auc is None else f": AUROC {auc:.3f}")
    )
    size = render(checker, args, titles)
    summary = {
        "qgis_version": Qgis.QGIS_VERSION,
        "rasters": checker.rasters,
        "vectors": checker.vectors,
        "png": str(args.png) if size else None,
        "png_size": size,
        "errors": checker.errors,
    }
    checker.layers.clear()
    gc.collect()
    print(json.dumps(summary, indent=2), flush=True)
    app.exitQgis()
    return 1 if checker.errors else 0


if __name__ == "__main__":
    code = main()
    sys.stdout.flush()
    # PyQGIS 3.22 may crash in Python's own teardown after exitQgis: leave now.
    os._exit(code)
