"""Every kind of bad input gives a clear one-line message and loses nothing.

Refused input (layers cli, io, output) exits 2 and writes nothing; input
that runs but changes the answer (layer warning) exits 0 and says so in one
line. No case changes or removes a file that was there before.
"""

import hashlib

import pytest
from catalogue_cases import CASES, load_cli

_IDS = [c[0] for c in CASES]


def test_catalogue_is_large_enough():
    assert len(CASES) >= 55
    assert len(set(_IDS)) == len(_IDS)


def _files(root):
    return {
        p.relative_to(root): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in root.rglob("*")
        if p.is_file()
    }


def cli_args(made, tmp_path):
    """The case's arguments, with ``--out`` in tmp_path unless it names one."""
    if "--out" in made:
        return [*made, "--quiet"]
    return [*made, "--out", str(tmp_path / "out"), "--quiet"]


@pytest.mark.parametrize("case", CASES, ids=_IDS)
def test_bad_input(case, tmp_path, capsys):
    name, layer, make, fragment = case
    made = make(tmp_path)
    if layer == "component":
        with pytest.raises((ValueError, TypeError)) as err:
            made()
        message = str(err.value)
        assert "\n" not in message and fragment in message
        return
    before = _files(tmp_path)
    code = load_cli().main(cli_args(made, tmp_path))
    err = capsys.readouterr().err.strip().splitlines()
    after = _files(tmp_path)
    assert {k: v for k, v in after.items() if k in before} == before  # nothing lost
    if layer == "warning":
        assert code == 0
        assert all(line.startswith("run_area.py: warning: ") for line in err), err
        assert any(fragment in line for line in err), err
        return
    assert code == 2
    assert len(err) == 1, err
    assert fragment in err[0]
    assert err[0].startswith("run_area.py: error: ")
    assert not (tmp_path / "out").exists()
    assert after == before
    assert not [p for p in tmp_path.rglob(".*.tmp*")]
