"""The discovery loop, step 3: add an effect and watch the error fall.

:func:`compare` calibrates the baseline and the extended model (the baseline
plus the given effects, with their parameters as given) **the same way**:
the same search over the same ``(n, i_cr)`` grid
(:func:`~.diagnose.calibrate_with_effects`), through the same run cache, so
the runs a diagnosis already made are not repeated. The extended model holds
the baseline (its effects switched off), so its search also climbs from the
baseline's calibrated point, as the diagnosis's local searches do: the
accuracy surface has several peaks, and the coarse search of the extended
model alone can settle on another one. Besides the two
calibrated scores it gives an accuracy ladder (paper defaults, calibrated
baseline, effect added at the baseline's parameters, extended calibrated),
the per-failure change and, with enough failures, the cross-validated gain
over failures (:func:`~.candidates.cross_validate`).
"""

import math
import time
from dataclasses import dataclass, field

from ..scoring import accuracy_index, jsonable
from .calibration import BASELINE_BUDGET, calibrate_with_effects
from .candidates import Family, cross_validate, make_folds
from .error_maps import run_error_map
from .runs import add_partition, canonical_effects, load_for_run

__all__ = ["Comparison", "compare", "PAPER_DEFAULTS"]

#: The paper's average parameters, the first rung of the ladder.
PAPER_DEFAULTS = {"manning_n": 0.1, "critical_angle_deg": 6.0}


@dataclass
class Comparison:
    """Baseline and extended model, calibrated alike (see :func:`compare`)."""

    area: object
    effects: tuple
    baseline: Family
    extended: Family
    ladder: list
    cross_validation: dict | None
    runs: int
    seconds: float
    maps: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)

    def best(self, which):
        fam = self.baseline if which == "baseline" else self.extended
        k = fam.best()
        return fam.points[k], fam.results[k]

    def per_failure(self):
        """Per failure: accuracy of the calibrated baseline and extended model."""
        _, rb = self.best("baseline")
        _, re = self.best("extended")
        ext = {row["failure_id"]: row for row in re["per_failure"]}
        out = []
        for row in rb["per_failure"]:
            other = ext.get(row["failure_id"], {})

            def acc(r):
                counts = (r.get(k, 0) for k in ("tp", "fp", "fn"))
                return jsonable(accuracy_index(*counts))

            a, b = acc(row), acc(other) if other else None
            out.append(
                {
                    "failure_id": row["failure_id"],
                    "baseline_accuracy": a,
                    "extended_accuracy": b,
                    "change": None if a is None or b is None else b - a,
                    "baseline_runout_error_m": row.get("runout_error_m"),
                    "extended_runout_error_m": other.get("runout_error_m"),
                }
            )
        return out

    def as_dict(self):
        from ..scoring import jsonable

        pb, rb = self.best("baseline")
        pe, re = self.best("extended")
        return jsonable(
            {
                "area": self.area.name,
                "baseline": {
                    "parameters": {
                        "manning_n": pb["manning_n"],
                        "critical_angle_deg": pb["critical_angle_deg"],
                    },
                    "accuracy_index": rb["accuracy_index"],
                    "confusion": {k: rb[k] for k in ("tp", "fp", "fn", "tn")},
                    "runs": len(self.baseline.points),
                },
                "extended": {
                    "effects": list(self.effects),
                    "parameters": {
                        "manning_n": pe["manning_n"],
                        "critical_angle_deg": pe["critical_angle_deg"],
                    },
                    "accuracy_index": re["accuracy_index"],
                    "confusion": {k: re[k] for k in ("tp", "fp", "fn", "tn")},
                    "runs": len(self.extended.points),
                },
                "gain": re["accuracy_index"] - rb["accuracy_index"],
                "ladder": self.ladder,
                "cross_validation": self.cross_validation,
                "per_failure": self.per_failure(),
                "runs": self.runs,
                "seconds": self.seconds,
                "notes": self.notes,
            }
        )


def compare(
    area_path,
    effects,
    runner,
    *,
    budget=BASELINE_BUDGET,
    folds=5,
    repeats=20,
    seed=0,
    allow_outside=False,
):
    """Calibrate the baseline and the baseline plus ``effects`` alike; compare.

    Parameters
    ----------
    area_path : path-like
    effects : sequence of str or Effect
        The effects to add, with their parameters (``NAME:param=value,...``
        or ``module:Class:...``).
    runner : Runner
    budget : int
        Runs of each calibration (the same for both).
    folds, repeats, seed
        Cross-validation over failures of the calibrated models.

    Returns
    -------
    Comparison
    """
    t0 = time.perf_counter()
    area, _ = load_for_run(area_path, allow_outside=allow_outside)
    effects = canonical_effects(effects)
    if not effects:
        raise ValueError("compare needs at least one effect to add")
    baseline = calibrate_with_effects(runner, (), budget=budget, name="baseline")
    pb = baseline.points[baseline.best()]
    # the extended model holds the baseline (its effects at zero): its search
    # also climbs from where the baseline was calibrated
    extended = calibrate_with_effects(
        runner, effects, budget=budget, name="extended", starts=[pb["index"]]
    )
    at_base = {k: pb[k] for k in ("manning_n", "critical_angle_deg")}
    default_run, added_run = runner.run([(PAPER_DEFAULTS, ()), (at_base, effects)])
    rb = baseline.results[baseline.best()]
    re = extended.results[extended.best()]
    pe = extended.points[extended.best()]
    ladder = [
        {
            "step": "baseline, paper defaults",
            "parameters": dict(PAPER_DEFAULTS),
            "effects": [],
            "accuracy_index": default_run["accuracy_index"],
        },
        {
            "step": "baseline, calibrated",
            "parameters": at_base,
            "effects": [],
            "accuracy_index": rb["accuracy_index"],
        },
        {
            "step": "effect added at the baseline's n, i_cr",
            "parameters": at_base,
            "effects": list(effects),
            "accuracy_index": added_run["accuracy_index"],
        },
        {
            "step": "extended, calibrated",
            "parameters": {k: pe[k] for k in ("manning_n", "critical_angle_deg")},
            "effects": list(effects),
            "accuracy_index": re["accuracy_index"],
        },
    ]
    notes = []
    for res in [*baseline.results, *extended.results]:
        add_partition(area, res)
    ids = [row["failure_id"] for row in rb["partition"]]
    units = [[k] for k in ids]
    cv = None
    if len(units) >= 2:
        cv = cross_validate(
            extended,
            baseline,
            ids,
            make_folds(units, folds, repeats=repeats, seed=seed),
        )
    else:
        notes.append(
            "a single failure: no cross-validation over failures; the gain is in-sample"
        )
    maps = {"baseline": run_error_map(area, rb), "extended": run_error_map(area, re)}
    gain = (re["accuracy_index"] or math.nan) - (rb["accuracy_index"] or math.nan)
    if gain < 0:
        notes.append(
            "the extended model scores below the baseline: the effect does not help here"  # noqa: E501
        )
    return Comparison(
        area=area,
        effects=effects,
        baseline=baseline,
        extended=extended,
        ladder=ladder,
        cross_validation=cv,
        runs=runner.runs,
        seconds=time.perf_counter() - t0,
        maps=maps,
        notes=notes,
    )
