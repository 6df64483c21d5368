"""``dipm``: the installed command, one subcommand per tool.

    dipm run-area tomisato
    dipm sweep tomisato horonai --search
    dipm diagnose horonai
    dipm compare horonai --effect water_uptake:covariate=wetness
    dipm make-area OUT --dem dem.tif --failures slides.gpkg
    dipm make-samples

``dipm COMMAND --help`` lists a command's options. The subcommands are the
scripts ``pipelines/*.py`` under other names: both call the same ``main``.
AREA is the name of a shipped sample (``tomisato``, ``horonai``,
``mtsthelens_2021``, installed with the package) or any area folder.
"""

import importlib
import sys

__all__ = ["COMMANDS", "main"]

#: Subcommand -> (module of landlab_dipm.cli, one-line summary).
COMMANDS = {
    "run-area": ("run_area", "one area end to end: rasters, GeoPackage, scores, map"),
    "sweep": ("sweep", "accuracy over (n, i_cr) and effect parameters; calibration"),
    "diagnose": ("diagnose", "where the model fails and which effect is missing"),
    "compare": ("compare", "baseline against the model with an effect, calibrated"),
    "make-area": ("make_area", "build an area folder from grids and vectors"),
    "make-samples": ("make_samples", "regenerate the synthetic sample areas"),
}


def _usage():
    width = max(len(c) for c in COMMANDS)
    lines = ["usage: dipm COMMAND [ARGS ...]", "", "commands:"]
    lines += [f"  {c:<{width}}  {summary}" for c, (_, summary) in COMMANDS.items()]
    lines += ["", "dipm COMMAND --help: the options of a command", ""]
    lines += ["options:", "  -h, --help   this list", "  --version    the version"]
    return "\n".join(lines)


def _version():
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("landlab-dipm")
    except PackageNotFoundError:  # pragma: no cover - run from a bare checkout
        return "unknown"


def main(argv=None):
    """Dispatch ``dipm COMMAND ARGS``; returns the exit code.

    Examples
    --------
    >>> main(["--help"])  # doctest: +ELLIPSIS
    usage: dipm COMMAND [ARGS ...]
    ...
    0
    >>> main(["run_area"])  # the message goes to stderr
    2
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    if not argv or argv[0] in ("-h", "--help"):
        print(_usage())
        return 0 if argv else 2
    if argv[0] == "--version":
        print(f"dipm (landlab-dipm) {_version()}")
        return 0
    name, rest = argv[0], argv[1:]
    if name not in COMMANDS:
        hint = name.replace("_", "-")
        maybe = f" (did you mean '{hint}'?)" if hint in COMMANDS else ""
        print(
            f"dipm: error: unknown command {name!r}{maybe}; commands: "
            f"{', '.join(COMMANDS)}",
            file=sys.stderr,
        )
        return 2
    module = importlib.import_module(f"landlab_dipm.cli.{COMMANDS[name][0]}")
    kwargs = {"prog": f"dipm {name}"}
    if name == "make-area":
        kwargs["command"] = ("dipm", "make-area")
    elif name == "make-samples":
        kwargs["command"] = "dipm make-samples"
    try:
        return module.main(rest, **kwargs)
    except SystemExit as exc:  # argparse's usage errors and --help
        return exc.code if isinstance(exc.code, int) else 1
