"""One study area end to end: load, seed, simulate, score, write.

The pipelines (``pipelines/run_area.py``) are thin wrappers around
:func:`run_area`; parameter studies call :func:`simulate` and :func:`score`
without writing anything.
"""

import json
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numba
import numpy as np

from .balance import mass_balance
from .component import DepthIntegratedParticleMethod
from .io import load_area
from .io.outdir import check_output_dir
from .manifest import build_manifest, utc_now
from .parameters import check, defaults
from .run_outputs import write_outputs
from .scoring import (
    confusion,
    error_classes,
    per_failure_scores,
    score_summary,
)
from .seeding import default_spacing, seed_from_polygons
from .track_layers import TRACK_MODES

__all__ = [
    "MODEL_PARAMETERS",
    "RunResult",
    "simulate",
    "score",
    "run_area",
    "write_outputs",
    "model_parameters",
]

#: Model parameters accepted from the CLI, area.toml ``[dipm]`` and sweeps,
#: with their defaults (the paper's averages for n and i_cr): those of the
#: registry :data:`landlab_dipm.parameters.MODEL`.
MODEL_PARAMETERS = defaults()


def model_parameters(area=None, **overrides):
    """Defaults, then the area's ``[dipm]`` table, then ``overrides``.

    Unknown names are a ``ValueError`` listing the known ones; ``spacing``
    and ``max_time`` are checked here (:func:`landlab_dipm.parameters.check`),
    the others by the component.

    Examples
    --------
    >>> p = model_parameters(manning_n=0.08)
    >>> p["manning_n"], p["max_time"]
    (0.08, 1800.0)
    >>> model_parameters(max_time=0)
    Traceback (most recent call last):
    ...
    ValueError: max_time must be > 0, got 0.0
    """
    params = dict(MODEL_PARAMETERS)
    layers = []
    if area is not None:
        layers.append(("area.toml [dipm]", area.config.extra.get("dipm", {}) or {}))
    layers.append(("arguments", {k: v for k, v in overrides.items() if v is not None}))
    for where, table in layers:
        unknown = set(table) - set(MODEL_PARAMETERS)
        if unknown:
            raise ValueError(
                f"{where}: unknown model parameter(s) {sorted(unknown)}; "
                f"known: {sorted(MODEL_PARAMETERS)}"
            )
        params.update(table)
    if params["spacing"] is None and area is not None:
        params["spacing"] = default_spacing(area.geo.dx)
    for key in ("spacing", "max_time"):
        if params[key] is None:
            continue
        try:
            check(key, params[key])
        except TypeError as exc:  # a ValueError here, as before the registry
            raise ValueError(str(exc)) from None
    return params


@dataclass
class RunResult:
    """What a run produced."""

    area: object
    component: DepthIntegratedParticleMethod
    parameters: dict
    effects: tuple
    simulated: np.ndarray
    summary: dict | None = None
    classes: np.ndarray | None = None
    timings: dict = field(default_factory=dict)
    out_dir: Path | None = None
    mass_balance: dict | None = None


def seed_particles(area, spacing):
    """Soil columns of the area's failures (dict for the component)."""
    f = area.failures
    x, y, volume, h0, src = seed_from_polygons(
        list(f.geometry), list(f["depth_m"]), spacing, origin=(area.geo.x0, area.geo.y0)
    )
    source = np.asarray(f["failure_id"])[src] if src.size else src
    return {"x": x, "y": y, "volume": volume, "h0": h0, "source": source}


def simulate(
    area,
    parameters,
    effects=(),
    *,
    particles=None,
    progress=None,
    report_every=10.0,
    track_path=None,
):
    """Run the DIPM on a loaded area until rest; returns the component.

    ``progress(component)`` is called every ``report_every`` simulated seconds.
    The area's grid is left as loaded (the component writes only its own
    output fields).
    """
    p = dict(parameters)
    max_time = p.pop("max_time")
    if particles is None:
        particles = seed_particles(area, p["spacing"])
    dipm = DepthIntegratedParticleMethod(
        area.grid,
        particles=particles,
        effects=tuple(effects),
        max_time=max_time,
        track_interval=2.0,
        track_stride=max(1, particles["x"].size // 4000),
        track_path=track_path,
        **_nodata_option(area),
        **p,
    )
    dipm.run_until_rest(report_every=report_every, callback=progress)
    return dipm


def _nodata_option(area):
    """The component's ``nodata`` from area.toml ``[dem] nodata``.

    ``"refuse"`` was enforced when the area loaded (no failure can reach a
    no-data hole), so the component keeps its default there (``"sink"``: what
    reaches no-data at the DEM's border is counted as outflow into no-data).
    """
    policy = getattr(area.config, "nodata", "refuse")
    return {} if policy == "refuse" else {"nodata": policy}


def simulated_affected(area, dipm):
    """Simulated affected area: the nodes the flow reached, plus the sources."""
    sim = dipm.grid.at_node["landslide__affected"].astype(bool)
    return sim | (area.failure_ids_at_node >= 0)


def score(area, dipm, parameters):
    """Scores of a run against the area's observed map (``None`` without one)."""
    if area.observed_mask is None:
        return None, None
    z = area.grid.at_node["topographic__elevation"]
    valid = np.isfinite(z)
    sim = simulated_affected(area, dipm)
    obs = area.observed_mask.astype(bool)
    conf = confusion(sim, obs, valid=valid)
    per = per_failure_scores(
        sim,
        obs,
        area.failure_ids_at_node,
        dipm.footprints(),
        area.geo.shape,
        dx=area.geo.dx,
        elevation=z,
        valid=valid,
        along_path=True,
    )
    named = {
        "manning_n": parameters["manning_n"],
        "critical_angle_deg": parameters["critical_angle_deg"],
        **{
            k: v
            for k, v in parameters.items()
            if k not in ("manning_n", "critical_angle_deg")
        },
    }
    summary = score_summary(conf, per, named, area.name)
    return summary, error_classes(sim, obs, valid=valid)


def effect_spec(effect):
    """The command-line spec of an effect (``NAME:param=value,...``)."""
    try:
        from .effects.registry import effect_to_spec
    except ImportError:  # pragma: no cover - registry ships with the package
        return repr(effect)
    return effect_to_spec(effect)


def reproduce(manifest_path, *, out_dir=None, progress=None, force=False):
    """Re-run the run a manifest describes and compare its rasters.

    Returns
    -------
    result : RunResult
    identical : dict
        ``{raster file: bool}``, True where the new raster is bit-identical.
    """
    from .manifest import check_inputs, read_manifest

    manifest_path = Path(manifest_path)
    m = read_manifest(manifest_path)
    check_inputs(m, manifest_path)
    effects = []
    if m["effects"]:
        from .effects.registry import make_effect

        effects = [make_effect(spec) for spec in m["effects"]]
    if out_dir is None:
        out_dir = manifest_path.parent.with_name(
            manifest_path.parent.name + "_reproduced"
        )
    params = dict(m["parameters"])
    res = run_area(
        m["area_path"],
        out_dir=out_dir,
        effects=effects,
        progress=progress,
        allow_outside=True,
        force=force,
        **params,
    )
    new = json.loads((Path(out_dir) / "manifest.json").read_text())["outputs"]
    identical = {k: new.get(k) == v for k, v in m.get("outputs", {}).items()}
    return res, identical


def run_area(
    name_or_path,
    *,
    out_dir=None,
    effects=(),
    progress=None,
    samples_dir=None,
    allow_outside=False,
    tracks="decimated",
    force=False,
    **overrides,
):
    """Load an area, run the DIPM, score it and write everything.

    The output folder is checked before the simulation
    (:func:`~landlab_dipm.io.outdir.check_output_dir`): a folder holding
    files this tool did not write is refused unless ``force``, the area's own
    folder always.

    Parameters
    ----------
    name_or_path : str or Path
        A name under ``data_samples/`` or a folder in the study-area format.
    out_dir : Path, optional
        Output folder (default ``outputs/<area>``).
    effects : sequence of Effect
    progress : callable, optional
        ``progress(component)`` during the run.
    tracks : {"decimated", "all", "none"}, optional
        How much of the particle tracks goes into ``results.gpkg``
        (:func:`~landlab_dipm.track_layers.select_tracks`).
    **overrides
        Model parameters (:data:`MODEL_PARAMETERS`).

    Returns
    -------
    RunResult
    """
    if tracks not in TRACK_MODES:
        raise ValueError(f"tracks must be one of {TRACK_MODES}, got {tracks!r}")
    timings = {}
    t0 = time.perf_counter()
    started = utc_now()
    area = load_area(name_or_path, samples_dir=samples_dir, allow_outside=allow_outside)
    params = model_parameters(area, **overrides)
    out_dir = Path(out_dir) if out_dir is not None else Path("outputs") / area.name
    check_output_dir(out_dir, force=force, areas=[area.config.root])
    t1 = time.perf_counter()
    timings["load_s"] = t1 - t0
    particles = seed_particles(area, params["spacing"])
    t_seed = time.perf_counter()
    timings["seed_s"] = t_seed - t1
    dipm = simulate(area, params, effects, particles=particles, progress=progress)
    t2 = time.perf_counter()
    timings["simulate_s"] = t2 - t_seed
    summary, classes = score(area, dipm, params)
    simulated = simulated_affected(area, dipm)
    t3 = time.perf_counter()
    timings["postprocess_s"] = t3 - t2
    balance = mass_balance(
        dipm, float(np.sum(particles["volume"])), particles["x"].size
    )
    extra = {
        "effects": [effect_spec(e) for e in effects],
        "run": {
            "simulated_time_s": dipm.time,
            "steps": dipm.n_steps,
            "at_rest": dipm.at_rest,
            "n_particles": balance["n_columns"],
            "released_volume_m3": balance["released_m3"],
            "outflow_volume_m3": balance["outflow_m3"],
        },
        "mass_balance": balance,
        "at_rest": bool(dipm.at_rest),
        "warnings": [],
    }
    if not dipm.at_rest:
        note = (
            f"{area.name}: the flow was still moving at max_time ({dipm.time:.0f} "
            "s): the maps are a snapshot, not a runout; not to be taken as "
            "calibrated (raise max_time in area.toml [dipm] or --max-time)"
        )
        extra["warnings"].append(note)
        warnings.warn(note, stacklevel=2)
    extra["timings"] = dict(timings)
    manifest = build_manifest(
        area.config,
        parameters=params,
        effects=[effect_spec(e) for e in effects],
        started=started,
        extra={"numba_threads": numba.get_num_threads(), "timings": timings},
    )
    write_outputs(
        out_dir,
        area,
        dipm,
        simulated=simulated,
        summary=summary,
        classes=classes,
        extra=extra,
        manifest=manifest,
        tracks=tracks,
        force=force,
    )
    timings["write_s"] = time.perf_counter() - t3
    timings["total_s"] = time.perf_counter() - t0
    if summary is not None:
        summary = {**summary, **extra}
    return RunResult(
        area=area,
        component=dipm,
        parameters=params,
        effects=tuple(effects),
        simulated=simulated,
        summary=summary,
        classes=classes,
        timings=timings,
        out_dir=out_dir,
        mass_balance=balance,
    )
