"""area.toml parsing and validation, path safety, finding areas by name."""

import textwrap

import pytest
from io_helpers import AREA_TOML

from landlab_dipm.io.config import load_config, resolve_area
from landlab_dipm.io.errors import AreaError

MINIMAL = """\
name = "mini"
[inputs]
dem = "dem.tif"
failures = "failures.gpkg"
"""


def folder_with(tmp_path, toml, files=("dem.tif", "failures.gpkg")):
    for name in files:
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(b"")
    (tmp_path / "area.toml").write_text(textwrap.dedent(toml))
    return tmp_path


def error_of(tmp_path, toml, **kw):
    with pytest.raises(AreaError) as info:
        load_config(folder_with(tmp_path, toml), **kw)
    return str(info.value)


def test_full_config(make_area):
    folder = make_area()
    cfg = load_config(folder)
    assert cfg.name == "tiny" and cfg.description == "a tiny test area"
    assert cfg.root == folder.resolve()
    assert cfg.dem == folder.resolve() / "dem.tif"
    assert cfg.observed == folder.resolve() / "observed.gpkg"
    assert set(cfg.covariates) == {"landcover", "soil"}
    lc = cfg.covariates["landcover"]
    assert lc.kind == "categorical" and lc.classes == {1: "forest", 2: "grass"}
    assert cfg.covariates["soil"].kind == "continuous"
    assert cfg.covariates["soil"].classes == {}
    assert cfg.depth_attribute == "depth_m" and cfg.default_depth_m == 1.5
    assert cfg.extra == {"dipm": {"manning_n": 0.1}}
    assert cfg.relative(lc.path) == "covariates/landcover.tif"


def test_minimal_config_defaults(tmp_path):
    cfg = load_config(folder_with(tmp_path, MINIMAL))
    assert cfg.observed is None and cfg.covariates == {}
    assert cfg.depth_attribute is None
    assert cfg.default_depth_m == 2.0
    assert cfg.description == "" and cfg.extra == {"dipm": {}}


def test_config_is_frozen(tmp_path):
    cfg = load_config(folder_with(tmp_path, MINIMAL))
    with pytest.raises(AttributeError):
        cfg.name = "other"


@pytest.mark.parametrize(
    "toml, key",
    [
        (MINIMAL.replace('dem = "dem.tif"', 'demm = "dem.tif"'), "inputs.demm"),
        ('colour = "red"\n' + MINIMAL, "colour"),
        (MINIMAL + "[failures]\ndepth = 1\n", "failures.depth"),
        (MINIMAL + "[output]\nx = 1\n", "output"),
    ],
)
def test_unknown_key(tmp_path, toml, key):
    assert error_of(tmp_path, toml) == f"area.toml: unknown key '{key}'"


def test_unknown_covariate_key(tmp_path):
    toml = (
        MINIMAL + 'covariates = { soil = "soil.tif" }\n[covariates.soil]\nkindd = 1\n'
    )
    folder_with(tmp_path, MINIMAL, files=("dem.tif", "failures.gpkg", "soil.tif"))
    assert error_of(tmp_path, toml) == "area.toml: unknown key 'covariates.soil.kindd'"


def test_wrong_type_depth(tmp_path):
    toml = MINIMAL + '[failures]\ndefault_depth_m = "2"\n'
    assert error_of(tmp_path, toml) == (
        "area.toml: 'failures.default_depth_m' must be a number, got str"
    )


def test_bool_is_not_a_number(tmp_path):
    toml = MINIMAL + "[failures]\ndefault_depth_m = true\n"
    assert "must be a number, got bool" in error_of(tmp_path, toml)


@pytest.mark.parametrize("depth", ["0", "-1.0", "nan", "inf"])
def test_depth_must_be_positive(tmp_path, depth):
    toml = MINIMAL + f"[failures]\ndefault_depth_m = {depth}\n"
    assert "'failures.default_depth_m' must be > 0" in error_of(tmp_path, toml)


def test_wrong_type_inputs_table(tmp_path):
    toml = 'name = "x"\ninputs = "dem.tif"\n'
    assert error_of(tmp_path, toml) == ("area.toml: 'inputs' must be a table, got str")


@pytest.mark.parametrize("missing", ["name", "dem"])
def test_missing_required_key(tmp_path, missing):
    toml = "\n".join(
        line for line in MINIMAL.splitlines() if not line.startswith(missing)
    )
    key = "name" if missing == "name" else "inputs.dem"
    assert error_of(tmp_path, toml) == f"area.toml: missing required key '{key}'"


def test_invalid_toml(tmp_path):
    message = error_of(tmp_path, 'name = "x\n')
    assert message.startswith("area.toml: invalid TOML:")
    assert "\n" not in message


def test_missing_area_toml(tmp_path):
    with pytest.raises(AreaError, match=r"area\.toml: not found"):
        load_config(tmp_path)


def test_missing_referenced_file(tmp_path):
    folder_with(tmp_path, MINIMAL, files=("dem.tif",))
    with pytest.raises(AreaError) as info:
        load_config(tmp_path)
    assert str(info.value) == (
        "failures.gpkg: not found (named by 'inputs.failures' in area.toml)"
    )


@pytest.mark.parametrize("path", ["../../etc/passwd", "/etc/passwd", "sub/../../x"])
def test_path_outside_folder_refused(tmp_path, path):
    area = tmp_path / "area"
    area.mkdir()
    toml = MINIMAL.replace('"dem.tif"', f'"{path}"')
    message = error_of(area, toml)
    assert message.startswith(f"area.toml: 'inputs.dem' = '{path}' points outside")
    assert "allow_outside=True" in message


def test_path_outside_allowed_on_request(tmp_path):
    area = tmp_path / "area"
    area.mkdir()
    (tmp_path / "shared_dem.tif").write_bytes(b"")
    toml = MINIMAL.replace('"dem.tif"', '"../shared_dem.tif"')
    cfg = load_config(folder_with(area, toml), allow_outside=True)
    assert cfg.dem == (tmp_path / "shared_dem.tif").resolve()
    assert cfg.relative(cfg.dem) == str(cfg.dem)


def test_covariate_table_without_path(tmp_path):
    toml = MINIMAL + '[covariates.soil]\nkind = "continuous"\n'
    assert error_of(tmp_path, toml).startswith(
        "area.toml: [covariates.soil] has no path in 'inputs.covariates'"
    )


def test_covariate_kind_checked(tmp_path):
    folder_with(tmp_path, MINIMAL, files=("dem.tif", "failures.gpkg", "s.tif"))
    toml = MINIMAL + 'covariates = { s = "s.tif" }\n[covariates.s]\nkind = "nominal"\n'
    assert "'covariates.s.kind' must be 'continuous' or 'categorical'" in error_of(
        tmp_path, toml
    )


def test_covariate_class_keys_are_integers(tmp_path):
    folder_with(tmp_path, MINIMAL, files=("dem.tif", "failures.gpkg", "s.tif"))
    toml = MINIMAL + (
        'covariates = { s = "s.tif" }\n[covariates.s]\nkind = "categorical"\n'
        'classes = { a = "forest" }\n'
    )
    assert "'covariates.s.classes' keys must be integers, got 'a'" in error_of(
        tmp_path, toml
    )


def test_covariate_units(tmp_path):
    folder_with(tmp_path, MINIMAL, files=("dem.tif", "failures.gpkg", "s.tif"))
    base = MINIMAL + 'covariates = { s = "s.tif" }\n[covariates.s]\n'
    cfg = load_config(folder_with(tmp_path, base + 'units = "m"\n'))
    assert cfg.covariates["s"].units == "m"
    assert load_config(folder_with(tmp_path, MINIMAL)).covariates == {}
    assert "'covariates.s.units' must be a string, got" in error_of(
        tmp_path, base + "units = 1\n"
    )
    assert "'covariates.s.units' given but 'covariates.s.kind' is categorical" in (
        error_of(tmp_path, base + 'kind = "categorical"\nunits = "m"\n')
    )


def test_shipped_format_example_parses(make_area):
    # The example of docs/area_format.md, as the fixture writes it.
    assert "[covariates.landcover]" in AREA_TOML
    assert load_config(make_area()).covariates["landcover"].kind == "categorical"


def test_resolve_area_path_and_name(tmp_path):
    samples = tmp_path / "samples"
    for name in ("beta", "alpha"):
        (samples / name).mkdir(parents=True)
        (samples / name / "area.toml").write_text("")
    (samples / "not_an_area").mkdir()
    assert resolve_area(samples / "beta", samples) == (samples / "beta").resolve()
    assert resolve_area("alpha", samples) == (samples / "alpha").resolve()
    toml = samples / "beta" / "area.toml"
    assert resolve_area(toml, samples) == (samples / "beta").resolve()
    with pytest.raises(AreaError) as info:
        resolve_area("gamma", samples)
    assert str(info.value) == (
        "gamma: is neither a folder nor the name of a shipped area "
        "(shipped: alpha, beta)"
    )
