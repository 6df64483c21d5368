"""The discovery loop end to end on small synthetic areas with a hidden effect.

For each case the area is made with :func:`landlab_dipm.synthetic.make_area`
(``areas.py``), diagnosed with the quick budgets of ``conftest.QUICK``
(reading nothing of ``truth.json``), and the verdict's effect added with
:func:`~landlab_dipm.diagnostics.compare`. The tests read ``truth.json`` to
judge the result:

- the true effect is ranked first among the candidates, on the right
  covariate, with a gain on held-out failures (the issue's criterion);
- it is significant, so the diagnosis names it as the verdict (stricter);
- adding it recovers at least half of the gap between the calibrated
  baseline and the truth model's own score against the observed map;
- a control area (nothing hidden) comes out "nothing found";
- the decoy covariate (``geology_index``) is never the verdict;
- an area whose hidden effect is none of the built-ins yields a strong
  signal naming its covariate, and adding the user's own class makes the
  error fall (by half the gap): dense stands of trees that raise ``i_cr``
  (``areas.StandResistance`` on ``stem_density``) and a road that stops
  the flows (``areas.CheckDam``), both known failures (no strong signal;
  ``USERS_KNOWN_FAILING``).

The areas are 120 x 120 cells of 10 m with 20 failures. Every case costs 80
to 140 runs of 2 to 10 s (4 to 12 minutes on one core with its comparison):
not the seconds each a unit test takes. The default suite runs two
(``wet_b``, where the whole loop works, and the control, on two xdist
workers: one group per area), the rest are ``slow`` (set
``DIPM_SLOW_TESTS=1``).
"""

import json

import pytest

from landlab_dipm.synthetic import read_truth

DECOY = "geology_index"


def _group(name):
    """One xdist worker per area (``--dist loadgroup``): each area is made and
    diagnosed once, and two areas are diagnosed at once on two workers."""
    return pytest.mark.xdist_group(f"discovery_{name}")


#: Wet ground in a band along the river (about half the valley floor), not
#: the whole floor: on a small area, wet ground under every deposit acts as
#: a lower i_cr everywhere, which the baseline calibration absorbs.
WET_BAND = {"wet_reach_m": 50.0}

#: Cases with a built-in hidden effect: area spec, the effect and covariate
#: the diagnosis must find.
CASES = {
    "entrainment_a": (
        {"effects": ["bed_entrainment:E=0.03"], "seed": 8, "kind": "hills"},
        "bed_entrainment",
        "soil_depth",
    ),
    "entrainment_b": (
        {"effects": ["bed_entrainment:E=0.03"], "seed": 21, "kind": "hills"},
        "bed_entrainment",
        "soil_depth",
    ),
    "wet_a": (
        {
            "effects": [
                "water_uptake:covariate=wetness,threshold=0.6,rate=0.2,reduction=0.6"
            ],
            "seed": 8,
            "kind": "valley",
            "covariate_options": WET_BAND,
        },
        "water_uptake",
        "wetness",
    ),
    "wet_b": (
        {
            "effects": [
                "water_uptake:covariate=wetness,threshold=0.6,rate=0.2,reduction=0.6"
            ],
            # of seeds 21-25, the largest gap between the truth run and the
            # uncalibrated baseline (seed 21: 0.2 points once calibrated)
            "seed": 23,
            "kind": "valley",
            "covariate_options": WET_BAND,
        },
        "water_uptake",
        "wetness",
    ),
    "wet_c": (
        {
            "effects": [
                "water_uptake:covariate=wetness,threshold=0.6,rate=0.2,reduction=0.6"
            ],
            # the other terrain: a branching valley floor between hills, with
            # a river (the wet band along it)
            "seed": 8,
            "kind": "hills",
            "river": True,
            "covariate_options": WET_BAND,
        },
        "water_uptake",
        "wetness",
    ),
    "roughness_a": (
        {
            "effects": ["landcover_roughness:classes=2,factor=0.25"],
            "seed": 8,
            "kind": "hills",
        },
        "landcover_roughness",
        "landcover",
    ),
    "roughness_b": (
        {
            "effects": ["landcover_roughness:classes=2,factor=0.25"],
            "seed": 21,
            "kind": "hills",
        },
        "landcover_roughness",
        "landcover",
    ),
}
FAST = {"wet_b"}
#: 20 failures. With 30 (measured once, the same seeds) the verdicts moved
#: between cases rather than improving: entrainment_b and wet_b became
#: significant, entrainment_a (+1.8) and wet_a (bed_entrainment first) did
#: not stay so, and every run took 1.5 to 3 times as long.
SHAPE = {"shape": (120, 120), "n_failures": 20}


#: Known failures of the loop on these areas, measured with
#: DIPM_SLOW_TESTS=1, per test: ``{test: {case: reason}}``. Strict: a case
#: that starts passing fails the suite until it is taken off this list.
KNOWN_FAILING = {
    "ranked": {
        "wet_a": "bed_entrainment on soil_depth heads the candidates (+2.6 "
        "cross-validated, 96 % of folds gain, p 0.012: significant, a wrong "
        "verdict); water_uptake on wetness is not among the first three; soil "
        "depth and wetness go together on this terrain (Spearman 0.41 over the "
        "cells), and the gap is 2.3 points (truth 56.4 %, baseline 54.1 %)",
        "roughness_a": "bed_entrainment on soil_depth heads the candidates "
        "(+0.5 cross-validated, 60 % of folds, p 0.31); the land-cover "
        "candidates read class 1 (forest) from the errors, not the truth's "
        "class 2 (grass), and gain nothing held out (truth 67.0 %, baseline "
        "62.1 % at n 0.08, i_cr 6)",
    },
    "verdict": {
        "wet_a": "bed_entrainment on soil_depth is the significant verdict "
        "(see the ranked test)",
        "wet_c": "water_uptake on wetness ranks first (+0.6 cross-validated, "
        "threshold fitted at 0.58) but is not significant (52 % of folds, "
        "p 0.21): the calibrated baseline is 1.2 points from the truth",
        "roughness_a": "nothing significant (see the ranked test)",
    },
    "gap": {
        "wet_a": "the top candidate is bed_entrainment, not the true effect",
        "wet_c": "too easy: the calibrated baseline (63.8 %) is 1.2 points from "
        "the truth (65.0 %), under the 2 points the test needs",
        "roughness_a": "the top candidate is bed_entrainment, not the true effect",
    },
}


def _case(name, test):
    marks = [_group(name)] + ([] if name in FAST else [pytest.mark.slow])
    if name in KNOWN_FAILING[test]:
        reason = KNOWN_FAILING[test][name]
        marks.append(pytest.mark.xfail(reason=reason, strict=True))
    return pytest.param(name, marks=marks, id=name)


@pytest.fixture(scope="module")
def built(loop):
    def get(name):
        spec, _, _ = CASES[name]
        loop.area(name, **spec, **SHAPE)
        return loop.diagnosis(name)

    return get


def _top(diag):
    return [(c["label"], round(c["cv_gain"] or 0, 2)) for c in diag.candidates[:4]]


@pytest.mark.parametrize("name", [_case(n, "ranked") for n in CASES])
def test_true_effect_ranked_first_on_its_covariate(built, name):
    """The issue's criterion: the true effect on the right covariate heads
    the candidates, with a gain on held-out failures."""
    diag = built(name)
    _, effect, covariate = CASES[name]
    top = diag.candidates[0]
    assert (top["effect"], top["covariates"]) == (effect, [covariate]), _top(diag)
    assert top["cv_gain"] > 0, _top(diag)
    json.dumps(diag.as_dict(), allow_nan=False)


@pytest.mark.parametrize("name", [_case(n, "verdict") for n in CASES])
def test_the_verdict_names_it(built, name):
    """Stricter than ranking first: significant (cross-validated gain over 2
    points, 80 % of folds gaining, p < 0.05), so the diagnosis names it."""
    diag = built(name)
    _, effect, covariate = CASES[name]
    top = diag.candidates[0]
    assert top["significant"], _top(diag)
    assert diag.verdict["missing_effect"] == effect, diag.verdict
    assert diag.verdict["covariate"] == covariate, diag.verdict


@pytest.mark.parametrize("name", [_case(n, "gap") for n in CASES])
def test_adding_it_recovers_half_the_gap(built, loop, name):
    """The top candidate, when it is the true effect, added with the
    parameters the diagnosis fitted, and both models calibrated alike."""
    diag = built(name)
    _, effect, _ = CASES[name]
    top = diag.candidates[0]
    assert top["effect"] == effect, _top(diag)
    truth = read_truth(loop.areas[name])["accuracy_truth_vs_observed"]
    base = diag.as_dict()["baseline"]["accuracy_index"]
    gap = truth - base
    assert gap > 2.0, f"test area too easy: baseline {base:.1f} vs truth {truth:.1f}"
    comp = loop.comparison(name, [top["spec"]])
    d = comp.as_dict()
    # compare calibrates the baseline the same way: the same best
    assert d["baseline"]["accuracy_index"] == pytest.approx(base)
    assert d["extended"]["accuracy_index"] - base >= 0.5 * gap, (
        base,
        truth,
        d["extended"],
    )


def _control(loop):
    loop.area("control", effects=[], seed=8, kind="hills", **SHAPE)
    return loop.diagnosis("control")


@_group("control")
def test_control_area_nothing_found(loop):
    diag = _control(loop)
    assert diag.verdict["missing_effect"] is None
    assert diag.verdict["covariate"] is None, diag.verdict
    assert not any(c["significant"] for c in diag.candidates)


def _decoy_case(name):
    marks = [_group(name)]
    if name != "control" and name not in FAST:
        marks.append(pytest.mark.slow)
    return pytest.param(name, marks=marks, id=name)


@pytest.mark.parametrize("name", [_decoy_case(n) for n in [*CASES, "control"]])
def test_decoy_is_never_the_verdict(built, loop, name):
    diag = _control(loop) if name == "control" else built(name)
    assert diag.verdict["covariate"] != DECOY
    top = diag.candidates[0] if diag.candidates else None
    assert not (top and top["significant"] and DECOY in top["covariates"]), top


#: Areas whose hidden effect is a user's own class (``areas.CUSTOM``): the
#: covariate the diagnosis must name, the user's class (at its own default
#: parameters) and the verdicts that count (a built-in may stand in for it).
USERS_CASES = {
    "stand": ("stem_density", "StandResistance", (None,)),
    "obstacle": ("road", "CheckDam", (None, "landcover_roughness", "water_uptake")),
}


#: Known failures of the users' cases (strict), measured with DIPM_SLOW_TESTS=1.
USERS_KNOWN_FAILING = {
    "obstacle": "no strong road signal and no built-in helps on held-out "
    "failures: 'nothing found' (baseline 58.0 % at n 0.12, i_cr 6; truth "
    "64.8 %); the user's CheckDam, added, would give 61.7 % (56 % of the gap)",
    "stand": "stem_density heads the signals (Spearman +0.68 between the path "
    "share over dense stands and the runout error) but is not strong against "
    "the null maps; landcover_roughness on class 1 (forest) smoother is the "
    "significant verdict (+2.6, 90 % of folds, p 0.016): a built-in stands "
    "in; the user's StandResistance, added, gives 55.1 -> 59.5 % (72 % of the "
    "gap to the truth's 61.3 %)",
}


def _users_case(name):
    marks = [_group(name), pytest.mark.slow]
    if name in USERS_KNOWN_FAILING:
        marks.append(pytest.mark.xfail(reason=USERS_KNOWN_FAILING[name], strict=True))
    return pytest.param(name, marks=marks, id=name)


@pytest.mark.parametrize("name", [_users_case(n) for n in USERS_CASES])
def test_an_effect_no_builtin_has_is_named_by_its_covariate(loop, name):
    """The diagnosis names the covariate by a strong signal, and the user's
    class, written from it and added at its own parameters, closes at least
    half the gap."""
    import areas

    covariate, class_name, verdicts = USERS_CASES[name]
    loop.area(name, custom=name, seed=8, **SHAPE)
    diag = loop.diagnosis(name)
    strong = [s for s in diag.signals if s["strong"]]
    assert any(s["covariate"] == covariate for s in strong), [
        (s["covariate"], s["statistic"], round(s["effect_size"], 2))
        for s in diag.signals[:6]
    ]
    assert diag.verdict["covariate"] == covariate, diag.verdict
    assert diag.verdict["missing_effect"] in verdicts, diag.verdict
    # the user writes the effect and adds it: the error falls
    user = getattr(areas, class_name)()
    # the user guessed: the truth's values are not known
    assert user.params != {**user.params, **areas.CUSTOM[name][2]}
    comp = loop.comparison(name, [user])
    d = comp.as_dict()
    truth = read_truth(loop.areas[name])["accuracy_truth_vs_observed"]
    base = d["baseline"]["accuracy_index"]
    extended = d["extended"]["accuracy_index"]
    assert extended - base >= 0.5 * (truth - base), (base, extended, truth)
    assert d["extended"]["effects"][0].startswith(f"areas:{class_name}")


@_group(min(FAST))
def test_reports_and_command_lines(built, loop, tmp_path):
    """diagnosis.json / comparison.json keys, the figures, and the two CLIs
    (their runs all come from the cache of the diagnosis above)."""
    import subprocess
    import sys
    from pathlib import Path

    from landlab_dipm.diagnostics import write_comparison, write_diagnosis

    name = sorted(FAST)[0]
    diag = built(name)
    out = write_diagnosis(tmp_path / "diagnosis", diag)
    data = json.loads((out / "diagnosis.json").read_text())
    assert {"baseline", "candidates", "covariate_signals", "verdict", "runs"} <= set(
        data
    )
    assert set(data["baseline"]) >= {"parameters", "accuracy_index"}
    for c in data["candidates"]:
        assert {"effect", "covariates", "parameters", "cv_gain", "significant"} <= set(
            c
        )
    for s in data["covariate_signals"]:
        assert {"covariate", "kind", "statistic", "effect_size", "direction"} <= set(s)
        assert "p_value" in s
    assert set(data["verdict"]) >= {"missing_effect", "covariate"}
    for png in ("error_map", "signals", "candidates"):
        assert (out / f"{png}.png").stat().st_size > 1000
    assert "Verdict" in (out / "diagnosis.md").read_text()

    # the report plumbing, whatever the verdict: the top candidate's spec
    spec = diag.candidates[0]["spec"]
    comp = loop.comparison(name, [spec])
    out = write_comparison(tmp_path / "comparison", comp)
    cdata = json.loads((out / "comparison.json").read_text())
    assert set(cdata["baseline"]) >= {"parameters", "accuracy_index"}
    assert set(cdata["extended"]) >= {"effects", "parameters", "accuracy_index"}
    for png in ("ladder", "error_maps", "per_failure"):
        assert (out / f"{png}.png").stat().st_size > 1000

    root = Path(__file__).resolve().parents[2]
    cache = loop.root / "cache" / name
    area = str(loop.areas[name])
    run = subprocess.run(
        [
            sys.executable,
            str(root / "pipelines" / "diagnose_area.py"),
            area,
            "--serial",
            "--cache",
            str(cache),
            "--out",
            str(tmp_path / "cli_d"),
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert run.returncode == 0, run.stderr
    cli = json.loads((tmp_path / "cli_d" / "diagnosis.json").read_text())
    # the CLI's default budgets are larger: it reuses the cached runs, adds some
    assert cli["runs_from_cache"] >= len(diag.baseline.points)
    assert "verdict:" in run.stdout
    run = subprocess.run(
        [
            sys.executable,
            str(root / "pipelines" / "compare_area.py"),
            area,
            "--serial",
            "--cache",
            str(cache),
            "--out",
            str(tmp_path / "cli_c"),
            "--effect",
            spec,
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert run.returncode == 0, run.stderr
    assert (tmp_path / "cli_c" / "comparison.json").is_file()
    bad = subprocess.run(
        [
            sys.executable,
            str(root / "pipelines" / "compare_area.py"),
            area,
            "--serial",
            "--effect",
            "snow",
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert bad.returncode == 2 and "unknown effect" in bad.stderr
