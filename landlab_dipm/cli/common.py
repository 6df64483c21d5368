"""What every ``dipm`` subcommand's parser has: its name and its docstring, and
the flags of the model parameters (from :mod:`landlab_dipm.parameters`)."""

import argparse

__all__ = [
    "add_allow_outside",
    "add_parameter_options",
    "command_parser",
    "parameter_flags",
]


def command_parser(prog, doc, *, epilog=True, parser_class=argparse.ArgumentParser):
    """A parser whose description is the first paragraph of ``doc``.

    With ``epilog`` the rest of ``doc`` (the examples) follows the options,
    as written.

    Examples
    --------
    >>> ap = command_parser("dipm x", "Do x.\\n\\n    dipm x A\\n")
    >>> ap.prog, ap.description, ap.epilog.strip()
    ('dipm x', 'Do x.', 'dipm x A')
    """
    head, _, rest = doc.partition("\n\n")
    return parser_class(
        prog=prog,
        description=head,
        epilog=rest if epilog else None,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )


class _DeprecatedAlias(argparse.Action):
    """An older spelling of a parameter's flag: stores the value, warns once."""

    def __call__(self, parser, namespace, values, option_string=None):
        import warnings

        warnings.warn(
            f"{option_string} is deprecated: use {self.metavar_flag}",
            DeprecationWarning,
            stacklevel=2,
        )
        setattr(namespace, self.dest, values)


def add_parameter_options(ap, names, *, type=float, metavar=None, help=None):
    """One option per model parameter of ``names``, spelt as the registry says.

    The flag is the parameter's name with dashes
    (:func:`landlab_dipm.parameters.flag`), its ``dest`` the name itself, its
    default ``None`` (the parameter's default or the area's ``[dipm]``
    applies). Older spellings (:attr:`~landlab_dipm.parameters.Parameter.
    aliases`) are accepted, hidden from ``--help``, with a
    ``DeprecationWarning``. ``help(parameter)`` gives the help text
    (default :meth:`~landlab_dipm.parameters.Parameter.describe`).

    Examples
    --------
    >>> ap = argparse.ArgumentParser()
    >>> add_parameter_options(ap, ["manning_n", "critical_angle_deg"])
    >>> args = ap.parse_args(["--manning-n", "0.08", "--critical-angle", "7"])
    >>> args.manning_n, args.critical_angle_deg
    (0.08, 7.0)
    """
    from ..parameters import MODEL, flag

    for name in names:
        param = MODEL[name]
        text = param.describe() if help is None else help(param)
        # an alias parses exactly as the flag does
        parsing = {"dest": name, "type": type, "default": None, "metavar": metavar}
        ap.add_argument(flag(name), help=text, **parsing)
        for alias in param.aliases:
            action = ap.add_argument(
                alias, action=_DeprecatedAlias, help=argparse.SUPPRESS, **parsing
            )
            action.metavar_flag = flag(name)


def parameter_flags(names):
    """Every spelling of the flags of ``names`` (aliases included)."""
    from ..parameters import MODEL, flag

    return tuple(s for n in names for s in (flag(n), *MODEL[n].aliases))


def add_allow_outside(ap):
    """``--allow-outside``: the option every command that reads an area has."""
    ap.add_argument(
        "--allow-outside",
        action="store_true",
        help="let area.toml name files outside the area folder",
    )
