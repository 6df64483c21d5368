"""The statistics of the diagnosis on constructed data (no simulation)."""

import math

import numpy as np
import pytest

from landlab_dipm.diagnostics.candidates import (
    Family,
    cross_validate,
    failure_units,
    make_folds,
)
from landlab_dipm.diagnostics.runs import decode_nodes, encode_nodes
from landlab_dipm.diagnostics.signals import (
    cramers_v,
    holm,
    signflip_p,
    smd,
    spearman_permutation_p,
)
from landlab_dipm.diagnostics.terrain import curvatures, dem_covariates, slope_deg
from landlab_dipm.engine import tidy_params

# ---------------------------------------------------------------- terrain


def test_slope_of_a_plane_is_exact():
    ny, nx, dx = 12, 15, 10.0
    y, x = np.mgrid[0:ny, 0:nx] * dx
    z = 100.0 - 0.3 * x + 0.4 * y  # |grad| = 0.5
    s = slope_deg(z.ravel(), (ny, nx), dx).reshape(ny, nx)
    assert np.allclose(s[1:-1, 1:-1], math.degrees(math.atan(0.5)))


def test_curvatures_vanish_on_a_plane_and_have_their_signs():
    ny, nx, dx = 11, 11, 10.0
    y, x = np.mgrid[0:ny, 0:nx] * dx
    prof, plan = curvatures((0.2 * x + 0.1 * y).ravel(), (ny, nx), dx)
    assert np.allclose(prof, 0.0, atol=1e-12) and np.allclose(plan, 0.0, atol=1e-12)
    # a slope that flattens downhill (concave profile) is positive
    prof, _ = curvatures((0.01 * y**2 + 0.05 * y).ravel(), (ny, nx), dx)
    assert prof.reshape(ny, nx)[5, 5] > 0
    # a valley (contours bending uphill) has converging flow: plan > 0
    z = 0.4 * np.abs(x - 50.0) + 0.2 * y + 0.001 * (x - 50.0) ** 2
    _, plan = curvatures(z.ravel(), (ny, nx), dx)
    assert plan.reshape(ny, nx)[5, 5] > 0


def test_derived_covariates_of_a_valley():
    ny, nx, dx = 30, 21, 10.0
    y, x = np.mgrid[0:ny, 0:nx] * dx
    z = (0.5 * np.abs(x - 100.0) + 0.1 * y).ravel()
    z[0] = np.nan
    cov = dem_covariates(z, (ny, nx), dx, channel_area=2000.0)
    axis = 15 * nx + 10
    side = 15 * nx + 2
    assert np.isnan(cov["slope"][0]) and np.isnan(cov["twi"][0])
    # drainage grows down the valley axis; the axis is the wettest, a channel
    drainage = cov["log_drainage"].reshape(ny, nx)[:, 10]
    assert drainage[5] > drainage[25]
    assert cov["twi"][axis] > cov["twi"][side]
    assert cov["channel_dist"][axis] == 0.0
    assert cov["channel_dist"][side] == pytest.approx(80.0)


# ----------------------------------------------------------- statistics


def test_smd_and_cramers_v():
    rng = np.random.default_rng(1)
    a = rng.normal(1.0, 1.0, 4000)
    b = rng.normal(0.0, 1.0, 4000)
    assert smd(a, b) == pytest.approx(1.0, abs=0.06)
    assert math.isnan(smd([1.0], [2.0, 3.0]))
    assert cramers_v([1, 1, 2, 2], [1, 1, 2, 2]) == pytest.approx(0.0)
    assert cramers_v([1, 1, 1], [2, 2, 2]) == pytest.approx(1.0)


def test_signflip_p_is_exact_and_uniformish_under_the_null():
    assert signflip_p([1.0, 1.0, 1.0, 1.0]) == pytest.approx(2 / 16)
    assert signflip_p([1.0, -1.0, 1.0, -1.0]) == pytest.approx(1.0)
    assert math.isnan(signflip_p([1.0, 2.0]))
    rng = np.random.default_rng(2)
    ps = [signflip_p(rng.normal(size=10)) for _ in range(300)]
    assert 0.02 < np.mean(np.asarray(ps) < 0.1) < 0.2


def test_spearman_permutation():
    rng = np.random.default_rng(3)
    x = rng.normal(size=30)
    rho, p = spearman_permutation_p(x, x + 0.3 * rng.normal(size=30))
    assert rho > 0.8 and p < 0.01
    rho, p = spearman_permutation_p(x, rng.normal(size=30))
    assert abs(rho) < 0.5 and p > 0.01
    assert all(math.isnan(v) for v in spearman_permutation_p([1, 2, 3], [3, 2, 1]))


def test_holm_is_monotone_and_bounded():
    adj = holm([0.001, 0.02, 0.5, 0.04])
    assert adj[0] == pytest.approx(0.004)
    assert adj[1] == pytest.approx(0.06)
    assert adj[3] == pytest.approx(0.08)
    assert adj[2] == pytest.approx(0.5)


def test_node_codes_round_trip():
    rng = np.random.default_rng(4)
    ids = np.unique(rng.integers(0, 5000, 700))
    assert np.array_equal(decode_nodes(encode_nodes(ids)), ids)
    assert encode_nodes([]) == [] and decode_nodes([]).size == 0
    assert tidy_params({"manning_n": 0.30000000000000004}) == {"manning_n": 0.3}


# ---------------------------------------------------- cross-validation


def _result(tp, fp, fn, shares=None):
    per = [
        {
            "failure_id": k,
            "tp": int(tp[k]),
            "fp": int(fp[k]),
            "fn": int(fn[k]),
            "shares_zone_with": (shares or {}).get(k, []),
        }
        for k in range(len(tp))
    ]
    t, f, n = int(np.sum(tp)), int(np.sum(fp)), int(np.sum(fn))
    return {"per_failure": per, "accuracy_index": 100.0 * t / (t + f + n)}


def _family(name, rows):
    fam = Family(name)
    for i, (tp, fp, fn) in enumerate(rows):
        fam.add({"i": i}, _result(tp, fp, fn))
    return fam


def test_units_and_folds():
    per = _result([1] * 5, [0] * 5, [0] * 5, shares={1: [2], 2: [1]})["per_failure"]
    units = failure_units(per)
    assert units == [[0], [1, 2], [3], [4]]
    folds = make_folds(units, 3, repeats=4, seed=1)
    for rep in folds:
        held = sorted(sum(rep, []))
        assert held == [0, 1, 2, 3, 4]
        assert any({1, 2} <= set(f) for f in rep)  # a unit is never split
    with pytest.raises(ValueError, match="at least 2"):
        make_folds([[0, 1]], 5)


def test_cross_validation_rewards_a_real_effect_and_not_an_overfit():
    n = 20
    rng = np.random.default_rng(5)
    obs = rng.integers(40, 80, n)
    # baseline: every failure misses 30 % of its cells
    base = _family("baseline", [(0.7 * obs, 0.1 * obs, 0.3 * obs)])
    # a real effect: every failure gains, so held-out ones gain too
    real = _family(
        "real",
        [(0.7 * obs, 0.1 * obs, 0.3 * obs), (0.9 * obs, 0.1 * obs, 0.1 * obs)],
    )
    # noise: many parameter sets that differ from the baseline by chance only,
    # failure by failure; the best on the training failures is no better on
    # the held-out ones
    rows = [(0.7 * obs, 0.1 * obs, 0.3 * obs)]
    for _ in range(30):
        tp = np.clip(0.7 * obs + rng.normal(0, 4, n), 0, obs)
        rows.append((tp, 0.1 * obs, obs - tp))
    over = _family("over", rows)
    ids = list(range(n))
    folds = make_folds([[k] for k in ids], 5, repeats=10, seed=0)
    good = cross_validate(real, base, ids, folds)
    bad = cross_validate(over, base, ids, folds)
    assert good["significant"] and good["cv_gain"] > 10
    assert good["positive_folds"] == 1.0
    assert not bad["significant"] and abs(bad["cv_gain"]) < 2.0
    same = cross_validate(base, base, ids, folds)
    assert same["cv_gain"] == 0.0 and not same["significant"]


# ---------------------------------------------------------------- candidates


def _error_map(n=400):
    from landlab_dipm.diagnostics.signals import ErrorMap

    classes = np.tile(np.array([1, 2, 3, 0], dtype=np.uint8), n // 4)
    return ErrorMap(
        classes=classes,
        sources=np.zeros(n, bool),
        label=np.where(classes > 0, 0, -1),
        per_failure=[],
        shape=(20, n // 20),
        failure_ids=np.full(n, -1),
        elevation=np.zeros(n),
        dx=10.0,
    )


def test_bed_entrainment_only_on_lengths_or_covariates_without_units():
    from landlab_dipm.diagnostics.candidates import propose_candidates

    emap = _error_map()
    rng = np.random.default_rng(0)
    values = {name: rng.uniform(0.0, 3.0, 400) for name in ("depth", "index", "bare")}
    kinds = dict.fromkeys(values, "continuous")
    units = {"depth": "m", "index": "1"}
    cands = propose_candidates(emap, values, kinds, units=units)
    entrain = sorted(c.covariate for c in cands if c.effect == "bed_entrainment")
    wet = sorted(c.covariate for c in cands if c.effect == "water_uptake")
    assert entrain == ["bare", "depth"]
    assert wet == ["bare", "depth", "index"]
    # a negative covariate is no depth, whatever its units
    values["depth"][0] = -1.0
    cands = propose_candidates(emap, values, kinds, units=units)
    assert "depth" not in [c.covariate for c in cands if c.effect == "bed_entrainment"]


def test_a_factor_for_every_class_starts_from_the_errors():
    # error cells cycle TP, FP, FN, outside (codes 1, 2, 3, 0); land cover
    # is class 1 under every FP (paths there run too far: rougher), class 3
    # under every FN (too short: smoother), classes 2 and 5 under the TP
    from landlab_dipm.diagnostics.candidates import VariantGrid, propose_candidates
    from landlab_dipm.effects import LandcoverRoughness

    emap = _error_map()
    code = emap.classes
    cover = np.where(code == 2, 1.0, np.where(code == 3, 3.0, 2.0))
    cover[(code == 1) & (np.arange(code.size) % 8 == 0)] = 5.0
    cands = propose_candidates(emap, {"lc": cover}, {"lc": "categorical"})
    (per_class,) = [c for c in cands if isinstance(c.variants, VariantGrid)]
    assert per_class.effect == "landcover_roughness" and per_class.levels == (1.0,)
    assert per_class.screen == 0  # its one strength level is where it screens
    levels = LandcoverRoughness.class_levels
    start = per_class.settings(0)["factor_by_class"]
    assert start == {1: levels[4], 2: 1.0, 3: levels[2], 5: 1.0}
    assert per_class.axes == 4 and per_class.variants.shape == (7,) * 4
    # the single-class forms stay: rougher on 1, smoother on 3
    single = {c.label for c in cands if not isinstance(c.variants, VariantGrid)}
    assert {"landcover_roughness x lc class 1 rougher",
            "landcover_roughness x lc class 3 smoother"} <= single  # fmt: skip
    # with two classes, no per-class candidate
    two = np.where(code == 2, 1.0, 2.0)
    cands = propose_candidates(emap, {"lc": two}, {"lc": "categorical"})
    assert not [c for c in cands if isinstance(c.variants, VariantGrid)]


def test_two_covariates_in_one_candidate_where_the_signals_point():
    # the continuous and the categorical covariate whose signals come first
    # of their kind make one water_uptake candidate held per class
    from landlab_dipm.diagnostics.candidates import VariantGrid, propose_candidates
    from landlab_dipm.effects import WaterUptake

    emap = _error_map()
    code = emap.classes
    rng = np.random.default_rng(1)
    wet = np.where(code == 3, 0.9, 0.3) + rng.uniform(0.0, 0.05, code.size)
    decoy = rng.uniform(0.0, 1.0, code.size)
    cover = np.where(code == 2, 1.0, np.where(code == 3, 3.0, 2.0))
    values = {"decoy": decoy, "wet": wet, "lc": cover}
    kinds = {"decoy": "continuous", "wet": "continuous", "lc": "categorical"}
    signals = [{"covariate": k, "statistic": "smd"} for k in ("wet", "lc", "decoy")]
    cands = propose_candidates(emap, values, kinds, signals)
    pairs = [c for c in cands if len(c.covariates) == 2]
    assert [c.covariates for c in pairs] == [("wet", "lc")]
    (pair,) = pairs
    assert isinstance(pair.variants, VariantGrid) and pair.axes == 4
    assert pair.levels == WaterUptake.levels
    start = pair.settings(pair.screen)
    # held where the paths run too far (class 1, under the FP), 1 elsewhere
    assert start["share_by_class"] == {1: 0.33, 2: 1.0, 3: 1.0}
    assert start["hold_covariate"] == "lc" and start["threshold"] > 0.3
    assert pair.label.startswith("water_uptake x wet >= ")
    assert pair.label.endswith(" held by lc (1 x0.33, 2 x1, 3 x1)")
    effect = WaterUptake(**start)
    assert effect.requires == ("covariate__wet", "covariate__lc")
    # the decoy first among the signals: the pair is on the decoy instead
    signals.insert(0, {"covariate": "decoy", "statistic": "smd"})
    cands = propose_candidates(emap, values, kinds, signals)
    assert [c.covariates for c in cands if len(c.covariates) == 2] == [("decoy", "lc")]
    # no categorical covariate: no pair
    del values["lc"]
    cands = propose_candidates(emap, values, kinds, signals)
    assert not [c for c in cands if len(c.covariates) == 2]
