"""Step 5 of a synthetic area: the study-area folder (:func:`make_area`)."""

import json
import textwrap
from pathlib import Path

import numpy as np

from .area import make_synthetic_area, truth_run
from .common import (
    COVARIATE_KINDS,
    COVARIATE_UNITS,
    DEFAULT_CRS,
    LANDCOVER_CLASSES,
    TRUTH_FILE,
)
from .observed import degrade_mask, mask_to_polygons

__all__ = ["make_area", "read_truth"]


_README = """# {name}: a SYNTHETIC study area

{intro}

{description}

## How it was made

```bash
{command}
```

{how}

Run the baseline model on it with `python pipelines/run_area.py {name}` (or the
folder's path).
"""


def _readme(
    name, *, place, description, command, terrain, failures, covariates, params
):
    def para(text):
        return textwrap.fill(" ".join(text.split()), width=79, break_on_hyphens=False)

    river = " and a river along it" if terrain.river.any() else ""
    intro = para(
        f"**This is not real data.** It is a procedural stand-in for the GSI 10 m "
        f"DEM and slope-failure map of {place}, which cannot be fetched on the "
        "machines this project is built on. Nothing in it says anything about "
        "the real place."
    )
    how = para(
        f"`landlab_dipm.synthetic.make_area` built the hills, the valley floor{river}, "
        f"{len(failures)} shallow slope failures and the covariates "
        f"({', '.join(covariates)}) from seed {terrain.seed}, on a "
        f"{terrain.shape[0]} x {terrain.shape[1]} grid of {terrain.dx:g} m cells in "
        f"{terrain.crs}. The *observed* affected area (`observed.gpkg`) comes from "
        f"a truth run of the DIPM (n = {params['manning_n']:g}, i_cr = "
        f"{params['critical_angle_deg']:g} deg, d0 = {params['spacing']:g} m) "
        "**with physics the baseline model lacks**, then degraded the way a "
        "mapper's outline is (smoothed, shifted by up to a cell, holes filled). "
        "Which physics that is, and with which parameters, is written only in "
        "`truth.json`, for tests and documentation: a diagnosis must find it from "
        "the data without reading that file."
    )
    return _README.format(
        name=name,
        intro=intro,
        description=para(description) if description else "",
        command=command,
        how=how,
    )


def _write_covariates(folder, terrain, covariates):
    """``covariates/<name>.tif``: land cover with its colours and QGIS style."""
    from ..io.styles import write_qml
    from ..io.writers import write_geotiff

    geo = terrain.geo
    (folder / "covariates").mkdir()
    for cname, values in covariates.items():
        path = folder / "covariates" / f"{cname}.tif"
        if COVARIATE_KINDS[cname] == "categorical":
            colors = {k: v[1] for k, v in LANDCOVER_CLASSES.items()}
            write_geotiff(
                path,
                values.ravel(),
                geo,
                dtype="uint8",
                nodata=0,
                colormap=colors,
                description=cname,
            )
            write_qml(path.with_suffix(".qml"), LANDCOVER_CLASSES)
        else:
            write_geotiff(path, values.ravel(), geo, dtype="float32", description=cname)


def _covariate_tables(names):
    """The ``[covariates.<name>]`` tables of ``area.toml``."""
    tables = {}
    for cname in names:
        table = {"kind": COVARIATE_KINDS[cname], "units": COVARIATE_UNITS.get(cname)}
        if cname == "landcover":
            table["classes"] = {k: v[0] for k, v in LANDCOVER_CLASSES.items()}
        tables[cname] = table
    return tables


def _observed_frame(polygons, crs):
    import geopandas as gpd

    return gpd.GeoDataFrame(
        {
            "id": list(range(1, len(polygons) + 1)),
            "type": ["affected area"] * len(polygons),
            "area_m2": [round(float(p.area), 1) for p in polygons],
        },
        geometry=list(polygons),
        crs=crs,
    )


def make_area(
    out_dir,
    *,
    name,
    shape,
    dx,
    seed,
    hidden_effects=(),
    n_failures=20,
    description="",
    kind="hills",
    river=None,
    manning_n=0.1,
    critical_angle_deg=6.0,
    spacing=5.0,
    xy_of_lower_left=(0.0, 0.0),
    crs=DEFAULT_CRS,
    command=None,
    place="a real area",
    score_baseline=True,
    covariate_options=None,
    observe=None,
):
    """Write a whole synthetic study area folder (``docs/area_format.md``).

    ``area.toml``, ``dem.tif`` (float32), ``failures.gpkg``,
    ``observed.gpkg``, ``covariates/*.tif`` (land cover with its colour table
    and a QGIS style), a ``README.md`` saying plainly that the area is
    synthetic, and ``truth.json``: the hidden effects (as specs), the baseline
    parameters, the seed and a few scores. The folder is filled as a hidden
    sibling and swapped in at the end.

    Parameters
    ----------
    out_dir : path-like
        The area folder (replaced if it exists).
    name : str
        The area's short id.
    shape, dx, seed, kind, river, xy_of_lower_left, crs
        See :func:`make_terrain`.
    hidden_effects : sequence of Effect or str
        The physics of the truth run that the baseline lacks.
    n_failures : int
    description : str
        Free text for ``area.toml`` (it should say the area is synthetic; it
        must not name the hidden effect).
    manning_n, critical_angle_deg, spacing : float
        Baseline DIPM parameters of the truth run.
    command : str, optional
        The command that made the folder, for the README.
    place : str
        What the area stands in for, for the README.
    score_baseline : bool
        Also run the baseline (no hidden effect) and store its accuracy index
        against the observed area in ``truth.json``.
    covariate_options : dict, optional
        Keyword arguments of :func:`make_covariates` (e.g. ``wet_reach_m``),
        recorded in ``truth.json``.
    observe : callable, optional
        How the mapper draws the observed area from the truth run's mask:
        ``observe(mask, seed=seed) -> mask`` (default :func:`degrade_mask`);
        its name is recorded in ``truth.json`` (``observed_by``).

    Returns
    -------
    pathlib.Path
        ``out_dir``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = make_area(pathlib.Path(tmp) / "demo", name="demo", shape=(60, 60),
    ...                     dx=10.0, seed=3, n_failures=2, score_baseline=False,
    ...                     hidden_effects=["water_uptake:rate=0.1"])
    ...     print(sorted(p.name for p in out.iterdir()))
    ...     print(read_truth(out)["hidden_effects"][0].split(":")[0])
    ['README.md', 'area.toml', 'covariates', 'dem.tif', 'failures.gpkg', \
'observed.gpkg', 'truth.json']
    water_uptake
    """
    from ..effects.registry import effect_to_spec, make_effect
    from ..io.area_writer import write_area
    from ..io.vectors import rasterize_polygons
    from ..io.writers import OutputFolder
    from ..scoring import confusion

    effects = [make_effect(e) for e in hidden_effects]
    specs = [effect_to_spec(e) for e in effects]
    area = make_synthetic_area(
        shape,
        dx,
        seed=seed,
        n_failures=n_failures,
        kind=kind,
        river=river,
        xy_of_lower_left=xy_of_lower_left,
        crs=crs,
        name=name,
        covariate_options=covariate_options,
    )
    terrain = area.terrain
    if len(area.failures) == 0:
        raise ValueError(f"area {name!r}: the terrain has no room for failures")
    params = {
        "manning_n": float(manning_n),
        "critical_angle_deg": float(critical_angle_deg),
        "spacing": float(spacing),
    }
    truth, model = truth_run(area, effects=effects, return_model=True, **params)
    observe = degrade_mask if observe is None else observe
    observed = np.asarray(observe(truth, seed=seed), dtype=bool)
    polygons = mask_to_polygons(observed, terrain)
    observed_frame = _observed_frame(polygons, terrain.crs)
    # What the loader will read: the polygons burnt back onto the cells.
    observed_cells = rasterize_polygons(observed_frame, terrain.geo) > 0
    truth_score = confusion(truth.ravel(), observed_cells.ravel())
    record = {
        "synthetic": True,
        "name": name,
        "hidden_effects": specs,
        "baseline_parameters": params,
        "seed": int(seed),
        "covariate_options": dict(covariate_options or {}),
        "observed_by": f"{observe.__module__}.{observe.__qualname__}",
        "kind": terrain.kind,
        "river": bool(terrain.river.any()),
        "shape": list(terrain.shape),
        "dx": terrain.dx,
        "crs": terrain.crs,
        "n_failures": int(len(area.failures)),
        "failure_volume_m3": round(
            float((area.failures.area * area.failures["depth_m"]).sum()), 1
        ),
        "truth_run": {
            "time_s": round(float(model.time), 2),
            "at_rest": bool(model.at_rest),
            "outflow_volume_m3": round(float(model.outflow_volume), 3),
            "affected_cells": int(truth.sum()),
        },
        "observed_cells": int(observed_cells.sum()),
        "accuracy_truth_vs_observed": round(truth_score.accuracy_index, 2),
    }
    if score_baseline:
        base = truth_run(area, **params)
        record["accuracy_baseline_vs_observed"] = round(
            confusion(base.ravel(), observed_cells.ravel()).accuracy_index, 2
        )
        record["baseline_affected_cells"] = int(base.sum())
    if command is None:
        command = f"make_area({str(out_dir)!r}, seed={seed}, ...)"
    readme = _readme(
        name,
        place=place,
        description=description,
        command=command,
        terrain=terrain,
        failures=area.failures,
        covariates=list(area.covariates),
        params=params,
    )
    with OutputFolder(out_dir, content="area") as work:
        write_area(
            work,
            name=name,
            description=description,
            geo=terrain.geo,
            dem=terrain.elevation.ravel(),
            dem_description="elevation (m), synthetic",
            failures=area.failures,
            observed=observed_frame,
            covariates=_covariate_tables(area.covariates),
            depth_attribute="depth_m",
            default_depth_m=2.0,
        )
        _write_covariates(work, terrain, area.covariates)
        (work / "README.md").write_text(readme, encoding="utf-8")
        (work / TRUTH_FILE).write_text(
            json.dumps(record, indent=2, allow_nan=False) + "\n", encoding="utf-8"
        )
    return Path(out_dir)


def read_truth(area_dir):
    """The hidden truth of a synthetic area (``truth.json``) as a dict.

    For tests and documentation only: a diagnosis must not read it.
    """
    path = Path(area_dir) / TRUTH_FILE
    if not path.is_file():
        raise ValueError(f"{path}: not found (not a synthetic area?)")
    return json.loads(path.read_text(encoding="utf-8"))
