"""Regenerate the figures of docs/discovery.md (the discovery loop on horonai).

    python docs/scripts/make_discovery_figures.py [--serial] [--minutes 10]

Runs what the tutorial runs, in-process: the diagnosis of data_samples/horonai,
then the comparison with the effect the tutorial writes, ``my_effects:WetGround``,
whose source is read from the tutorial itself (the ```python block after the
line "my_effects.py") so that the figure shows the code the reader sees.
Runs are cached in outputs/horonai/cache/diagnostics/ (shared with the
pipelines). Writes docs/img/discovery_*.png and prints the numbers the text
quotes.
"""

import argparse
import json
import re
import shutil
import sys
import tempfile
from contextlib import ExitStack
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "discovery.md"
IMG = ROOT / "docs" / "img"
AREA = ROOT / "data_samples" / "horonai"


def effect_source():
    """The source of my_effects.py as the tutorial shows it."""
    text = DOC.read_text(encoding="utf-8")
    match = re.search(r"my_effects\.py.*?```python\n(.*?)```", text, flags=re.S)
    if match is None:
        raise SystemExit(f"{DOC}: no ```python block after 'my_effects.py'")
    return match.group(1)


def main(argv=None):
    from landlab_dipm.cli import add_cluster_options, start_client

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    add_cluster_options(ap)
    ap.add_argument("--minutes", type=float, default=10.0, help="diagnosis budget")
    args = ap.parse_args(argv)

    work = Path(tempfile.mkdtemp(prefix="discovery_"))
    (work / "my_effects.py").write_text(effect_source(), encoding="utf-8")
    sys.path.insert(0, str(work))  # before the cluster: its workers inherit it
    from landlab_dipm.cli.diagnose import n_workers
    from landlab_dipm.diagnostics import (
        Runner,
        compare,
        diagnose,
        write_comparison,
        write_diagnosis,
    )
    from landlab_dipm.effects.registry import make_effect

    cache = ROOT / "outputs" / "horonai" / "cache" / "diagnostics"
    with ExitStack() as stack:
        client = start_client(args, stack)
        runner = Runner(AREA, cache, client=client)
        diag = diagnose(AREA, runner, minutes=args.minutes, workers=n_workers(client))
        d = diag.as_dict()
        verdict = d["verdict"]
        # the tutorial's effect with the parameters the diagnosis suggests
        params = {}
        top = next((c for c in d["candidates"] if c["effect"] == "water_uptake"), None)
        if top is not None and "threshold" in top["parameters"]:
            params = {
                "covariate": top["covariates"][0],
                "threshold": top["parameters"]["threshold"],
                "reduction": top["parameters"]["reduction"],
            }
        spec = "my_effects:WetGround" + (
            ":" + ",".join(f"{k}={v}" for k, v in params.items()) if params else ""
        )
        comp = compare(AREA, [make_effect(spec)], runner)
    out = work / "reports"
    write_diagnosis(out / "diagnosis", diag)
    write_comparison(out / "comparison", comp)
    IMG.mkdir(parents=True, exist_ok=True)
    for folder, names in (
        ("diagnosis", ("error_map", "signals", "candidates")),
        ("comparison", ("ladder", "error_maps", "per_failure")),
    ):
        for name in names:
            shutil.copyfile(out / folder / f"{name}.png", IMG / f"discovery_{name}.png")
    c = comp.as_dict()
    summary = {
        "baseline": d["baseline"],
        "verdict": verdict,
        "candidates": [
            {
                k: cand.get(k)
                for k in (
                    "label",
                    "parameters",
                    "accuracy_index",
                    "cv_gain",
                    "positive_folds",
                    "p_value",
                    "significant",
                    "runs",
                    "spec",
                )
            }
            for cand in d["candidates"]
        ],
        "signals": [
            {k: s.get(k) for k in ("covariate", "statistic", "effect_size", "strong")}
            for s in d["covariate_signals"][:8]
        ],
        "runs": d["runs"],
        "runs_computed": d["runs_computed"],
        "runs_from_cache": d["runs_from_cache"],
        "notes": d["notes"],
        "minutes": d["seconds"] / 60,
        "compare_spec": spec,
        "compare": {
            k: c[k] for k in ("baseline", "extended", "gain", "cross_validation")
        },
        "ladder": c["ladder"],
    }
    print(json.dumps(summary, indent=1, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
