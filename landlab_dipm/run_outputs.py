"""The output folder of a run: rasters, styles, GeoPackage, scores, map.

:func:`write_outputs` writes what :func:`~landlab_dipm.workflow.run_area`
hands it (the component after the run, its scores and error classes) into an
output folder being filled; :func:`track_layers` turns the recorded particle
tracks into the GeoPackage's layers. Split from :mod:`landlab_dipm.workflow`,
which runs the model; nothing here changes a run.
"""

import json
from pathlib import Path

import numpy as np

from .io import OutputFolder, write_geopackage, write_geotiff, write_qml
from .io.outdir import marker
from .io.styles import nice_maximum, write_ramp_qml
from .io.writers import atomic_path
from .manifest import sha256_file, utc_now
from .plotting import plot_error_classes, plot_runout_map
from .postprocess import mask_polygons, patch_table
from .scoring import ERROR_CLASSES
from .track_layers import select_tracks, track_positions
from .track_layers import track_lines_m as track_lines

#: The quantity rasters of a run: file -> (field, dtype, no-data, band
#: description, units, Matplotlib colour map of the .qml ramp).
_RASTERS = {
    "max_flow_depth.tif": (
        "landslide__max_flow_depth",
        "float32",
        -9999.0,
        "maximum flow depth (m)",
        "m",
        "Blues",
    ),
    "max_speed.tif": (
        "landslide__max_speed",
        "float32",
        -9999.0,
        "maximum speed (m/s)",
        "m/s",
        "magma_r",
    ),
    "deposit_thickness.tif": (
        "landslide__deposit_thickness",
        "float32",
        -9999.0,
        "deposit thickness (m)",
        "m",
        "YlOrBr",
    ),
}


def write_outputs(
    out_dir,
    area,
    dipm,
    *,
    simulated,
    summary,
    classes,
    extra=None,
    manifest=None,
    tracks="decimated",
    force=False,
):
    """Write rasters, GeoPackage, scores and maps into ``out_dir`` atomically.

    The folder is filled as a hidden sibling and swapped in at the end, so a
    failure at any point leaves the previous outputs as they were. With
    ``manifest`` (a dict), ``manifest.json`` is written last, with the SHA-256
    of every raster, the end time and the files written (``tool``, ``files``:
    what marks the folder as this tool's output, see
    :mod:`landlab_dipm.io.outdir`). ``force`` replaces a folder holding files
    this tool did not write; the area's own folder is refused even so.
    ``tracks`` is the mode of :func:`~landlab_dipm.track_layers.select_tracks`
    (``"none"``: no ``particle_tracks`` and ``particle_positions`` layers).
    """
    geo = area.geo
    at = dipm.grid.at_node
    valid = np.isfinite(at["topographic__elevation"])
    with OutputFolder(
        out_dir, force=force, areas=[area.config.root], kind="run"
    ) as tmp:
        tmp = Path(tmp)
        for fname, (field_name, dtype, nodata, desc, units, cmap) in _RASTERS.items():
            values = np.where(valid, at[field_name], nodata)
            write_geotiff(
                tmp / fname,
                values,
                geo,
                dtype=dtype,
                nodata=nodata,
                description=desc,
                units=units,
                cog=True,
            )
            top = np.nanmax(np.where(valid, at[field_name], np.nan), initial=0.0)
            write_ramp_qml(
                (tmp / fname).with_suffix(".qml"),
                maximum=nice_maximum(top),
                units=units,
                cmap=cmap,
            )
        aff = np.where(valid, simulated.astype(np.uint8), 255).astype(np.uint8)
        write_geotiff(
            tmp / "affected.tif",
            aff,
            geo,
            dtype="uint8",
            nodata=255,
            colormap={0: (255, 255, 255, 0), 1: (230, 120, 20, 255)},
            description="simulated affected area (1)",
            units="1",
            cog=True,
        )
        write_qml(
            tmp / "affected.qml",
            {0: ("not affected", "#ffffff"), 1: ("affected", "#e67814")},
        )
        layers = {"failures": area.failures}
        if tracks != "none":
            layers.update(track_layers(dipm, geo, tracks))
        layers["affected_area"] = mask_polygons(
            simulated & valid, geo, attributes={"kind": "simulated"}
        )
        if classes is not None:
            cmap = {0: (0, 0, 0, 0)}
            for code, (_, colour) in ERROR_CLASSES.items():
                cmap[code] = (*_rgb(colour), 255)
            write_geotiff(
                tmp / "error_classes.tif",
                classes,
                geo,
                dtype="uint8",
                nodata=0,
                colormap=cmap,
                description="1 TP, 2 FP, 3 FN, 4 TN",
                units="class",
                cog=True,
            )
            write_qml(
                tmp / "error_classes.qml",
                {c: (lab, col) for c, (lab, col) in ERROR_CLASSES.items()},
            )
            kinds, labels = _covariate_kinds(area)
            for name, code in (("false_positive", 2), ("false_negative", 3)):
                layers[name] = patch_table(
                    classes == code, geo, area.covariates, kinds=kinds, classes=labels
                )
            layers["observed"] = area.observed
            plot_error_classes(
                tmp / "error_classes.png",
                classes,
                shape=geo.shape,
                grid_geometry=geo.grid_geometry,
                elevation=at["topographic__elevation"],
                title=f"{area.name}: error classes",
                crs=geo.crs,
            )
        write_geopackage(tmp / "results.gpkg", layers)
        text = None
        if summary is not None:
            text = {
                "accuracy index (%)": summary["accuracy_index"],
                "n": summary["parameters"]["manning_n"],
                "i_cr (deg)": summary["parameters"]["critical_angle_deg"],
            }
        if not dipm.at_rest:
            text = {
                **(text or {}),
                "NOT AT REST": f"still moving at {dipm.time:.0f} s (max_time)",
            }
        plot_runout_map(
            tmp / "map.png",
            elevation=at["topographic__elevation"],
            shape=geo.shape,
            grid_geometry=geo.grid_geometry,
            source_mask=area.failure_ids_at_node >= 0,
            simulated_mask=simulated,
            observed_mask=None
            if area.observed_mask is None
            else area.observed_mask.astype(bool),
            title=f"{area.name}",
            extra_text=text,
            crs=geo.crs,
        )
        report = dict(summary or {"area": area.name})
        report.update(extra or {})
        with atomic_path(tmp / "scores.json") as p:
            Path(p).write_text(json.dumps(report, indent=2, allow_nan=False))
        if manifest is not None:
            manifest["outputs"] = {
                f.name: sha256_file(f) for f in sorted(tmp.glob("*.tif"))
            }
            manifest["finished"] = utc_now()
            manifest.update(
                marker("run", [f.name for f in tmp.iterdir() if f.is_file()])
            )
            with atomic_path(tmp / "manifest.json") as p:
                Path(p).write_text(json.dumps(manifest, indent=2, allow_nan=False))
    return Path(out_dir)


def _rgb(colour):
    colour = colour.lstrip("#")
    return tuple(int(colour[i : i + 2], 16) for i in (0, 2, 4))


def _covariate_kinds(area):
    """Kinds (None where area.toml gives none) and class labels of the covariates."""
    specs = area.config.covariates
    kinds = {n: (s.kind if s.kind_given else None) for n, s in specs.items()}
    return kinds, {n: dict(s.classes) for n, s in specs.items()}


def track_layers(dipm, geo, mode):
    """``particle_tracks`` (lines, M = time) and ``particle_positions`` of a run."""
    records = select_tracks(dipm.tracks.tracks(), mode, min_step=geo.dx / 2)
    source = _source_of_pid(dipm, records)
    return {
        "particle_tracks": track_lines(records, geo.crs, source_of_pid=source),
        "particle_positions": track_positions(records, geo.crs, source_of_pid=source),
    }


def _source_of_pid(dipm, tracks):
    """The failure of every particle id in ``tracks`` (-1 if unknown).

    Sized by the tracks too: particles that left the grid are dropped from
    the live state but their tracks remain.
    """
    p = dipm.particles
    top = max(
        int(p.pid.max()) if p.size else -1,
        int(tracks["pid"].max()) if tracks.size else -1,
    )
    out = np.full(top + 1, -1, dtype=np.int64)
    out[p.pid] = p.source
    return out
