"""End to end on a benchmark area of its own, today's code against the frozen one.

The area is made here, not shipped: ``landlab_dipm.synthetic.make_area``
with a fixed seed, 280 x 280 cells of 5 m (1.96 km2), hills and valley-floor
fields, ``--failures`` shallow failures (34 by default: about 9,000 columns
at the default spacing d0 = 2.5 m; the generator's failures are 600-3000 m2,
so 50 of them would seed 14,000) and a hidden forest roughness, written to
``outputs/bench_area/area`` on the first call.

Then, in the same session and interleaved (best of ``--repeat``):

- ``run_area`` on it at the default parameters (``dipm run-area``, end to
  end: load, seed, run to rest, write, score), with this checkout and with
  the code as it was before issue 17 (``--frozen-src``: a tree of
  ``landlab_dipm`` and ``pipelines`` from ``git archive``, put first on
  ``PYTHONPATH``; made from ``--frozen-rev`` when absent);
- the same for the sample area ``tomisato`` (``--tomisato``);
- ``diagnose_area`` on the benchmark area with two workers and its default
  budget (``--diagnose``), counting the runs it made.

    python benchmarks/bench_area.py [--tomisato] [--diagnose] [--repeat 2]
                                    [--json outputs/bench/bench_area.json]
"""

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SEED = 17
SHAPE = (280, 280)
DX = 5.0


def make(folder, n_failures):
    """The benchmark area folder (made once; the seed fixes it)."""
    from landlab_dipm.synthetic import make_area

    if (folder / "area.toml").exists():
        return folder
    folder.parent.mkdir(parents=True, exist_ok=True)
    return make_area(
        folder,
        name="bench_area",
        shape=SHAPE,
        dx=DX,
        seed=SEED,
        n_failures=n_failures,
        hidden_effects=["landcover_roughness:covariate=landcover,classes=1,factor=3"],
        description="SYNTHETIC benchmark area of benchmarks/bench_area.py",
        place="a benchmark (1.4 km x 1.4 km at 5 m)",
        score_baseline=False,
    )


def frozen_tree(src, rev):
    """``landlab_dipm`` and ``pipelines`` as at ``rev``, extracted to ``src``."""
    if not (src / "landlab_dipm" / "__init__.py").exists():
        src.mkdir(parents=True, exist_ok=True)
        archive = subprocess.run(
            ["git", "-C", str(ROOT), "archive", rev, "landlab_dipm", "pipelines"],
            check=True,
            capture_output=True,
        ).stdout
        subprocess.run(["tar", "-x", "-C", str(src)], input=archive, check=True)
    return src


def timed(cmd, pythonpath=None):
    """Wall seconds of ``cmd`` in a fresh interpreter (its output kept)."""
    env = dict(os.environ)
    if pythonpath:
        env["PYTHONPATH"] = str(pythonpath)
    else:
        env.pop("PYTHONPATH", None)
    t0 = time.perf_counter()
    done = subprocess.run(cmd, env=env, cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{done.stderr[-2000:]}")
    return wall, done.stdout


def compare_runs(area, out, frozen_src, repeat):
    """Best wall time of ``run_area`` on ``area``, new and frozen, interleaved."""
    best = {"new": float("inf"), "frozen": float("inf")}
    for k in range(repeat + 1):  # the first round compiles (numba cache)
        for which, path in (("new", None), ("frozen", frozen_src)):
            cmd = [sys.executable, "pipelines/run_area.py", str(area), "--quiet"]
            cmd += ["--force", "--out", str(out / f"run_{which}")]
            wall, stdout = timed(cmd, path)
            if k > 0:
                best[which] = min(best[which], wall)
            print(f"  {area} {which}: {wall:.1f} s", flush=True)
    return {
        "new_s": best["new"],
        "frozen_s": best["frozen"],
        "speed_up": best["frozen"] / best["new"],
        "last_output": stdout.strip().splitlines()[-3:],
    }


def diagnose(area, out):
    """``diagnose_area`` with two workers and the default budget; runs made."""
    cmd = [sys.executable, "pipelines/diagnose_area.py", str(area), "--quiet"]
    cmd += ["--force", "--workers", "2", "--out", str(out / "diagnosis")]
    cmd += ["--cache", str(out / "diagnosis_cache")]
    wall, _ = timed(cmd)
    report = json.loads((out / "diagnosis" / "diagnosis.json").read_text())
    return {"wall_s": wall, "runs": _count_runs(report), "report_keys": list(report)}


def _count_runs(report):
    for key in ("n_runs", "runs", "budget"):
        v = report.get(key)
        if isinstance(v, int):
            return v
        if isinstance(v, dict):
            for k2 in ("n_runs", "runs", "done"):
                if isinstance(v.get(k2), int):
                    return v[k2]
    return None


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "outputs" / "bench_area")
    ap.add_argument("--failures", type=int, default=34)
    ap.add_argument("--frozen-rev", default="e1be39d")
    ap.add_argument("--frozen-src", type=Path, default=None)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--tomisato", action="store_true")
    ap.add_argument("--diagnose", action="store_true")
    ap.add_argument("--json", dest="json_path", type=Path)
    args = ap.parse_args(argv)
    area = make(args.out / "area", args.failures)
    src = frozen_tree(args.frozen_src or args.out / "frozen_src", args.frozen_rev)
    out = {"load_avg_start": list(os.getloadavg()), "frozen_rev": args.frozen_rev}
    out["area"] = _describe(area)
    print(f"benchmark area: {out['area']}", flush=True)
    out["bench_area"] = compare_runs(area, args.out, src, args.repeat)
    targets = [
        _met(
            "bench area, run_area at the defaults >= 2.5x the frozen code",
            out["bench_area"]["speed_up"],
            2.5,
        )
    ]
    if args.tomisato:
        out["tomisato"] = compare_runs("tomisato", args.out, src, args.repeat)
        targets.append(
            _met(
                "tomisato run_area >= 2x the frozen code",
                out["tomisato"]["speed_up"],
                2.0,
            )
        )
    if args.diagnose:
        out["diagnose"] = diagnose(area, args.out)
        if out["diagnose"]["runs"] is not None:
            targets.append(
                _met(
                    "diagnose_area, 2 workers, default budget: >= 60 runs",
                    float(out["diagnose"]["runs"]),
                    60.0,
                )
            )
    out["targets"] = targets
    out["load_avg_end"] = list(os.getloadavg())
    for t in targets:
        flag = "met" if t["met"] else "MISSED"
        print(f"target {t['target']}: {flag} ({t['measured']:.3g} vs {t['limit']})")
    if args.json_path:
        args.json_path.parent.mkdir(parents=True, exist_ok=True)
        args.json_path.write_text(json.dumps(out, indent=2))
    return out


def _describe(area):
    from landlab_dipm.io import load_area
    from landlab_dipm.workflow import seed_particles

    a = load_area(area)
    x = seed_particles(a, a.geo.dx / 2)["x"]
    nrows, ncols = SHAPE
    return {
        "folder": str(area),
        "cells": [nrows, ncols],
        "dx_m": DX,
        "area_km2": nrows * ncols * DX * DX / 1e6,
        "failures": int(len(a.failures)),
        "columns": int(x.size),
    }


def _met(name, measured, limit):
    return {"target": name, "measured": measured, "limit": limit,
            "met": bool(measured >= limit)}  # fmt: skip


if __name__ == "__main__":
    main()
