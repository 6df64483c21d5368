"""Regenerate the synthetic sample areas (``dipm make-samples``).

    python pipelines/make_samples.py --help

The command lives in :mod:`landlab_dipm.cli.make_samples`; this script and the
installed ``dipm`` command call the same ``main``.
"""

import sys

from landlab_dipm.cli.make_samples import main

if __name__ == "__main__":
    sys.exit(main())
