"""Detailed runs: what they return, the cache, DEM-derived covariates."""

import numpy as np
import pytest
from areas import hidden_effect_area

from landlab_dipm.diagnostics.runs import (
    Runner,
    add_partition,
    decode_nodes,
    load_for_run,
    run_detailed,
)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    folder = tmp_path_factory.mktemp("runs") / "tiny"
    return hidden_effect_area(
        folder, effects=[], seed=3, shape=(40, 40), n_failures=3, score_baseline=False
    )


def test_run_detailed_agrees_with_the_study_run(tiny):
    from landlab_dipm.study import evaluate

    params = {"manning_n": 0.1, "critical_angle_deg": 6.0}
    res = run_detailed(tiny, params, threads=1)
    ref = evaluate(tiny, params, threads=1)
    assert res["accuracy_index"] == pytest.approx(ref["accuracy_index"])
    assert (res["tp"], res["fp"], res["fn"]) == (ref["tp"], ref["fp"], ref["fn"])
    # the simulated mask and the per-failure scores are consistent with it
    assert len(decode_nodes(res["simulated"])) == res["tp"] + res["fp"]
    # every simulated or observed cell goes to one failure: the shares add up
    area, _ = load_for_run(tiny)
    add_partition(area, res)
    for key in ("tp", "fp", "fn"):
        assert sum(r[key] for r in res["partition"]) == res[key], key
    ids = sorted(r["failure_id"] for r in res["per_failure"])
    assert ids == list(range(len(ids))) and len(ids) >= 2
    for fid, code in res["footprints"].items():
        assert decode_nodes(code).size > 0, fid


def test_runner_caches_and_counts(tiny, tmp_path):
    runner = Runner(tiny, tmp_path / "cache")
    jobs = [({"manning_n": 0.1, "critical_angle_deg": 6.0}, ())]
    first = runner.run(jobs * 2)  # one distinct run
    assert runner.ran == 1 and runner.runs == 1
    again = Runner(tiny, tmp_path / "cache").run(jobs)
    assert again[0]["accuracy_index"] == first[0]["accuracy_index"]
    fresh = Runner(tiny, tmp_path / "cache")
    fresh.run(jobs)
    assert fresh.ran == 0 and fresh.cached == 1


def test_runner_holds_fixed_parameters_for_every_run(tiny, tmp_path):
    # --k0 of diagnose/compare: every run gets it, a job's own value wins
    runner = Runner(tiny, tmp_path / "cache", fixed={"k0": 0.3})
    base = {"manning_n": 0.1, "critical_angle_deg": 6.0}
    held, own = runner.run([(base, ()), ({**base, "k0": 0.7}, ())])
    assert held["parameters"]["k0"] == 0.3
    assert own["parameters"]["k0"] == 0.7
    other = Runner(tiny, tmp_path / "cache")
    plain = other.run([(base, ())])[0]
    assert plain["parameters"]["k0"] == 0.5  # the default: not the held run
    assert other.ran == 1 and other.cached == 0


def test_an_effect_may_read_a_dem_derived_covariate(tiny, tmp_path):
    spec = "water_uptake:covariate=twi,threshold=8,rate=0.2,reduction=0.8"
    params = {"manning_n": 0.1, "critical_angle_deg": 6.0}
    wet = run_detailed(tiny, params, [spec], threads=1)
    dry = run_detailed(tiny, params, [], threads=1)
    # wet ground lowers i_cr: the flow reaches at least as far
    assert len(decode_nodes(wet["simulated"])) >= len(decode_nodes(dry["simulated"]))
    assert np.isfinite(wet["accuracy_index"])
