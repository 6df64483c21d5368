"""Make, diagnose and score the misspecified held-out suite.

From the repository root::

    python -m validation.run_suite make outputs/heldout
    python -m validation.run_suite run outputs/heldout            # every area
    python -m validation.run_suite run outputs/heldout --areas scour_hills
    python -m validation.run_suite report outputs/heldout

``make`` writes the areas (:mod:`validation.suite`) into ``FOLDER/areas``.
``run`` diagnoses each area with ``dipm diagnose`` at its defaults (the
budget a user gets), then, when the verdict names an effect, adds it with
``dipm compare --effect SPEC``, and scores the result against the hidden
truth (``truth.json``): whether the verdict names the mechanism, the gap
between the calibrated baseline and the truth's own score that the added
effect recovers, and the minutes. Each area's record goes to
``FOLDER/results/AREA.json``; ``report`` gathers them into
``FOLDER/results.json`` and prints a Markdown table. Extra arguments after
``--`` go to both commands (``-- --minutes 5``).
"""

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

from landlab_dipm.io import atomic_path

from .suite import AREAS, DECOY, NAMES, make_suite_area, named, truth_name

__all__ = ["main"]


def _dipm(*args):
    """Run a ``dipm`` command in this interpreter's environment."""
    cmd = [sys.executable, "-m", "landlab_dipm", *map(str, args)]
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise SystemExit(
            f"run_suite: {' '.join(cmd)} failed ({done.returncode}):\n"
            f"{done.stderr.strip()[-2000:]}"
        )
    return time.perf_counter() - t0


def _write_json(path, record):
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(record, indent=2, allow_nan=False) + "\n")


def run_area(folder, name, extra=()):
    """Diagnose area ``name`` of ``folder``, compare the verdict's effect,
    score against the truth; returns the record."""
    area = folder / "areas" / name
    out = folder / "runs" / name
    cache = out / "cache"
    truth = json.loads((area / "truth.json").read_text())
    t_diag = _dipm(
        "diagnose", area, "--out", out / "diagnosis", "--cache", cache,
        "--quiet", *extra,
    )  # fmt: skip
    diag = json.loads((out / "diagnosis" / "diagnosis.json").read_text())
    verdict = diag["verdict"]
    base = float(diag["baseline"]["accuracy_index"])
    keys = ("label", "effect", "covariates", "cv_gain", "significant")
    top = [{k: c.get(k) for k in keys} for c in diag["candidates"][:3]]
    record = {
        "area": name,
        "truth": truth_name(AREAS[name]),
        "truth_spec": truth["hidden_effects"],
        "expected": NAMES[truth_name(AREAS[name])],
        "expected_covariates": list(AREAS[name]["covariates"]),
        "verdict": {k: verdict.get(k) for k in ("missing_effect", "covariate", "spec")},
        "unexplained_signals": verdict.get("unexplained_signals", []),
        "verdict_text": verdict.get("text"),
        "named": named(name, verdict),
        "decoy_verdict": verdict.get("covariate") == DECOY,
        "top_candidates": top,
        "baseline_accuracy": base,
        "baseline_parameters": diag["baseline"]["parameters"],
        "truth_accuracy": float(truth["accuracy_truth_vs_observed"]),
        "diagnose_runs": diag.get("runs"),
        "diagnose_minutes": round(t_diag / 60, 2),
        "notes": diag.get("notes", []),
        "budget": diag.get("budget", {}),
    }
    gap = record["truth_accuracy"] - base
    record["gap_points"] = round(gap, 2)
    if verdict.get("spec"):
        t_cmp = _dipm(
            "compare", area, "--effect", verdict["spec"], "--out",
            out / "comparison", "--cache", cache, "--quiet", *extra,
        )  # fmt: skip
        comp = json.loads((out / "comparison" / "comparison.json").read_text())
        ext = float(comp["extended"]["accuracy_index"])
        record["compare_baseline_accuracy"] = float(comp["baseline"]["accuracy_index"])
        record["extended_accuracy"] = ext
        record["compare_minutes"] = round(t_cmp / 60, 2)
        cb = record["compare_baseline_accuracy"]
        record["gap_recovered"] = (
            round((ext - cb) / (record["truth_accuracy"] - cb), 3)
            if record["truth_accuracy"] > cb
            else None
        )
    return record


def _table(records):
    head = (
        "| area | truth | verdict | named | baseline % | truth % | extended % "
        "| gap recovered | minutes |\n|---|---|---|---|---|---|---|---|---|"
    )
    rows = [head]
    for r in records:
        v = r["verdict"]
        if v["missing_effect"]:
            said = f"{v['missing_effect']} on {v['covariate']}"
        elif v["covariate"]:
            said = "write an effect on " + ", ".join(r["unexplained_signals"])
        elif r["unexplained_signals"]:
            said = "inconclusive (" + ", ".join(r["unexplained_signals"]) + ")"
        else:
            said = "nothing found"
        ext = r.get("extended_accuracy")
        rec = r.get("gap_recovered")
        minutes = r["diagnose_minutes"] + r.get("compare_minutes", 0.0)
        rows.append(
            f"| {r['area']} | {r['truth'] or '(control)'} | {said} "
            f"| {'yes' if r['named'] else 'no'} | {r['baseline_accuracy']:.1f} "
            f"| {r['truth_accuracy']:.1f} | {'' if ext is None else f'{ext:.1f}'} "
            f"| {'' if rec is None else f'{100 * rec:.0f} %'} | {minutes:.1f} |"
        )
    return "\n".join(rows)


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="python -m validation.run_suite", description=__doc__.splitlines()[0]
    )
    parser.add_argument("command", choices=["make", "run", "report"])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--areas", help="comma-separated names (default: all)")
    argv = list(sys.argv[1:] if argv is None else argv)
    extra = []
    if "--" in argv:
        cut = argv.index("--")
        argv, extra = argv[:cut], argv[cut + 1 :]
    args = parser.parse_args(argv)
    names = args.areas.split(",") if args.areas else list(AREAS)
    unknown = sorted(set(names) - set(AREAS))
    if unknown:
        parser.error(f"unknown area(s) {unknown}; known: {sorted(AREAS)}")
    folder = args.folder
    if args.command == "make":
        for name in names:
            t0 = time.perf_counter()
            make_suite_area(name, folder / "areas" / name)
            truth = json.loads((folder / "areas" / name / "truth.json").read_text())
            print(
                f"{name}: made in {time.perf_counter() - t0:.0f} s; truth "
                f"{truth['accuracy_truth_vs_observed']:.1f} %, baseline "
                f"{truth.get('accuracy_baseline_vs_observed', float('nan')):.1f} %",
                flush=True,
            )
    elif args.command == "run":
        for name in names:
            record = run_area(folder, name, extra)
            _write_json(folder / "results" / f"{name}.json", record)
            print(_table([record]).splitlines()[-1], flush=True)
    else:
        records = [
            json.loads(p.read_text())
            for name in names
            if (p := folder / "results" / f"{name}.json").exists()
        ]
        _write_json(folder / "results.json", {"areas": records})
        print(_table(records))


if __name__ == "__main__":
    main()
