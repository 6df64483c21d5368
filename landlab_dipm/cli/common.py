"""What every ``dipm`` subcommand's parser has: its name and its docstring."""

import argparse

__all__ = ["command_parser"]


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
