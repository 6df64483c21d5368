"""Reports of the discovery loop: Markdown, PNG and JSON, written atomically.

:func:`write_diagnosis` fills a folder with ``diagnosis.md``,
``diagnosis.json``, ``error_map.png``, ``signals.png``, ``candidates.png``
and ``patches.gpkg`` (the FP and FN patches with the mean covariates under
them); :func:`write_comparison` with ``comparison.md``, ``comparison.json``,
``ladder.png``, ``error_maps.png`` and ``per_failure.png``. Folders are
filled as a hidden sibling and swapped in at the end
(:class:`~landlab_dipm.io.OutputFolder`). The figures are drawn in
:mod:`.report_plots` (re-exported here).
"""

import json
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from ..plotting import plot_error_classes
from ..scoring import accuracy_index, jsonable
from .candidate_steps import REPEATS
from .candidates import SIGNIFICANCE
from .report_plots import (
    plot_candidates,
    plot_error_maps,
    plot_ladder,
    plot_per_failure,
    plot_signals,
)
from .signals import STRONG

__all__ = [
    "write_diagnosis",
    "write_comparison",
    "plot_signals",
    "plot_candidates",
    "plot_ladder",
    "plot_error_maps",
    "plot_per_failure",
    "patch_tables",
]


def _fmt(value, spec=".1f"):
    if value is None:
        return "–"
    if isinstance(value, float) and not np.isfinite(value):
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int | float):
        return format(value, spec)
    return str(value)


def _p(value):
    if value is None or not np.isfinite(value):
        return "–"
    return f"{value:.3g}" if value >= 0.001 else "< 0.001"


# ---------------------------------------------------------------- tables


def patch_tables(area, emap, covariates, *, top=10):
    """FP and FN patches (:func:`~landlab_dipm.postprocess.patch_table`).

    Returns ``{"false_positive": gdf, "false_negative": gdf}``, largest first.
    """
    from ..postprocess import patch_table

    out = {}
    for name, code in (("false_positive", 2), ("false_negative", 3)):
        gdf = patch_table(emap.classes == code, area.geo, covariates)
        if len(gdf):
            gdf = gdf.sort_values("area_m2", ascending=False).reset_index(drop=True)
        out[name] = gdf
    return out


def _patch_markdown(gdf, covariates, top):
    if not len(gdf):
        return "none\n"
    # a continuous covariate has its mean, a categorical one its majority class
    # (postprocess.patch_table)
    names = [
        f"{c}_mean" if f"{c}_mean" in gdf.columns else f"{c}_majority"
        for c in covariates
    ]
    cols = ["patch", "cells", "area_m2", *names]
    head = (
        "| "
        + " | ".join(c.removesuffix("_mean").removesuffix("_majority") for c in cols)
        + " |"
    )
    sep = "|" + "---|" * len(cols)
    lines = [head, sep]
    whole = ("patch", "cells", *[n for n in names if n.endswith("_majority")])
    for _, row in gdf.head(top).iterrows():
        vals = []
        for c in cols:
            v = row[c]
            vals.append(f"{int(v)}" if c in whole else f"{float(v):.3g}")
        lines.append("| " + " | ".join(vals) + " |")
    more = len(gdf) - top
    if more > 0:
        lines.append(f"\n({more} smaller patches in `patches.gpkg`)")
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------- writers


def _json(path, data):
    from ..io import atomic_path

    with atomic_path(path) as tmp:
        Path(tmp).write_text(json.dumps(data, indent=2, allow_nan=False) + "\n")


@contextmanager
def _report_folder(out_dir, area, kind, force):
    """The output folder of a report of ``area`` (:class:`~landlab_dipm.io.
    OutputFolder`), its temporary path as a Path."""
    from ..io import OutputFolder

    with OutputFolder(out_dir, force=force, areas=[area.config.root], kind=kind) as tmp:
        yield Path(tmp)


def write_diagnosis(out_dir, diag, *, covariates=None, budget_note=None, force=False):
    """Write a :class:`~.diagnose.Diagnosis` into ``out_dir`` (replaced).

    As every output folder, ``out_dir`` is refused if it holds files this
    tool did not write, unless ``force`` (:class:`~landlab_dipm.io.OutputFolder`).

    ``covariates`` (values at node) go under the patches (default: the
    area's own).
    """
    from ..io import write_geopackage

    area = diag.area
    covariates = dict(area.covariates) if covariates is None else covariates
    data = diag.as_dict()
    with _report_folder(out_dir, area, "diagnosis", force) as tmp:
        z = area.grid.at_node["topographic__elevation"]
        b = data["baseline"]
        plot_error_classes(
            tmp / "error_map.png",
            diag.emap.classes,
            shape=area.geo.shape,
            grid_geometry=area.geo.grid_geometry,
            elevation=z,
            title=(
                f"{area.name}: calibrated baseline, n = "
                f"{b['parameters']['manning_n']:g}, i_cr = "
                f"{b['parameters']['critical_angle_deg']:g}°, accuracy "
                f"{b['accuracy_index']:.1f} %"
            ),
        )
        plot_signals(tmp / "signals.png", diag.signals)
        plot_candidates(tmp / "candidates.png", diag.candidates)
        tables = patch_tables(area, diag.emap, covariates)
        write_geopackage(tmp / "patches.gpkg", tables)
        _json(tmp / "diagnosis.json", data)
        (tmp / "diagnosis.md").write_text(
            _diagnosis_markdown(diag, data, tables, covariates, budget_note),
            encoding="utf-8",
        )
    return Path(out_dir)


def _note_lines(notes):
    """The notes of a report, each a quoted paragraph."""
    return [line for note in notes for line in (f"> Note: {note}", "")]


def _times(factor):
    """``twice`` for 2, else ``3 times``."""
    return "twice" if factor == 2 else f"{factor:g} times"


def _strong_text():
    """What makes a signal strong, from :data:`~.signals.STRONG`.

    Examples
    --------
    >>> _strong_text()
    'Strong: p adj. < 0.05 and the effect at least its threshold (SMD 0.5, share 0.10, rho 0.5) and twice the null.'
    """  # noqa: E501
    m = STRONG["min_effect"]
    return (
        f"Strong: p adj. < {STRONG['p']:g} and the effect at least its threshold "
        f"(SMD {m['smd']:g}, share {m['share']:.2f}, rho {m['spearman']:g}) and "
        f"{_times(STRONG['null_factor'])} the null."
    )


def _significant_text():
    """What makes a candidate significant, from :data:`~.candidates.SIGNIFICANCE`.

    Examples
    --------
    >>> _significant_text()
    'Significant: mean gain > 2 points, positive on at least 80 % of the folds, one-sided paired t-test p < 0.05.'
    """  # noqa: E501
    c = SIGNIFICANCE
    return (
        f"Significant: mean gain > {c['min_gain']:g} points, positive on at least "
        f"{100 * c['positive_folds']:g} % of the folds, one-sided paired t-test "
        f"p < {c['p']:g}."
    )


def _param_text(value):
    """A parameter in a table cell (a class table as ``1: 2.5 / 3: 0.4``).

    Examples
    --------
    >>> _param_text(0.25), _param_text({"1": 2.5, "3": 0.4}), _param_text([1, 2])
    ('0.25', '1: 2.5 / 3: 0.4', '1 / 2')
    """
    if isinstance(value, float):
        return _fmt(value, "g")
    if isinstance(value, dict):
        return " / ".join(f"{k}: {_param_text(v)}" for k, v in value.items())
    if isinstance(value, (list, tuple)):
        return " / ".join(_param_text(v) for v in value)
    return str(value)


def _verdict_lines(name, v):
    """The verdict of a diagnosis of area ``name`` and the commands it leads to.

    A named effect gets its ``compare_area.py`` command, and so does each
    rival (another candidate that passed the same bar).

    Examples
    --------
    >>> v = {"text": "missing: water_uptake on soil_depth", "spec": "wu:a",
    ...      "missing_effect": "water_uptake", "unexplained_signals": [],
    ...      "rivals": [{"spec": "wu:b"}]}
    >>> for line in _verdict_lines("valley", v):
    ...     if line.startswith("python"):
    ...         print(line)
    python pipelines/compare_area.py valley --effect 'wu:a'
    python pipelines/compare_area.py valley --effect 'wu:b'
    >>> v = {"text": "nothing found", "missing_effect": None,
    ...      "unexplained_signals": ["wetness", "wetness"]}
    >>> _verdict_lines("valley", v)[2]
    'Strong signals no significant candidate explains: `wetness`.'
    """
    lines = [f"**Verdict.** {v['text']}.", ""]
    if v["missing_effect"]:
        lines += [
            "Add it and see the error fall:",
            "",
            "```bash",
            f"python pipelines/compare_area.py {name} --effect '{v['spec']}'",
            "```",
            "",
        ]
    if v.get("rivals"):
        lines += [
            "Other candidates pass the same bar. Where their layers go together "
            "the failures cannot tell them apart; compare each, and prefer the "
            "mechanism the ground supports:",
            "",
            "```bash",
            *(
                f"python pipelines/compare_area.py {name} --effect '{r['spec']}'"
                for r in v["rivals"]
            ),
            "```",
            "",
        ]
    if v.get("unexplained_signals"):
        lines += [
            "Strong signals no significant candidate explains: "
            + ", ".join(f"`{c}`" for c in dict.fromkeys(v["unexplained_signals"]))
            + ".",
            "",
        ]
    return lines


def _diagnosis_markdown(diag, data, tables, covariates, budget_note):
    area = diag.area
    b = data["baseline"]
    v = data["verdict"]
    lines = [f"# Diagnosis of `{area.name}`", "", *_verdict_lines(area.name, v)]
    lines += _note_lines(data["notes"])
    lines += [
        "## 1. Where it fails",
        "",
        f"Calibrated baseline (search over n x i_cr, {b['runs']} runs): "
        f"n = {b['parameters']['manning_n']:g}, i_cr = "
        f"{b['parameters']['critical_angle_deg']:g}°, accuracy index "
        f"**{b['accuracy_index']:.1f} %** (TP {b['confusion']['tp']}, FP "
        f"{b['confusion']['fp']}, FN {b['confusion']['fn']}).",
        "",
        "![error classes](error_map.png)",
        "",
        "### False-positive patches (the model runs too far), largest first",
        "",
        _patch_markdown(tables["false_positive"], covariates, 10),
        "### False-negative patches (the model runs too short), largest first",
        "",
        _patch_markdown(tables["false_negative"], covariates, 10),
        "### Per failure",
        "",
        "| failure | TP | FP | FN | accuracy (%) | area error (m²) | runout error (m) |",  # noqa: E501
        "|---|---|---|---|---|---|---|",
    ]
    for row in data["per_failure"]:
        acc = jsonable(accuracy_index(row["tp"], row["fp"], row["fn"]))
        area_err = (row["simulated_cells"] - row["observed_cells"]) * area.geo.dx**2
        lines.append(
            f"| {row['failure_id']} | {row['tp']} | {row['fp']} | {row['fn']} | "
            f"{_fmt(acc)} | {area_err:.0f} | {_fmt(row['runout_error_m'], '.0f')} |"
        )
    lines += [
        "",
        "## 2. Which effect is missing",
        "",
        "### Covariate signals",
        "",
        "Errors in the zone (simulated or observed cells, sources excluded) set "
        "against every covariate, the area's and the DEM-derived ones. p: "
        "permutation over failures; p adj.: Holm over all rows; null: the same "
        "statistic for runs at neighbouring (n, i_cr) scored against the "
        "calibrated run (what a mis-set parameter produces) and for the "
        "calibrated run against its own outline shrunk or grown by a cell or "
        "with gaps of two cells filled (what a mapped outline produces), the "
        "largest. " + _strong_text(),
        "",
        "![signals](signals.png)",
        "",
        "| covariate | source | statistic | effect | null | direction | p | p adj. | strong |",  # noqa: E501
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for s in data["covariate_signals"][:30]:
        stat = s["statistic"] + (f" (class {s['class']})" if "class" in s else "")
        if s["statistic"] == "spearman_runout":
            stat = f"rho with {s['trait']}"
        lines.append(
            f"| {s['covariate']} | {s['source']} | {stat} | "
            f"{_fmt(s['effect_size'], '+.2f')} | {_fmt(s['null_effect_size'], '+.2f')} | "  # noqa: E501
            f"{s['direction']} | {_p(s['p_value'])} | {_p(s['p_adjusted'])} | "
            f"{'**yes**' if s['strong'] else 'no'} |"
        )
    if len(data["covariate_signals"]) > 30:
        lines.append(
            f"\n({len(data['covariate_signals']) - 30} more rows in `diagnosis.json`)"
        )
    lines += [
        "",
        "### Candidate effects",
        "",
        f"Each candidate is fitted and scored with cross-validation over failures "
        f"({data['folds']} folds, failures sharing an observed zone kept together, "
        f"{REPEATS} random splits): fitted = its best evaluated parameter set on "
        "the training failures, scored on the held-out ones, against the baseline "
        "fitted the same way on the same folds. " + _significant_text(),
        "",
        "![candidates](candidates.png)",
        "",
        "| candidate | cv gain | positive folds | p | in-sample | best parameters | runs | significant |",  # noqa: E501
        "|---|---|---|---|---|---|---|---|",
    ]
    for c in data["candidates"]:
        params = ", ".join(
            f"{k}={_param_text(v)}"
            for k, v in c["parameters"].items()
            if k not in ("covariate",) and v not in (None, [], (), {})
        )
        lines.append(
            f"| {c['label']} | {_fmt(c.get('cv_gain'), '+.1f')} | "
            f"{_fmt(c.get('positive_folds'), '.0%')} | {_p(c.get('p_value'))} | "
            f"{_fmt(c['in_sample_gain'], '+.1f')} | {params} | {c['runs']} | "
            f"{'**yes**' if c['significant'] else 'no'} |"
        )
    lines += [
        "",
        "## Budget",
        "",
        f"{data['runs']} distinct runs ({data['runs_computed']} computed, "
        f"{data['runs_from_cache']} from the cache), {data['seconds'] / 60:.1f} min.",
    ]
    if budget_note:
        lines.append(budget_note)
    lines += _budget_lines(data.get("budget") or {})
    lines.append("")
    return "\n".join(lines)


def _budget_lines(budget):
    """How the runs and the minutes were spent, a table row a phase."""
    phases = budget.get("phases") or []
    if not phases:
        return []
    limit = budget.get("minutes")
    lines = [
        "",
        (
            f"Time budget {limit:g} min on {budget['workers']} worker(s)"
            if limit is not None
            else f"No time budget ({budget['workers']} worker(s))"
        )
        + f"; {budget['refined']} of {budget['candidates']} candidates got a "
        "local search. How it was spent:",
        "",
        "| step | runs computed | minutes | candidates |",
        "|---|---|---|---|",
    ]
    for row in phases:
        lines.append(
            f"| {row['step']} | {row['runs']} | {row['seconds'] / 60:.1f} | "
            f"{row['candidates'] or ''} |"
        )
    return lines


def write_comparison(out_dir, comp, *, force=False):
    """Write a :class:`~.compare.Comparison` into ``out_dir`` (replaced; refused
    if it holds files this tool did not write, unless ``force``)."""
    area = comp.area
    data = comp.as_dict()
    with _report_folder(out_dir, area, "comparison", force) as tmp:
        z = area.grid.at_node["topographic__elevation"]
        plot_ladder(tmp / "ladder.png", data["ladder"])
        b, e = data["baseline"], data["extended"]
        plot_error_maps(
            tmp / "error_maps.png",
            [comp.maps["baseline"], comp.maps["extended"]],
            z,
            area.geo,
            [
                f"baseline: {b['accuracy_index']:.1f} %",
                f"extended: {e['accuracy_index']:.1f} %",
            ],
        )
        plot_per_failure(tmp / "per_failure.png", data["per_failure"])
        _json(tmp / "comparison.json", data)
        (tmp / "comparison.md").write_text(
            _comparison_markdown(comp, data), encoding="utf-8"
        )
    return Path(out_dir)


def _comparison_markdown(comp, data):
    b, e = data["baseline"], data["extended"]
    lines = [
        f"# Baseline against extended model: `{comp.area.name}`",
        "",
        "Effects added: " + ", ".join(f"`{s}`" for s in e["effects"]),
        "",
        "Both models calibrated the same way: the same search over the "
        f"same (n, i_cr) grid ({b['runs']} and {e['runs']} runs).",
        "",
        "| model | n | i_cr (°) | accuracy (%) | TP | FP | FN |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, m in (("baseline", b), ("extended", e)):
        c = m["confusion"]
        lines.append(
            f"| {name} | {m['parameters']['manning_n']:g} | "
            f"{m['parameters']['critical_angle_deg']:g} | {m['accuracy_index']:.1f} | "
            f"{c['tp']} | {c['fp']} | {c['fn']} |"
        )
    lines += [
        "",
        f"**Gain: {data['gain']:+.1f} points.**",
        "",
    ]
    cv = data["cross_validation"]
    if cv:
        lines += [
            f"Cross-validated over failures ({cv['folds']} folds x {cv['repeats']} "
            f"splits): {cv['cv_gain']:+.1f} points on held-out failures, positive on "
            f"{cv['positive_folds']:.0%} of the folds "
            f"({'significant' if cv['significant'] else 'not significant'}).",
            "",
        ]
    lines += _note_lines(data["notes"])
    lines += [
        "## Accuracy ladder",
        "",
        "![ladder](ladder.png)",
        "",
        "| step | n | i_cr (°) | accuracy (%) |",
        "|---|---|---|---|",
    ]
    for r in data["ladder"]:
        lines.append(
            f"| {r['step']} | {r['parameters']['manning_n']:g} | "
            f"{r['parameters']['critical_angle_deg']:g} | {_fmt(r['accuracy_index'])} |"
        )
    lines += [
        "",
        "## Error maps",
        "",
        "![error maps](error_maps.png)",
        "",
        "## Per failure",
        "",
        "![per failure](per_failure.png)",
        "",
        "| failure | baseline (%) | extended (%) | change | runout error before (m) | after (m) |",  # noqa: E501
        "|---|---|---|---|---|---|",
    ]
    for r in data["per_failure"]:
        lines.append(
            f"| {r['failure_id']} | {_fmt(r['baseline_accuracy'])} | "
            f"{_fmt(r['extended_accuracy'])} | {_fmt(r['change'], '+.1f')} | "
            f"{_fmt(r['baseline_runout_error_m'], '.0f')} | "
            f"{_fmt(r['extended_runout_error_m'], '.0f')} |"
        )
    lines += ["", f"{data['runs']} distinct runs, {data['seconds'] / 60:.1f} min.", ""]
    return "\n".join(lines)
