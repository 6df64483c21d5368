"""Build a study-area folder from grids and vectors (``dipm make-area``).

    python pipelines/make_area.py --help

The command lives in :mod:`landlab_dipm.cli.make_area`; this script and the
installed ``dipm`` command call the same ``main``.
"""

import sys

from landlab_dipm.cli.make_area import main

if __name__ == "__main__":
    sys.exit(main())
