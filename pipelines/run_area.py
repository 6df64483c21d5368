"""Run the DIPM on one study area end to end (``dipm run-area``).

    python pipelines/run_area.py --help

The command lives in :mod:`landlab_dipm.cli.run_area`; this script and the
installed ``dipm`` command call the same ``main``.
"""

import sys

from landlab_dipm.cli.run_area import main

if __name__ == "__main__":
    sys.exit(main())
