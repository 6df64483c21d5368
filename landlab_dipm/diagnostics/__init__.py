"""The discovery loop: where the model fails, which effect is missing, and
the error falling once it is added.

- :mod:`.terrain`: DEM-derived covariates (slope, curvature, drainage area,
  wetness index, distance to channel);
- :mod:`.runs`: detailed runs (per-failure scores, masks), cached, on Dask,
  through the run engine (:mod:`landlab_dipm.engine`);
- :mod:`.signals`: errors set against every covariate;
- :mod:`.error_maps`: error maps of runs, their nulls, the covariates;
- :mod:`.candidates`: candidate effects and cross-validation over failures;
- :mod:`.calibration`: the ``(n, i_cr)`` calibration (step 1, and compare);
- :mod:`.local_search`: the candidates' local search and the time budget;
- :mod:`.candidate_steps`: steps 4 and 5 (screen, refine, cross-validate);
- :mod:`.diagnose`: the whole diagnosis (:func:`diagnose`), its steps;
- :mod:`.compare`: baseline against extended model (:func:`compare`);
- :mod:`.report`: Markdown, PNG and JSON reports.

``docs/discovery.md`` walks through the loop on a shipped area.
"""

from .compare import Comparison, compare
from .diagnose import Diagnosis, diagnose
from .report import write_comparison, write_diagnosis
from .runs import Runner, run_detailed
from .terrain import DERIVED_COVARIATES, dem_covariates

__all__ = [
    "DERIVED_COVARIATES",
    "Comparison",
    "Diagnosis",
    "Runner",
    "compare",
    "dem_covariates",
    "diagnose",
    "run_detailed",
    "write_comparison",
    "write_diagnosis",
]
