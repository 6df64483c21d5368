"""Diagnose a study area: which effect is missing (``dipm diagnose``).

    python pipelines/diagnose_area.py --help

The command lives in :mod:`landlab_dipm.cli.diagnose`; this script and the
installed ``dipm`` command call the same ``main``.
"""

import sys

from landlab_dipm.cli.diagnose import main

if __name__ == "__main__":
    sys.exit(main())
