"""Probability maps: masks, AUROC, the Latin-hypercube design, the CLI."""

import importlib.util
import json
import math
import os
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import rasterio
from affine import Affine
from landlab import RasterModelGrid
from rio_cogeo.cogeo import cog_validate

from landlab_dipm.io.raster import RasterGeo
from landlab_dipm.masks import pack_mask, unpack_mask
from landlab_dipm.probability import (
    EnsembleDesign,
    near_best_indices,
    parse_ensemble,
    probability_maps,
    roc_points,
    write_probability,
)
from landlab_dipm.roc import auroc
from landlab_dipm.study import ParameterGrid, Sweep, study_area
from landlab_dipm.study_cache import RunCache

ROOT = Path(__file__).resolve().parents[1]


def _load(name, path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# ------------------------------------------------------------ pure parts


def test_masks_round_trip_odd_sizes():
    rng = np.random.default_rng(3)
    for size in (1, 7, 8, 9, 4001):
        mask = rng.random(size) < 0.3
        assert np.array_equal(unpack_mask(pack_mask(mask), size), mask)
    with pytest.raises(ValueError, match="not a packed mask"):
        unpack_mask("!!not base64!!", 3)


def _runs(*masks):
    n = len(masks[0][0])
    return [
        {"nodes": n, "reached": pack_mask(r), "deposit": pack_mask(d)} for r, d in masks
    ]


def test_three_hand_made_masks_give_their_fractions():
    runs = _runs(
        ([1, 1, 0, 0, 1], [1, 0, 0, 0, 0]),
        ([1, 0, 1, 0, 1], [1, 0, 0, 0, 0]),
        ([1, 0, 0, 0, 1], [0, 0, 0, 0, 1]),
    )
    maps = probability_maps(runs, 5)
    np.testing.assert_allclose(maps["reached"], [1, 1 / 3, 1 / 3, 0, 1])
    np.testing.assert_allclose(maps["deposit"], [2 / 3, 0, 0, 0, 1 / 3])
    with pytest.raises(ValueError, match="hold 5 nodes, not 6"):
        probability_maps(runs, 6)
    with pytest.raises(ValueError, match="no run"):
        probability_maps([], 5)


def test_auroc_by_hand():
    # observed 0.9, 0.3 against unobserved 0.8, 0.3, 0.1: pairs won
    # 1 + 1 + 1 (0.9) and 0 + 0.5 + 1 (0.3): 4.5 of 6
    assert auroc([0.9, 0.8, 0.3, 0.3, 0.1], [1, 0, 1, 0, 0]) == 0.75
    # a perfect ranking, a reversed one, a constant score
    assert auroc([1.0, 0.9, 0.2, 0.1], [1, 1, 0, 0]) == 1.0
    assert auroc([0.1, 0.2, 0.9, 1.0], [1, 1, 0, 0]) == 0.0
    assert auroc([0.5] * 4, [1, 0, 1, 0]) == 0.5
    # valid leaves a cell out; all observed: undefined
    assert auroc([0.9, 1.0, 0.0], [0, 1, 0], valid=[0, 1, 1]) == 1.0
    assert math.isnan(auroc([0.2, 0.4], [1, 1]))


def test_auroc_is_the_area_under_the_roc_points():
    rng = np.random.default_rng(7)
    score = rng.integers(0, 5, 300) / 4.0
    obs = rng.random(300) < 0.2 + 0.5 * score
    valid = np.ones(300, bool)
    roc = np.array([[1.0, 0.0, 0.0]] + roc_points(score, obs, valid))
    tpr, fpr = roc[:, 1], roc[:, 2]
    trapezoids = float(np.sum((fpr[1:] - fpr[:-1]) * (tpr[1:] + tpr[:-1]) / 2))
    assert auroc(score, obs) == pytest.approx(trapezoids, abs=1e-12)


def test_near_best_set():
    idx = [(0, 0), (0, 1), (1, 0), (1, 1)]
    assert near_best_indices(idx, [50.0, 70.0, None, 68.5], 2.0) == [(0, 1), (1, 1)]
    assert near_best_indices(idx, [50.0, 70.0, None, 68.5], 0.0) == [(0, 1)]


def test_latin_hypercube_design():
    d = EnsembleDesign.from_ranges("manning_n=0.05:0.2,critical_angle_deg=4:10", 8)
    assert d.size == 8 and d.indices()[-1] == (7,)
    for name, lo, hi in d.ranges:
        values = np.array(d.dims[d.names.index(name)][1])
        # one value in each of the 8 equal strata of the range
        strata = np.floor((values - lo) / (hi - lo) * 8).astype(int)
        assert sorted(strata.tolist()) == list(range(8)), name
    again = EnsembleDesign.from_ranges(
        {"manning_n": (0.05, 0.2), "critical_angle_deg": (4, 10)}, 8
    )
    assert again.samples == d.samples
    other = EnsembleDesign.from_ranges(
        {"manning_n": (0.05, 0.2), "critical_angle_deg": (4, 10)}, 8, seed=21
    )
    assert other.samples != d.samples
    params, effects = d.run_inputs((3,))
    assert params == d.point((3,)) and effects == ()


def test_design_with_an_effect_parameter():
    d = EnsembleDesign.from_ranges(
        {"manning_n": (0.05, 0.2), "water_uptake.reduction": (0.0, 0.8)}, 3
    )
    params, effects = d.run_inputs((1,))
    assert list(params) == ["manning_n"]
    (spec,) = effects
    value = d.point((1,))["water_uptake.reduction"]
    assert spec.startswith("water_uptake:") and f"reduction={value:g}" in spec


@pytest.mark.parametrize(
    "ranges, runs, message",
    [
        ("manning_n=-0.1:0.2", 4, "manning_n must be > 0"),
        ("manning_n=0.2:0.1", 4, "runs backwards"),
        ("manning_n=0.1", 4, "is not name=lo:hi"),
        ("manning_n=a:0.2", 4, "must be numbers"),
        ("snow=0:1", 4, "unknown model parameter 'snow'"),
        ("water_uptake.reduction=0:3", 4, "outside [0.0, 1.0]"),
        ("manning_n=0.05:0.2", 0, "--runs must be at least 1"),
    ],
)
def test_design_errors(ranges, runs, message):
    with pytest.raises(ValueError) as exc:
        EnsembleDesign.from_ranges(ranges, runs)
    assert message in str(exc.value)


def test_parse_ensemble_twice():
    with pytest.raises(ValueError, match="given twice"):
        parse_ensemble("manning_n=0.1:0.2,manning_n=0.1:0.3")


def test_write_probability_files_values_and_scores(tmp_path):
    # a 2 x 3 grid (node order: bottom row first), the top-left cell no data
    geo = RasterGeo("EPSG:6680", Affine(10, 0, 0, 0, -10, 20), (2, 3), 10)
    grid = RasterModelGrid((2, 3), xy_spacing=10.0)
    z = np.array([1.0, 1.0, 1.0, np.nan, 1.0, 1.0])
    grid.add_field("topographic__elevation", z, at="node")
    observed = np.array([1, 1, 0, 0, 0, 0], np.uint8)
    area = SimpleNamespace(name="hand", geo=geo, grid=grid, observed_mask=observed)
    masks = _runs(
        ([1, 1, 0, 1, 0, 0], [0, 1, 0, 0, 0, 0]),
        ([1, 0, 1, 1, 0, 0], [0, 0, 1, 0, 0, 0]),
        ([1, 0, 0, 1, 0, 1], [0, 0, 0, 0, 0, 1]),
    )
    members = [
        {"parameters": {"manning_n": n}, "effects": [], "key": k, "result": r}
        for n, k, r in zip(
            (0.1, 0.2, 0.3),
            "abc",
            [{"accuracy_index": 50.0, "masks": m} for m in masks],
            strict=True,
        )
    ]
    out = write_probability(tmp_path / "p", area, members, design={"method": "x"})
    with rasterio.open(tmp_path / "p" / "reach_probability.tif") as src:
        band, nodata = src.read(1), src.nodata
    # top row = nodes 3, 4, 5; bottom row = nodes 0, 1, 2
    assert nodata == -9999.0 and band[0, 0] == -9999.0
    np.testing.assert_allclose(band[0, 1:], [0, 1 / 3], rtol=1e-6)
    np.testing.assert_allclose(band[1], [1, 1 / 3, 1 / 3], rtol=1e-6)
    # valid cells: observed scores 1, 1/3; unobserved 1/3, 0, 1/3:
    # pairs 1 vs (1/3, 0, 1/3) = 3, 1/3 vs (1/3, 0, 1/3) = 0.5 + 1 + 0.5: 5 of 6
    assert out["auroc"]["reached"] == pytest.approx(5 / 6)
    # deposit: observed 0, 1/3; unobserved 1/3, 0, 1/3
    # 0 vs (1/3, 0, 1/3) = 0.5, 1/3 vs them = 0.5 + 1 + 0.5: 2.5 of 6
    assert out["auroc"]["deposit"] == pytest.approx(2.5 / 6)
    assert out["cells"] == {
        "valid": 5,
        "reached_by_any": 4,
        "reached_by_all": 1,
        "observed": 2,
    }
    saved = json.loads((tmp_path / "p" / "probability.json").read_text())
    assert saved == json.loads(json.dumps(out))
    assert [m["key"] for m in saved["members"]] == ["a", "b", "c"]
    for stem in ("reach_probability", "deposit_probability"):
        valid, errors, _ = cog_validate(tmp_path / "p" / f"{stem}.tif")
        assert valid and not errors, (stem, errors)
    qml = (tmp_path / "p" / "reach_probability.qml").read_text()
    assert 'type="singlebandpseudocolor"' in qml
    assert '<pixelListEntry min="0" max="0" percentTransparent="100"' in qml
    assert sorted(p.name for p in (tmp_path / "p").iterdir()) == sorted(out["files"])


# -------------------------------------------------------- sweeps and CLI


@pytest.fixture(scope="module")
def area_dir(tmp_path_factory):
    build = _load("pipeline_area_builder", ROOT / "tests" / "pipeline" / "conftest.py")
    return build.write_area(tmp_path_factory.mktemp("prob") / "tiny")


@pytest.fixture(scope="module")
def cli():
    return _load("sweep_area_cli", ROOT / "pipelines" / "sweep_area.py")


def test_a_cached_run_without_masks_counts_as_missing(area_dir, tmp_path):
    grid = ParameterGrid.from_ranges({"manning_n": "0.1,0.2"})
    area = study_area(area_dir)
    plain = Sweep([area], grid, out_dir=tmp_path)
    runs = plain.runs()
    for run in runs:
        RunCache(tmp_path / "tiny" / "cache").put(run.key, {"accuracy_index": 1.0})
    assert plain.missing(runs) == []
    keeping = Sweep([area], grid, out_dir=tmp_path, masks=True)
    assert keeping.missing(keeping.runs()) == runs


def test_ensemble_cli_maps_equal_the_mean_of_run_area(cli, area_dir, tmp_path, capsys):
    from landlab_dipm.workflow import run_area

    argv = [
        str(area_dir),
        "--ensemble",
        "manning_n=0.05:0.2,critical_angle_deg=4:10",
        "--runs",
        "3",
        "--serial",
        "--threads",
        "1",
        "--quiet",
        "--best",
        "--out",
        str(tmp_path / "ens"),
    ]
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    assert out.startswith("0 cached, 3 run (serially")
    folder = tmp_path / "ens" / "tiny"
    summary = json.loads((folder / "probability" / "probability.json").read_text())
    assert summary["runs"] == 3 and summary["set"]["method"] == "latin_hypercube"
    # the same three parameter sets run one by one through run_area
    stack, accuracies = [], []
    for i, member in enumerate(summary["members"]):
        res = run_area(area_dir, out_dir=tmp_path / f"m{i}", **member["parameters"])
        with rasterio.open(tmp_path / f"m{i}" / "affected.tif") as src:
            stack.append(src.read(1) == 1)
        accuracies.append(res.summary["accuracy_index"])
        assert member["accuracy_index"] == pytest.approx(accuracies[-1])
    with rasterio.open(folder / "probability" / "reach_probability.tif") as src:
        reach = src.read(1)
    np.testing.assert_allclose(reach, np.mean(stack, axis=0), atol=1e-7)
    with rasterio.open(area_dir / "dem.tif") as dem:
        assert reach.shape == dem.shape
    # the best run's folder is the best member's run_area folder
    best = int(np.argmax(accuracies))
    with rasterio.open(folder / "best" / "affected.tif") as src:
        assert np.array_equal(src.read(1) == 1, stack[best])
    scores = json.loads((folder / "best" / "scores.json").read_text())
    assert scores["accuracy_index"] == pytest.approx(accuracies[best])
    rows = (folder / "ensemble.csv").read_text().splitlines()
    assert len(rows) == 4 and rows[0].startswith("area,manning_n,critical_angle_deg")
    # again: everything cached, the same maps
    assert cli.main(argv) == 0
    assert capsys.readouterr().out.startswith("3 cached, 0 run")


def test_probability_of_a_sweeps_near_best_set(cli, area_dir, tmp_path, capsys):
    argv = [
        str(area_dir),
        "--manning-n",
        "0.05,0.2",
        "--critical-angle",
        "6",
        "--margin",
        "100",
        "--probability",
        "--serial",
        "--threads",
        "1",
        "--quiet",
        "--out",
        str(tmp_path),
    ]
    assert cli.main(argv) == 0
    cal = json.loads((tmp_path / "tiny" / "calibration.json").read_text())
    summary = json.loads(
        (tmp_path / "tiny" / "probability" / "probability.json").read_text()
    )
    assert summary["runs"] == 2 == cal["near_best_points"]
    assert cal["probability"]["auroc"] == summary["auroc"]
    assert 0.5 < summary["auroc"]["reached"] <= 1.0
    assert "tiny: probability of 2 runs (AUROC " in capsys.readouterr().out


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--ensemble", "manning_n=0.1:0.2", "--manning-n", "0.1"], "drop --manning-n"),
        (["--ensemble", "manning_n=0.1:0.2", "--search"], "drop --search"),
        (["--runs", "4"], "--runs needs --ensemble"),
        (["--ensemble", "manning_n=0.1:0.2", "--runs", "0"], "at least 1"),
        (["--ensemble", "manning_n=0.2:0.1"], "runs backwards"),
    ],
)
def test_bad_ensemble_options(cli, area_dir, tmp_path, capsys, extra, message):
    try:
        code = cli.main([str(area_dir), "--serial", "--out", str(tmp_path), *extra])
    except SystemExit as exc:
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


def test_probability_folder_that_is_a_file_stops_before_any_run(
    cli, area_dir, tmp_path, capsys
):
    (tmp_path / "tiny").mkdir()
    (tmp_path / "tiny" / "probability").write_text("mine")
    argv = [str(area_dir), "--manning-n", "0.1", "--critical-angle", "6"]
    code = cli.main([*argv, "--probability", "--serial", "--out", str(tmp_path)])
    assert code == 2
    assert "probability: exists and is not a folder" in capsys.readouterr().err
    assert (tmp_path / "tiny" / "probability").read_text() == "mine"
    assert not (tmp_path / "tiny" / "cache").exists()


@pytest.mark.slow
def test_masks_from_a_dask_worker_equal_the_serial_ones(area_dir, tmp_path):
    from distributed import Client

    from landlab_dipm.study import local_cluster

    grid = ParameterGrid.from_ranges({"manning_n": "0.05,0.2"})
    area = study_area(area_dir)
    serial = Sweep([area], grid, out_dir=tmp_path / "serial", threads=1, masks=True)
    serial.run()
    with local_cluster(1, silence_logs=50) as lc, Client(lc) as client:
        dist = Sweep([area], grid, out_dir=tmp_path / "dask", client=client, masks=True)
        dist.run()
        pids = client.run(os.getpid)
    assert dist.ran == 2 and os.getpid() not in pids.values()
    for i, r in serial.results["tiny"].items():
        assert dist.results["tiny"][i]["masks"] == r["masks"]
    # and from the cache, in a new sweep, without running anything
    again = Sweep([area], grid, out_dir=tmp_path / "dask", masks=True)
    again.run()
    assert again.ran == 0 and again.cached == 2
    assert again.results["tiny"] == dist.results["tiny"]
