"""The one loader of a user's effect class: by module, by file, from the folder."""

import sys
import textwrap

import pytest

from landlab_dipm.effects import Effect, effect_to_spec, load_effect_class, make_effect

SOURCE = textwrap.dedent(
    """
    from landlab_dipm.effects import Effect

    class Hail(Effect):
        name = "hail"
        param_bounds = {"k": (0, 10)}

        @classmethod
        def default_params(cls):
            return {"k": 1}

    class NotAnEffect:
        pass
    """
)


@pytest.fixture
def effect_file(tmp_path, monkeypatch):
    """``tmp_path/hail_fx.py`` holding ``Hail``; sys.path and sys.modules restored."""
    path = tmp_path / "hail_fx.py"
    path.write_text(SOURCE)
    monkeypatch.delitem(sys.modules, "hail_fx", raising=False)
    monkeypatch.setattr(sys, "path", list(sys.path))
    yield path
    sys.modules.pop("hail_fx", None)


def _check(effect, k):
    assert isinstance(effect, Effect) and type(effect).__name__ == "Hail"
    assert effect.params == {"k": k}


def test_by_file_path(effect_file):
    before = list(sys.path)
    effect = make_effect(f"{effect_file}:Hail:k=3")
    _check(effect, 3)
    assert sys.path == before
    assert load_effect_class(str(effect_file), "Hail") is type(effect)
    # the spec a report writes names the module, found again in this process
    assert effect_to_spec(effect) == "hail_fx:Hail:k=3"
    _check(make_effect(effect_to_spec(effect)), 3)


def test_by_module_name_from_the_current_folder(effect_file, monkeypatch):
    monkeypatch.chdir(effect_file.parent)
    sys.path[:] = [p for p in sys.path if p not in ("", str(effect_file.parent))]
    before = list(sys.path)
    _check(make_effect("hail_fx:Hail:k=2"), 2)
    assert sys.path == before


def test_by_module_name_on_the_path(effect_file, monkeypatch):
    monkeypatch.syspath_prepend(str(effect_file.parent))
    cls = load_effect_class("hail_fx", "Hail")
    assert cls.__module__ == "hail_fx" and issubclass(cls, Effect)


def test_errors_name_the_spec(effect_file, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path / "..")
    with pytest.raises(ValueError, match="'no_such_fx_mod:Hail'.*cannot import"):
        make_effect("no_such_fx_mod:Hail")
    missing = tmp_path / "missing.py"
    with pytest.raises(ValueError, match="no file"):
        make_effect(f"{missing}:Hail")
    with pytest.raises(ValueError, match=r"hail_fx\.py:Rain'.*has no 'Rain'"):
        make_effect(f"{effect_file}:Rain")
    with pytest.raises(ValueError, match="not an Effect subclass"):
        make_effect(f"{effect_file}:NotAnEffect")
    with pytest.raises(ValueError, match="outside"):
        make_effect(f"{effect_file}:Hail:k=20")
