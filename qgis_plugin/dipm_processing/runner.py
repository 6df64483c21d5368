"""Run one DIPM job for the QGIS algorithms, in the Python of landlab-dipm.

QGIS's own Python has no numba, landlab or dask; the algorithms run this file
with the Python where landlab-dipm is installed:

    python runner.py JOB 'JSON ARGUMENTS'

``JOB`` is ``run``, ``sweep``, ``ensemble`` or ``diagnose``. It prints one
line per event on stdout: ``PROGRESS <0-100>``, ``LOG <text>``, and at the
end ``RESULT <json>``; on bad input ``ERROR <one line>`` and exit code 2.
Everything here is a call into the package: the same functions as the
pipelines (``run_area``, ``Sweep``, the probability maps, ``diagnose``).
"""

import json
import sys
from contextlib import ExitStack
from pathlib import Path


def emit(kind, text):
    print(f"{kind} {text}", flush=True)


def progress_of(total_label):
    """A ``progress(iterator, total)`` for Sweep.run that prints PROGRESS."""

    def wrap(it, total):
        emit("LOG", f"{total} {total_label}")
        for done, item in enumerate(it, 1):
            emit("PROGRESS", f"{100.0 * done / max(total, 1):.1f}")
            yield item

    return wrap


def check_output(folder):
    """An existing OUTPUT must be empty or a folder this package wrote."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"OUTPUT {folder}: exists and is not a folder")
    if folder.is_dir() and any(folder.iterdir()):
        ours = ("manifest.json", "calibration.json", "ensemble.csv", "diagnosis.json")
        known = [p for p in folder.rglob("*") if p.name in ours]
        if not known:
            raise ValueError(
                f"OUTPUT {folder}: is not empty and holds no DIPM outputs; "
                "choose an empty or new folder"
            )


def _client(workers, stack):
    if not workers:
        return None
    from distributed import Client

    from landlab_dipm.study import local_cluster

    return stack.enter_context(Client(stack.enter_context(local_cluster(workers))))


def _effects(specs):
    from landlab_dipm.effects.registry import make_effect

    return [make_effect(s) for s in specs]


def job_run(a):
    from landlab_dipm.workflow import run_area

    check_output(a["out"])

    def progress(dipm):
        total = dipm.parameters["max_time"]
        emit("PROGRESS", f"{min(100.0, 100.0 * dipm.time / total):.1f}")

    res = run_area(
        a["area"],
        out_dir=a["out"],
        effects=_effects(a.get("effects", [])),
        progress=progress,
        manning_n=a["manning_n"],
        critical_angle_deg=a["critical_angle_deg"],
    )
    summary = res.summary or {}
    return {
        "out": str(res.out_dir),
        "area": res.area.name,
        "accuracy_index": summary.get("accuracy_index"),
        "scores": summary.get("confusion"),
    }


def _study(a, grid, *, subfolder, masks):
    from landlab_dipm.study import Sweep, study_area

    check_output(a["out"])
    area = study_area(a["area"])
    sweep = Sweep([area], grid, out_dir=a["out"], masks=masks, subfolder=subfolder)
    return area, sweep


def _finish(a, sweep, area, probability):
    out = {"folder": str(sweep.folder(area.name)), "area": area.name}
    if probability:
        p = probability[area.name]
        out["probability"] = {
            "folder": str(sweep.folder(area.name) / "probability"),
            "runs": p["runs"],
            "auroc": p["auroc"],
        }
    if a.get("best"):
        emit("LOG", "writing the best run's folder")
        res = sweep.write_best(area.name)
        out["best"] = {
            "folder": str(res.out_dir),
            "accuracy_index": (res.summary or {}).get("accuracy_index"),
        }
    return out


def job_sweep(a):
    from landlab_dipm.probability import write_sweep_probability
    from landlab_dipm.study import ParameterGrid

    grid = ParameterGrid.from_ranges(
        {"manning_n": a["manning_n"], "critical_angle_deg": a["critical_angle_deg"]},
        effects=a.get("effects", []),
    )
    area, sweep = _study(a, grid, subfolder="sweep", masks=a["probability"])
    counts = None
    with ExitStack() as stack:
        sweep.client = _client(a.get("workers", 0), stack)
        if a.get("search"):
            counts = sweep.search(progress=progress_of("runs in this stage"))
        else:
            sweep.run(progress=progress_of("runs"))
    probability = {}
    if a["probability"]:
        probability = write_sweep_probability(sweep, a["margin"])
    extra = {
        n: {
            "probability": {
                "folder": "probability",
                "runs": p["runs"],
                "auroc": p["auroc"],
            }
        }
        for n, p in probability.items()
    }
    cal = sweep.write(a["margin"], search_counts=counts, extra=extra)[area.name]
    return {**_finish(a, sweep, area, probability), "best_point": cal["best"]}


def job_ensemble(a):
    from landlab_dipm.probability import EnsembleDesign, write_ensemble

    design = EnsembleDesign.from_ranges(
        a["ranges"], int(a["runs"]), seed=int(a["seed"]), effects=a.get("effects", [])
    )
    area, sweep = _study(a, design, subfolder="ensemble", masks=True)
    with ExitStack() as stack:
        sweep.client = _client(a.get("workers", 0), stack)
        sweep.run(progress=progress_of("runs"))
    return _finish(a, sweep, area, write_ensemble(sweep))


def job_diagnose(a):
    from landlab_dipm.diagnostics import Runner, diagnose, write_diagnosis
    from landlab_dipm.io import load_config, resolve_area

    check_output(a["out"])
    folder = resolve_area(a["area"], Path(a["area"]).parent)
    name = load_config(folder).name
    cache = Path(a["out"]) / "cache"
    with ExitStack() as stack:
        client = _client(a.get("workers", 0), stack)
        runner = Runner(folder, cache, client=client)
        emit("LOG", "calibrating the baseline, then the candidates")
        diag = diagnose(
            folder,
            runner,
            folds=int(a["folds"]),
            minutes=float(a["minutes"]),
            workers=max(1, int(a.get("workers", 0) or 1)),
        )
    write_diagnosis(a["out"], diag)
    d = diag.as_dict()
    return {
        "area": name,
        "out": str(a["out"]),
        "baseline_accuracy": d["baseline"]["accuracy_index"],
        "verdict": d["verdict"]["text"],
        "runs": d["runs"],
    }


JOBS = {
    "run": job_run,
    "sweep": job_sweep,
    "ensemble": job_ensemble,
    "diagnose": job_diagnose,
}


def main(argv):
    if len(argv) != 2 or argv[0] not in JOBS:
        emit("ERROR", f"usage: runner.py {{{','.join(JOBS)}}} JSON")
        return 2
    try:
        args = json.loads(argv[1])
        result = JOBS[argv[0]](args)
    except (ValueError, TypeError, OSError) as exc:
        text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        emit("ERROR", text)
        return 2
    emit("PROGRESS", "100")
    emit("RESULT", json.dumps(result, allow_nan=False))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
