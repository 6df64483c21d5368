"""Every consumer of a model parameter agrees with the registry.

:mod:`landlab_dipm.parameters` declares each parameter once; the component's
defaults and checks, the workflow's defaults, the sweeps' validation, the CLI
flags and the area.toml ``[dipm]`` keys must follow it.
"""

import argparse
import inspect
import math
import textwrap
import warnings

import numpy as np
import pytest
from landlab import RasterModelGrid

from landlab_dipm import parameters as reg
from landlab_dipm.cli import diagnose as diagnose_cli
from landlab_dipm.cli import run_area as run_cli
from landlab_dipm.cli import sweep as sweep_cli
from landlab_dipm.component import DepthIntegratedParticleMethod
from landlab_dipm.io.config import load_config
from landlab_dipm.study import ParameterGrid
from landlab_dipm.workflow import MODEL_PARAMETERS, model_parameters

ALL = {**reg.MODEL, **reg.SOLVER}


def _grid():
    g = RasterModelGrid((5, 5), xy_spacing=10.0)
    g.add_zeros("topographic__elevation", at="node")
    return g


def _inside(p):
    """A value inside the bounds."""
    if p.default is not None:
        return p.default
    return 1.0


def _outside(p):
    """Values just outside each bound (the bound itself when it is open)."""
    out = []
    if p.low is not None:
        out.append(p.low if p.low_open else p.low - 1e-9)
    if p.high is not None:
        out.append(p.high if p.high_open else p.high + 1e-9)
    return out


def test_registry_is_complete():
    for name, p in ALL.items():
        assert p.name == name
        assert p.units and p.symbol and p.doc
        assert p.low is not None
        if p.default is not None:
            assert p.check(p.default) == p.default


def test_component_defaults_are_the_registry():
    sig = inspect.signature(DepthIntegratedParticleMethod.__init__).parameters
    for name, p in ALL.items():
        assert name in sig, name
        assert sig[name].default == p.default, name
    dipm = DepthIntegratedParticleMethod(_grid())
    for name, value in dipm.parameters.items():
        if name in reg.MODEL and reg.MODEL[name].default is not None:
            assert value == reg.MODEL[name].default, name
    assert set(reg.MODEL) <= set(dipm.parameters)


@pytest.mark.parametrize("name", sorted(ALL))
def test_component_checks_are_the_registry(name):
    p = ALL[name]
    DepthIntegratedParticleMethod(_grid(), **{name: _inside(p)})
    for bad in [*_outside(p), math.nan, math.inf]:
        with pytest.raises(ValueError, match=name):
            DepthIntegratedParticleMethod(_grid(), **{name: bad})
    with pytest.raises(TypeError, match=name):
        DepthIntegratedParticleMethod(_grid(), **{name: "x"})


def test_workflow_defaults_are_the_registry():
    assert list(MODEL_PARAMETERS) == list(reg.MODEL)
    assert MODEL_PARAMETERS == {n: p.default for n, p in reg.MODEL.items()}
    assert model_parameters() == MODEL_PARAMETERS
    for name in ("spacing", "max_time"):
        for bad in _outside(reg.MODEL[name]):
            with pytest.raises(ValueError, match=name):
                model_parameters(**{name: bad})


@pytest.mark.parametrize("name", sorted(reg.MODEL))
def test_sweep_validation_is_the_registry(name):
    p = reg.MODEL[name]
    grid = ParameterGrid.from_ranges({name: [_inside(p)]})
    assert grid.names == (name,)
    for bad in _outside(p):
        with pytest.raises(ValueError, match=f"{name} must be"):
            ParameterGrid.from_ranges({name: [bad]})


def _options(parser):
    """``{dest: (visible flags, hidden flags)}`` of a parser."""
    out = {}
    for action in parser._actions:
        hidden = action.help == argparse.SUPPRESS
        shown, secret = out.setdefault(action.dest, ([], []))
        (secret if hidden else shown).extend(action.option_strings)
    return out


def _parser(module, names, **kw):
    from landlab_dipm.cli.common import add_parameter_options

    ap = argparse.ArgumentParser()
    add_parameter_options(ap, names, **kw)
    return ap


@pytest.mark.parametrize(
    "module, names",
    [
        (run_cli, run_cli.RUN_PARAMETERS),
        (sweep_cli, sweep_cli.SWEPT_PARAMETERS),
        (diagnose_cli, diagnose_cli.FIXED_PARAMETERS),
    ],
)
def test_cli_flags_are_the_registry(module, names, capsys):
    # the command's own parser, built as it builds it
    with pytest.raises(SystemExit):
        module.main(["--help"])
    text = capsys.readouterr().out
    for name in names:
        p = reg.MODEL[name]
        assert name in reg.MODEL
        assert reg.flag(name) in text
        for alias in p.aliases:
            assert f"{alias} " not in text.replace(reg.flag(name), "")
    ap = _parser(module, names)
    opts = _options(ap)
    for name in names:
        shown, hidden = opts[name]
        assert shown == [reg.flag(name)]
        assert hidden == list(reg.MODEL[name].aliases)
        for spelling in (reg.flag(name), *reg.MODEL[name].aliases):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", DeprecationWarning)
                args = ap.parse_args([spelling, "1"])
            assert getattr(args, name) == 1.0


def test_old_spelling_still_works_and_warns():
    ap = _parser(run_cli, ["critical_angle_deg"])
    with pytest.warns(DeprecationWarning, match="--critical-angle-deg"):
        args = ap.parse_args(["--critical-angle", "7"])
    assert args.critical_angle_deg == 7.0
    args = sweep_cli.parse_args(["tomisato", "--critical-angle", "4,8"])
    assert args.critical_angle_deg == "4,8"


def test_area_toml_dipm_keys_are_the_registry(tmp_path):
    for name in ("dem.tif", "failures.gpkg"):
        (tmp_path / name).write_bytes(b"")
    table = "\n".join(
        f"{n} = {_inside(p)!r}" for n, p in reg.MODEL.items() if p.default is not None
    )
    (tmp_path / "area.toml").write_text(
        textwrap.dedent(
            """\
            name = "mini"
            [inputs]
            dem = "dem.tif"
            failures = "failures.gpkg"
            [dipm]
            """
        )
        + table
        + "\n"
    )
    config = load_config(tmp_path)
    assert set(config.extra["dipm"]) == {
        n for n, p in reg.MODEL.items() if p.default is not None
    }

    class Area:
        pass

    area = Area()
    area.config = config
    area.geo = type("G", (), {"dx": 10.0})()
    assert model_parameters(area)["spacing"] == 5.0
    config.extra["dipm"]["snow"] = 1.0
    with pytest.raises(ValueError, match=r"area.toml \[dipm\].*snow"):
        model_parameters(area)


def test_solver_settings_have_no_flag():
    assert not set(reg.SOLVER) & set(reg.MODEL)
    assert np.isclose(reg.SOLVER["gravity"].default, 9.80665)
