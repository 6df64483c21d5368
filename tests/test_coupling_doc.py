"""docs/coupling.md: DIPM between a factor-of-safety rule and Landlab components.

Runs the Python block of the document itself (so the document cannot go
stale) and checks what it claims: volume kept by every runout, bedrock
untouched, scars and deposits where they should be, fields shared in place.
"""

import contextlib
import io
import re
from pathlib import Path

import numpy as np
import pytest

DOC = Path(__file__).resolve().parents[1] / "docs" / "coupling.md"
# one worker runs the document once (pytest -n 2 --dist loadgroup)
pytestmark = pytest.mark.xdist_group("coupling")


def _blocks(kind):
    """The fenced blocks of the document whose fence names ``kind``."""
    blocks, current, name = [], None, None
    for line in DOC.read_text().splitlines(keepends=True):
        if line.startswith("```"):
            if current is None:
                current, name = [], line[3:].strip()
            else:
                if name == kind:
                    blocks.append("".join(current))
                current = None
        elif current is not None:
            current.append(line)
    return blocks


@pytest.fixture(scope="module")
def run():
    (code,) = _blocks("python")
    namespace = {}
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, str(DOC), "exec"), namespace)
    return namespace, out.getvalue()


def test_several_storms_fail_slopes_and_print_what_the_doc_says(run):
    ns, printed = run
    history = ns["history"]
    assert len(history) == 4
    failed = [int(h["failing"].sum()) for h in history]
    assert failed[0] == 0 and sum(f > 0 for f in failed) >= 2, failed
    expected = _blocks("")[0].splitlines()
    lines = printed.splitlines()
    assert len(lines) == len(expected) == 4
    # storms 0 and 1 depend only on the rule and the landlab components
    # (nothing failed before storm 1): they must match the document exactly
    assert lines[:2] == expected[:2]
    for line in lines:
        assert re.fullmatch(r"storm \d: \d+ nodes fail, \d+ m3 released", line)


def test_every_runout_keeps_the_volume(run):
    ns, _ = run
    cell = ns["grid"].dx ** 2
    for h in ns["history"]:
        change = (h["z_after"].sum() - h["z_before"].sum()) * cell
        released = (h["failing"] * h["soil_before"]).sum() * cell
        assert change == pytest.approx(
            -h["outflow_m3"], abs=1e-9 * max(float(released), 1.0)
        )


def test_scars_lose_soil_and_the_floor_gains_it(run):
    ns, _ = run
    grid = ns["grid"]
    floor = np.abs(grid.x_of_node - 195.0) < 40.0
    seen = np.zeros(grid.number_of_nodes, bool)
    for before, h in zip([None, *ns["history"]], ns["history"], strict=False):
        fail = h["failing"]
        if before is not None:
            # a scar has no soil left: it cannot fail in the next storm
            assert not (fail & before["failing"]).any()
        if not fail.any():
            continue
        seen |= fail
        lost = h["soil_before"] - h["soil_after"]
        assert lost[fail].mean() > 0.5 * h["soil_before"][fail].mean()
        gained = h["soil_after"] - h["soil_before"]
        assert gained[floor].sum() > 0 and h["deposit"][floor].sum() > 0
    assert seen.sum() > 50


def test_fields_are_shared_in_place(run):
    ns, _ = run
    at = ns["grid"].at_node
    assert at["soil__depth"] is ns["soil"]
    assert at["topographic__elevation"] is ns["z"]
    assert at["bedrock__elevation"] is ns["bedrock"]
    assert at["landslide__source_thickness"] is ns["source"]
    # DIPM moved soil, never bedrock: the two stay consistent everywhere
    np.testing.assert_allclose(ns["z"], ns["bedrock"] + ns["soil"], atol=1e-9)
    # the next storm's flow routing saw the new topography
    h = ns["history"]
    moved = [i for i in range(len(h) - 1) if h[i]["failing"].any()]
    assert moved
    i = moved[0]
    assert not np.array_equal(h[i]["drainage_area"], h[i + 1]["drainage_area"])
