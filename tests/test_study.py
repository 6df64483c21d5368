"""Parameter studies: ranges, grids, the run cache, sweeps, search, clusters.

Tests that start a ``dask.distributed`` cluster are named ``test_cluster_*``
and marked ``slow``; they listen on loopback (127.0.0.1) only.
"""

import importlib.util
import json
import math
import os
import shutil
import signal
from pathlib import Path

import numpy as np
import pytest

from landlab_dipm import study, study_cache
from landlab_dipm.study import (
    ParameterGrid,
    Sweep,
    calibrate,
    evaluate,
    numba_threads,
    parse_values,
    refine_search,
    study_area,
)

ROOT = Path(__file__).resolve().parents[1]
SMALL = {"manning_n": "0.05:0.2:3", "critical_angle_deg": "4:10:3"}


def _write_area(path, **kw):
    spec = importlib.util.spec_from_file_location(
        "pipeline_area_builder", ROOT / "tests" / "pipeline" / "conftest.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.write_area(path, **kw)


def _observed_box(root, x_hi):
    """Replace the observed area of a built area by a shorter or longer box."""
    import geopandas as gpd
    from shapely.geometry import box

    left, y_mid = 10000.0, 50000.0 - 200.0
    obs = box(left + 60, y_mid - 40, left + x_hi, y_mid + 40)
    gpd.GeoDataFrame({"id": [1]}, geometry=[obs], crs="EPSG:6680").to_file(
        root / "observed.gpkg"
    )


@pytest.fixture(scope="module")
def area_dir(tmp_path_factory):
    return _write_area(tmp_path_factory.mktemp("study") / "tiny")


@pytest.fixture(scope="module")
def area(area_dir):
    return study_area(area_dir)


def _scores(results):
    """Results without the wall-clock time, for exact comparison."""
    return {
        i: {k: v for k, v in r.items() if k != "run_time_s"} for i, r in results.items()
    }


# ---------------------------------------------------------------- ranges


@pytest.mark.parametrize(
    "text, expected",
    [
        ("0.03:0.3:4", (0.03, 0.12, 0.21, 0.3)),
        ("2:12:6", (2.0, 4.0, 6.0, 8.0, 10.0, 12.0)),
        ("0.1:0.1:1", (0.1,)),
        ("0.15, 0.05,0.1", (0.05, 0.1, 0.15)),
        ("6", (6.0,)),
    ],
)
def test_parse_values(text, expected):
    assert parse_values(text, "x") == expected


def test_parse_values_rounds_linspace_noise():
    values = parse_values("0.03:0.3:8", "manning_n")
    assert values[1] == 0.0685714285714 and len(values) == 8
    assert all(len(repr(v)) <= 16 for v in values)


@pytest.mark.parametrize(
    "text, message",
    [
        ("0.3:0.03:5", "runs backwards"),
        ("0.1:0.2:0", "at least 1"),
        ("0.1:0.2:1", "needs lo == hi"),
        ("0.1:0.2:2.5", "whole number"),
        ("a:0.2:3", "'a' in 'a:0.2:3' is not a number"),
        ("0.1,x", "is not a number"),
        ("0.1:nan:3", "not finite"),
        ("0.1:0.2", "not lo:hi:count"),
        ("0.1,0.1", "repeats"),
        ("", "empty"),
    ],
)
def test_parse_values_errors(text, message):
    with pytest.raises(ValueError, match=message):
        parse_values(text, "manning_n")


def test_grid_bounds_and_effect_dimensions():
    with pytest.raises(ValueError, match="manning_n must be > 0"):
        ParameterGrid.from_ranges({"manning_n": "-0.1:0.2:3"})
    with pytest.raises(ValueError, match=r"critical_angle_deg must be in \[0, 90\)"):
        ParameterGrid.from_ranges({"critical_angle_deg": "10,95"})
    with pytest.raises(ValueError, match="unknown model parameter"):
        ParameterGrid.from_ranges({"manning": "0.1"})
    with pytest.raises(ValueError, match=r"reduction=1.5 outside \[0.0, 1.0\]"):
        ParameterGrid.from_ranges(
            {"manning_n": "0.1"}, effect_params={"water_uptake.reduction": "0:1.5:3"}
        )
    with pytest.raises(ValueError, match="has no parameter 'speed'"):
        ParameterGrid.from_ranges(
            {"manning_n": "0.1"}, effect_params={"water_uptake.speed": "0:1:3"}
        )
    with pytest.raises(ValueError, match="unknown effect 'snow'"):
        ParameterGrid.from_ranges({"manning_n": "0.1"}, effects=["snow"])
    grid = ParameterGrid.from_ranges(
        {"manning_n": "0.05,0.1", "critical_angle_deg": "6"},
        effects=["water_uptake:rate=0.2"],
        effect_params={"water_uptake.reduction": "0:0.8:5"},
    )
    assert grid.shape == (2, 1, 5) and grid.size == 10
    assert grid.names[-1] == "water_uptake.reduction"
    params, effects = grid.run_inputs((1, 0, 4))
    assert params == {"manning_n": 0.1, "critical_angle_deg": 6.0}
    (spec,) = effects
    assert "rate=0.2" in spec and "reduction=0.8" in spec
    from landlab_dipm.effects.registry import make_effect

    assert make_effect(spec).params["reduction"] == 0.8


# ----------------------------------------------------------------- cache


def test_run_key_covers_inputs_params_effects_version(area_dir, tmp_path):
    hashes = study_cache.input_hashes(area_dir)
    assert set(hashes) == {
        "area.toml",
        "dem.tif",
        "failures.gpkg",
        "observed.gpkg",
        "covariates/landcover.tif",
    }
    key = study_cache.run_key(hashes, {"manning_n": 0.1}, (), "0.1.0", "c")
    assert key == study_cache.run_key(hashes, {"manning_n": 0.1}, [], "0.1.0", "c")
    others = [
        study_cache.run_key(hashes, {"manning_n": 0.11}, (), "0.1.0", "c"),
        study_cache.run_key(
            hashes, {"manning_n": 0.1}, ("water_uptake",), "0.1.0", "c"
        ),
        study_cache.run_key(hashes, {"manning_n": 0.1}, (), "0.2.0", "c"),
        study_cache.run_key(hashes, {"manning_n": 0.1}, (), "0.1.0", "d"),
        study_cache.run_key(
            {**hashes, "dem.tif": "0" * 64}, {"manning_n": 0.1}, (), "0.1.0", "c"
        ),
    ]
    assert len({key, *others}) == 6
    # a copy hashes the same; editing an input file changes its hash
    copy = Path(shutil.copytree(area_dir, tmp_path / "copy"))
    assert study_cache.input_hashes(copy) == hashes
    _observed_box(copy, 300.0)
    assert study_cache.input_hashes(copy)["observed.gpkg"] != hashes["observed.gpkg"]


def test_run_cache_ignores_broken_entries(tmp_path):
    cache = study_cache.RunCache(tmp_path / "cache")
    key, other = "a" * 64, "b" * 64
    cache.put(key, {"accuracy_index": 50.0}, area="x")
    assert cache.get(key) == {"accuracy_index": 50.0}
    cache.path(other).write_text("{not json")
    assert cache.get(other) is None
    cache.path(other).write_text(json.dumps({"key": key, "result": {}}))
    assert cache.get(other) is None  # an entry filed under the wrong key
    assert not [p for p in cache.folder.iterdir() if p.name.startswith(".")]
    with pytest.raises(ValueError, match="not a cache key"):
        cache.path("../x")


# ------------------------------------------------------------ evaluate


def test_evaluate_is_deterministic_and_matches_the_workflow(area_dir):
    from landlab_dipm.io import load_area
    from landlab_dipm.workflow import model_parameters, score, simulate

    params = {"manning_n": 0.1, "critical_angle_deg": 6.0}
    a = evaluate(area_dir, params, threads=1)
    b = evaluate(str(area_dir), params, threads=1)  # from the per-process cache
    assert _scores({0: a}) == _scores({0: b})
    loaded = load_area(area_dir)
    p = model_parameters(loaded, **params)
    with numba_threads(1):  # a busy machine makes thread pools crawl
        summary, _ = score(loaded, simulate(loaded, p), p)
    assert a["accuracy_index"] == summary["accuracy_index"]
    assert [a[k] for k in ("tp", "fp", "fn", "tn")] == list(
        summary["confusion"].values()
    )
    assert a["parameters"]["spacing"] == 5.0 and a["at_rest"]
    json.dumps(a, allow_nan=False)


def test_study_area_needs_an_observed_area(tmp_path):
    bare = _write_area(tmp_path / "bare", observed=False)
    with pytest.raises(ValueError, match="no observed area"):
        study_area(bare)


# ----------------------------------------------------------------- sweeps


def test_sweep_writes_outputs_and_resumes(area, tmp_path):
    grid = ParameterGrid.from_ranges(SMALL)
    first = Sweep([area], grid, out_dir=tmp_path, threads=1)
    it = first.iter_runs(first.runs())
    for _ in range(4):  # interrupted after four runs
        next(it)
    it.close()
    assert (first.cached, first.ran) == (0, 4)
    assert len(list((tmp_path / "tiny" / "cache").glob("*.json"))) == 4

    again = Sweep([area], grid, out_dir=tmp_path, threads=1)
    again.run()
    assert (again.cached, again.ran) == (4, 5)
    cals = again.write(margin=2.0)
    folder = tmp_path / "tiny"
    cal = json.loads((folder / "calibration.json").read_text())
    assert cal == cals["tiny"]
    assert set(cal) >= {"best", "near_best_ranges", "runs"}
    assert set(cal["best"]) == {"manning_n", "critical_angle_deg", "accuracy_index"}
    assert cal["runs"] == 9 and cal["near_best_ranges"]["margin"] == 2.0
    acc = {i: r["accuracy_index"] for i, r in again.results["tiny"].items()}
    assert cal["best"]["accuracy_index"] == max(acc.values())
    near = [grid.point(i) for i, a in acc.items() if a >= max(acc.values()) - 2.0]
    for name in ("manning_n", "critical_angle_deg"):
        values = [p[name] for p in near]
        assert cal["near_best_ranges"][name] == [min(values), max(values)]

    import csv

    rows = list(csv.DictReader((folder / "sweep.csv").open()))
    assert len(rows) == 9
    for col in ("manning_n", "critical_angle_deg", "tp", "fp", "fn", "tn"):
        assert col in rows[0]
    for col in ("accuracy_index", "run_time_s", "key", "density", "spacing"):
        assert col in rows[0]
    keys = {p.stem for p in (folder / "cache").glob("*.json")}
    assert {r["key"] for r in rows} == keys
    assert (folder / "sweep.png").stat().st_size > 10_000

    third = Sweep([area], grid, out_dir=tmp_path, threads=1)
    third.run()
    assert (third.cached, third.ran) == (9, 0)
    assert _scores(third.results["tiny"]) == _scores(again.results["tiny"])


def test_joint_calibration_of_two_areas(area, tmp_path):
    other_dir = _write_area(tmp_path / "areas" / "short", name="short")
    _observed_box(other_dir, 260.0)
    other = study_area(other_dir)
    grid = ParameterGrid.from_ranges(
        {"manning_n": "0.1,0.2", "critical_angle_deg": "4,8"}
    )
    sweep = Sweep([area, other], grid, out_dir=tmp_path / "out", threads=1)
    sweep.run()
    cals = sweep.write(margin=1.0)
    assert set(cals) == {"tiny", "short", "joint"}
    joint = json.loads((tmp_path / "out" / "joint" / "calibration.json").read_text())
    mean = {
        i: (sweep.results["tiny"][i]["accuracy_index"] + r["accuracy_index"]) / 2
        for i, r in sweep.results["short"].items()
    }
    assert joint["best"]["accuracy_index"] == pytest.approx(max(mean.values()))
    assert joint["runs"] == 4 and joint["area"] == ["tiny", "short"]
    assert (tmp_path / "out" / "joint" / "sweep.png").exists()
    assert (tmp_path / "out" / "joint" / "sweep.csv").read_text().count("\n") == 5
    assert cals["tiny"]["best"] != cals["short"]["best"]


def test_effect_dimension_sweep(area, tmp_path):
    grid = ParameterGrid.from_ranges(
        {"manning_n": "0.1", "critical_angle_deg": "6"},
        effects=["landcover_roughness:factor=2"],
        effect_params={"landcover_roughness.factor": "1,4"},
    )
    sweep = Sweep([area], grid, out_dir=tmp_path, threads=1)
    sweep.run()
    cal = sweep.write()["tiny"]
    assert set(cal["best"]) == {
        "manning_n",
        "critical_angle_deg",
        "landcover_roughness.factor",
        "accuracy_index",
    }
    r = sweep.results["tiny"]
    assert r[(0, 0, 0)]["accuracy_index"] != r[(0, 0, 1)]["accuracy_index"]


def test_effect_needing_a_missing_covariate_is_refused(area):
    grid = ParameterGrid.from_ranges({"manning_n": "0.1"}, effects=["bed_entrainment"])
    with pytest.raises(ValueError, match="needs .*soil_depth"):
        Sweep([area], grid)


# ---------------------------------------------------------- calibration


def test_calibrate_ties_and_nan():
    pts = [{"n": v} for v in (1.0, 2.0, 3.0, 4.0)]
    c = calibrate(pts, [50.0, math.nan, 50.0, 49.5], margin=0.0)
    assert c["best"] == {"n": 1.0, "accuracy_index": 50.0}
    assert c["near_best_ranges"] == {"n": [1.0, 3.0], "margin": 0.0}
    assert c["runs"] == 3
    with pytest.raises(ValueError, match="margin"):
        calibrate(pts, [1, 2, 3, 4], margin=-1)


def test_refine_search_on_a_ridge():
    # best on a ridge along an edge of the grid, second hill inside
    z = np.zeros((8, 6))
    z[:] = 60.0 + np.add.outer(-np.abs(np.arange(8) - 5), -np.abs(np.arange(6) - 1))
    z[0, 3:] = [75.5, 78.0, 76.9]
    best, seen = refine_search(z.shape, lambda pts: [z[p] for p in pts])
    assert best == (0, 4) and len(seen) <= 16
    assert all(seen[p] == z[p] for p in seen)


def test_search_matches_the_full_grid_in_a_third_of_the_runs(area, tmp_path):
    grid = ParameterGrid.from_ranges(
        {"manning_n": "0.03:0.3:8", "critical_angle_deg": "2:12:6"}
    )
    full = Sweep([area], grid, out_dir=tmp_path, threads=1)
    full.run()
    best_full = full.calibration("tiny")["best"]["accuracy_index"]

    search = Sweep([area], grid, out_dir=tmp_path / "search", threads=1)
    counts = search.search()
    assert counts["tiny"] == search.ran <= grid.size // 3
    cal = search.write(search_counts=counts)["tiny"]
    assert cal["best"]["accuracy_index"] >= best_full - 1.0
    assert cal["search"] == {
        "method": "refine_search",
        "runs": counts["tiny"],
        "grid_size": 48,
    }
    for i, r in search.results["tiny"].items():  # same runs, same scores
        assert r["accuracy_index"] == full.results["tiny"][i]["accuracy_index"]


# -------------------------------------------------------------- clusters


@pytest.fixture(scope="module")
def cluster():
    from distributed import Client

    from landlab_dipm.study import ALLOWED_FAILURES, local_cluster

    with (
        local_cluster(2, host="127.0.0.1", silence_logs=50) as lc,
        Client(lc) as client,
    ):
        client.wait_for_workers(2)
        assert lc.scheduler.allowed_failures == ALLOWED_FAILURES
        assert lc.scheduler_address.startswith("tcp://127.0.0.1:")
        yield lc, client


@pytest.mark.slow
def test_cluster_scores_equal_serial(area, tmp_path, cluster):
    _, client = cluster
    client.wait_for_workers(2, timeout=60)
    grid = ParameterGrid.from_ranges(SMALL)
    serial = Sweep([area], grid, out_dir=tmp_path / "serial", threads=1)
    serial.run()
    dist = Sweep([area], grid, out_dir=tmp_path / "dask", client=client)
    dist.run()
    assert dist.ran == 9
    assert _scores(dist.results["tiny"]) == _scores(serial.results["tiny"])
    pids = client.run(os.getpid)
    assert len(set(pids.values())) == 2 and os.getpid() not in pids.values()


@pytest.mark.slow
def test_cluster_survives_a_killed_worker(area, tmp_path, cluster):
    _, client = cluster
    client.wait_for_workers(2, timeout=60)
    grid = ParameterGrid.from_ranges(SMALL)
    ref = Sweep([area], grid, out_dir=tmp_path / "ref", threads=1)
    ref.run()
    sweep = Sweep([area], grid, out_dir=tmp_path / "dask", client=client)
    killed = None
    for _run, _result, _cached in sweep.iter_runs(sweep.runs()):
        if killed is None:
            busy = [w for w, keys in client.processing().items() if keys]
            victim = busy[0] if busy else next(iter(client.scheduler_info()["workers"]))
            killed = client.run(os.getpid, workers=[victim])[victim]
            os.kill(killed, signal.SIGKILL)
    assert killed is not None and sweep.ran == 9
    assert _scores(sweep.results["tiny"]) == _scores(ref.results["tiny"])
    client.wait_for_workers(2, timeout=120)  # the nanny brings it back
    assert killed not in client.run(os.getpid).values()


def test_three_parameter_search_costs_at_most_half_again_the_two_parameter_one():
    # A smooth peak over (n, i_cr, k0) indices at (5, 2, 1), k0 adding a bowl
    # of its own: the 3-D search finds it within 1.5x the 2-D search's runs.
    def f2(pts):
        return [-((i - 5) ** 2) - 3 * (j - 2) ** 2 for i, j in pts]

    def f3(pts):
        return [
            -((i - 5) ** 2) - 3 * (j - 2) ** 2 - 4 * (k - 1) ** 2 for i, j, k in pts
        ]

    _, seen2 = study.refine_search((8, 6), f2)
    best3, seen3 = study.refine_search((8, 6, 5), f3)
    assert best3 == (5, 2, 1)
    assert len(seen3) <= 1.5 * study.default_budget((8, 6))
    assert len(seen2) <= study.default_budget((8, 6))


def test_calibration_says_when_the_optimum_is_not_bracketed():
    dims = [("manning_n", (0.1, 0.2, 0.3)), ("critical_angle_deg", (4.0, 8.0))]
    assert study.bracketing(dims, {"manning_n": 0.2, "critical_angle_deg": 8.0}) == {
        "critical_angle_deg": "high"
    }
    assert study.bracketing(dims, {"manning_n": 0.1, "critical_angle_deg": 4.0}) == {
        "manning_n": "low",
        "critical_angle_deg": "low",
    }
    inner = [("manning_n", (0.1, 0.2, 0.3)), ("critical_angle_deg", (4.0, 6.0, 8.0))]
    assert study.bracketing(inner, {"manning_n": 0.2, "critical_angle_deg": 6.0}) == {}


# ------------------------------------------------------- runs not at rest


def _fake(acc, rest):
    return {"accuracy_index": acc, "at_rest": rest, "parameters": {}}


def test_runs_still_moving_are_never_best_or_near_best(area, tmp_path):
    grid = ParameterGrid.from_ranges(
        {"manning_n": "0.1,0.2", "critical_angle_deg": "4,8"}
    )
    sweep = Sweep([area], grid, out_dir=tmp_path, threads=1)
    # the best score is a run that ended at max_time still moving
    accs = {(0, 0): (90.0, False), (0, 1): (70.0, True)}
    accs.update({(1, 0): (69.0, True), (1, 1): (60.0, True)})
    for i, (acc, rest) in accs.items():
        sweep.results["tiny"][i] = _fake(acc, rest)
        sweep.keys["tiny"][i] = f"k{i[0]}{i[1]}"
    cal = sweep.write(margin=2.0)["tiny"]
    assert cal["best"]["accuracy_index"] == 70.0
    assert cal["near_best_points"] == 2  # 70 and 69, not the moving 90
    assert cal["not_at_rest"]["count"] == 1
    assert cal["not_at_rest"]["points"] == [grid.point((0, 0))]
    import csv

    rows = list(csv.DictReader((tmp_path / "tiny" / "sweep.csv").open()))
    counted = {r["key"]: r["counted"] for r in rows}
    assert counted["k00"] == "False" and counted["k01"] == "True"


def test_a_sweep_where_nothing_rests_is_refused(area, tmp_path):
    grid = ParameterGrid.from_ranges({"manning_n": "0.1", "critical_angle_deg": "4"})
    sweep = Sweep([area], grid, out_dir=tmp_path, threads=1)
    sweep.results["tiny"][(0, 0)] = _fake(80.0, False)
    sweep.keys["tiny"][(0, 0)] = "k"
    with pytest.raises(ValueError, match="no run came to rest within max_time"):
        sweep.write()


def test_a_short_max_time_run_is_reported_not_at_rest(area_dir):
    result = evaluate(area_dir, {"max_time": 2.0}, threads=1)
    assert result["at_rest"] is False and result["simulated_time_s"] <= 2.0 + 1e-9


def test_a_sweep_into_an_area_folder_is_refused(area, area_dir):
    grid = ParameterGrid.from_ranges({"manning_n": "0.1", "critical_angle_deg": "4"})
    with pytest.raises(ValueError, match="area"):
        Sweep([area], grid, out_dir=area_dir.parent, threads=1)
