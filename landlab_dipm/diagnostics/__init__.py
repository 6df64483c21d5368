"""The discovery loop: where the model fails, which effect is missing, and
the error falling once it is added.

- :mod:`.terrain`: DEM-derived covariates (slope, curvature, drainage area,
  wetness index, distance to channel);
- :mod:`.runs`: detailed runs (per-failure scores, masks), cached, on Dask;
- :mod:`.signals`: errors set against every covariate;
- :mod:`.candidates`: candidate effects and cross-validation over failures;
- :mod:`.diagnose`: the whole diagnosis (:func:`diagnose`);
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
