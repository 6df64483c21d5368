"""Fixtures of the discovery-loop tests: small synthetic areas, diagnosed once.

Areas, diagnoses and comparisons are built once per session and shared (a
diagnosis costs a few dozen runs). Every run goes through one run cache per
area, so a comparison reuses the runs of its diagnosis. The larger matrix of
cases is marked ``slow`` and runs only with ``DIPM_SLOW_TESTS=1`` (see
``test_loop.py``).
"""

import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from areas import custom_area, hidden_effect_area  # noqa: E402

#: Budgets of the test diagnoses (smaller than the CLI's, same method).
QUICK = {"baseline_budget": 16, "refine_budget": 16, "repeats": 10}


def pytest_collection_modifyitems(config, items):
    if os.environ.get("DIPM_SLOW_TESTS") == "1":
        return
    skip = pytest.mark.skip(reason="slow discovery-loop case: set DIPM_SLOW_TESTS=1")
    here = Path(__file__).resolve().parent
    for item in items:
        if "slow" in item.keywords and Path(item.fspath).resolve().parent == here:
            item.add_marker(skip)


class Loop:
    """Areas, their diagnoses and comparisons, built on demand and kept."""

    def __init__(self, root):
        self.root = Path(root)
        self.areas = {}
        self.diagnoses = {}
        self.comparisons = {}

    def area(self, name, **spec):
        if name not in self.areas:
            folder = self.root / name
            if "custom" in spec:
                self.areas[name] = custom_area(folder, **spec)
            else:
                self.areas[name] = hidden_effect_area(folder, **spec)
        return self.areas[name]

    def runner(self, name):
        from landlab_dipm.diagnostics import Runner

        return Runner(self.areas[name], self.root / "cache" / name)

    def diagnosis(self, name):
        from landlab_dipm.diagnostics import diagnose

        if name not in self.diagnoses:
            self.diagnoses[name] = diagnose(
                self.areas[name], self.runner(name), **QUICK
            )
        return self.diagnoses[name]

    def comparison(self, name, effects):
        from landlab_dipm.diagnostics import compare

        key = (name, tuple(str(e) for e in effects))
        if key not in self.comparisons:
            self.comparisons[key] = compare(
                self.areas[name], effects, self.runner(name), repeats=10
            )
        return self.comparisons[key]


@pytest.fixture(scope="session")
def loop(tmp_path_factory):
    return Loop(tmp_path_factory.mktemp("discovery"))
