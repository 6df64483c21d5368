"""The README.md of an imported area: content, files, inputs and their SHA-256."""

import shlex

from ..manifest import sha256_file

__all__ = []


def _count(n, noun):
    """``"1 polygon"``, ``"2 polygons"``."""
    return f"{n} {noun}{'' if n == 1 else 's'}"


def _command_block(command):
    """A command (string or argv list) with one option per line."""
    if isinstance(command, str):
        return command
    parts = [[]]
    for token in command:
        if str(token).startswith("--") and parts[-1]:
            parts.append([])
        parts[-1].append(str(token))
    return " \\\n  ".join(shlex.join(p) for p in parts)


def _readme(name, description, *, command, notes, crs_line, inputs, files, summary):
    out = [f"# Study area `{name}`", ""]
    if description:
        out += [description, ""]
    out += [
        "A study-area folder in the format of `docs/area_format.md`, built by "
        "`pipelines/make_area.py`.",
        "",
        "## CRS",
        "",
        crs_line,
        "",
    ]
    if summary:
        out += ["## Content", "", *[f"- {s}" for s in summary], ""]
    out += ["## Files", "", "| file | what |", "|---|---|"]
    out += [f"| `{f}` | {what} |" for f, what in files]
    out += ["", "## How it was built", ""]
    if command:
        out += [
            "From the repository root:",
            "",
            "```bash",
            _command_block(command),
            "```",
            "",
        ]
    out += ["Inputs (SHA-256 of the files as read):", "", "| role | file | sha256 |"]
    out += ["|---|---|---|"]
    out += [f"| {role} | `{p}` | `{sha256_file(p)}` |" for role, p in inputs]
    for note in notes:
        out += ["", note]
    return "\n".join(out) + "\n"
