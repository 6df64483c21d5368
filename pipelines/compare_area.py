"""Baseline against the model with an effect (``dipm compare``).

    python pipelines/compare_area.py --help

The command lives in :mod:`landlab_dipm.cli.compare`; this script and the
installed ``dipm`` command call the same ``main``.
"""

import sys

from landlab_dipm.cli.compare import main

if __name__ == "__main__":
    sys.exit(main())
