"""``python -m landlab_dipm``: the ``dipm`` command (:mod:`landlab_dipm.cli.main`)."""

from landlab_dipm.cli.main import main

if __name__ == "__main__":
    raise SystemExit(main())
