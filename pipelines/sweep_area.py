"""Sweep n and i_cr (and effect parameters) over areas (``dipm sweep``).

    python pipelines/sweep_area.py --help

The command lives in :mod:`landlab_dipm.cli.sweep`; this script and the
installed ``dipm`` command call the same ``main``.
"""

import sys

from landlab_dipm.cli.sweep import main

if __name__ == "__main__":
    sys.exit(main())
