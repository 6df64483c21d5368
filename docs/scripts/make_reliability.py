"""Regenerate docs/reliability.md: the bad-input catalogue and the test counts.

    python docs/scripts/make_reliability.py

Every case of tests/catalogue_cases.py is run and the message it gives is
recorded verbatim; the test counts come from ``pytest --collect-only``.
"""

import contextlib
import io
import subprocess
import sys
import tempfile
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests"))

from catalogue_cases import CASES, load_cli  # noqa: E402
from test_catalogue import cli_args  # noqa: E402

HEADER = """# Reliability

A back-analysis is only worth something if it can be trusted and repeated.

## What protects a run

- **Manifest.** Every output folder holds `manifest.json`: the SHA-256 of every
  input file, all parameters and effects, package versions (GDAL included), the
  project's git commit, start and end time, run time, and the SHA-256 of every
  raster written. `python pipelines/run_area.py --reproduce outputs/X/manifest.json`
  refuses to run if an input changed, re-runs, and reports per raster whether it
  came out bit-identical (exit 1 if not). The kernels are deterministic: the
  parallel loops only gather, so 1 and 2 threads give identical states
  (`tests/component/test_threads.py`).
- **Atomic outputs.** Files are written to a temporary name in the same folder
  and renamed; the output folder is filled as a hidden sibling and swapped in
  only when complete. An exception, Ctrl-C or a SIGKILL at any point leaves the
  previous outputs as they were and no partial file in place
  (`tests/pipeline/test_reliability.py` injects a failure mid-write, sends
  SIGINT to a running CLI, which exits 130 with one line, and kills one with
  SIGKILL while it fills its folder: what it wrote stays in the hidden
  sibling `.NAME.xxxxxxxx.tmp`, never under the output's name).
- **Nothing of the user's is deleted.** An output folder (`--out` of every
  pipeline) is replaced only when it does not exist, is empty, or holds a
  previous output of this tool: its `manifest.json` says `"tool":
  "landlab-dipm"` and lists every file in it (a run manifest, a diagnosis or
  a comparison of an earlier version counts too). Anything else is refused
  before any work starts, in one line, unless `--force`; an area folder (one
  holding `area.toml`, or the area being run) is refused even so.
  Sub-folders of the folder being replaced (`sweep/`, `diagnosis/`,
  `cache/`) are carried into the new one, never deleted. The location is
  checked before the run too: a real name (not `.`), not a file, a parent
  that can be written (`landlab_dipm.io.outdir`, `tests/io/test_outdir.py`).
- **A mass balance that closes.** `scores.json` (`mass_balance`) and the
  console give released = deposited + in motion + outflow over the grid edge +
  outflow into no-data, the released volume and column count taken from the
  seeding (the failures' area x depth), with the residual (closes to 1e-9
  relative on every sample: `tests/pipeline/test_mass_balance.py`).
- **No-data is never a silent sink.** No-data cells inside the DEM that a
  failure can reach (a conservative test: every path from the failure cells
  that never climbs) are refused, naming the first cells, unless area.toml
  says `[dem] nodata = "wall"` (the flow stops at them) or `"sink"` (lost
  into them and reported apart); a DEM without a nodata tag holding
  elevations no land has (e.g. -9999) is refused unless `[dem] nodata_value`
  names the fill.
- **Defaults that change the answer are named.** A missing depth column, null
  depths without `failures.default_depth_m`, overlapping (duplicated) failures
  and a vector file with several layers (area.toml names one with
  `inputs.failures_layer`, `inputs.observed_layer`) are refused; null depths
  with a default and partial covariate coverage are one-line warnings naming
  the file, the count and the effect. A run that ends at `max_time` still
  moving is flagged in `scores.json` (`at_rest`, `warnings`), on `map.png`,
  in `sweep.csv` (column `counted`), on `sweep.png` (crossed out) and in
  `calibration.json` (`not_at_rest`), and is never the best or near-best.
- **One line for a person.** Warnings and errors print as
  `run_area.py: warning: failures.gpkg: 1 failures without depth use
  default_depth_m 2`; `--verbose` adds the trace.
- **Numerical safety.** The time step is chosen after the interaction pass so
  that no column moves more than `courant * d0` in a step, whatever its speed
  and acceleration (property test on random terrains and violent starts); a
  NaN or infinite state is caught in the step it appears in and reported with
  the step, time, particle and position (`FloatingPointError`); property tests
  with hypothesis on random terrains, patches and parameters check no crash, no
  NaN, volume conserved to 1e-12, affected area contains the sources.
- **Untrusted inputs stay in their folder.** A path in `area.toml` that is
  absolute or resolves outside the area folder is refused unless
  `--allow-outside` is given; a `module:Class` effect is imported only when
  named explicitly with `--effect`.

## Bad-input catalogue

Each row is a test in `tests/test_catalogue.py` (from the cases in
`tests/catalogue_cases.py`): the input is refused with a one-line message, the
command exits 2, and no output is written; in layer `warning` the run goes on
(exit 0) and the message is its one-line warning. No case changes or removes
a file that was there before. The message column is what the case prints
today (regenerate with `python docs/scripts/make_reliability.py`).

| # | case | layer | message |
|---|---|---|---|
"""


def message_of(layer, make, tmp, fragment=""):
    made = make(tmp)
    if layer == "component":
        try:
            made()
        except (ValueError, TypeError) as exc:
            return f"{type(exc).__name__}: {exc}"
        return "(no error!)"
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        load_cli().main(cli_args(made, Path(tmp)))
    lines = err.getvalue().strip().splitlines()
    if layer == "warning":  # the line the case is about
        lines = [line for line in lines if fragment in line] or lines
    return lines[0] if lines else "(no message!)"


def test_counts():
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "pytest",
            "--collect-only",
            "-q",
            "-p",
            "no:cacheprovider",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    counts = Counter()
    for line in r.stdout.splitlines():
        if "::" in line:
            path = line.split("::")[0]
            parts = Path(path).parts
            key = (
                "/".join(parts[:2])
                if parts[0] == "tests" and len(parts) > 2
                else parts[0]
                if parts[0] != "tests"
                else path
            )
            counts[key] += 1
    return counts


def main():
    rows = []
    for k, (name, layer, make, fragment) in enumerate(CASES, 1):
        with tempfile.TemporaryDirectory() as tmp:
            msg = message_of(layer, make, tmp, fragment).replace("|", "\\|")
            msg = msg.replace(tmp, "<tmp>")
        rows.append(f"| {k} | {name} | {layer} | `{msg}` |")
    counts = test_counts()
    lines = [
        HEADER + "\n".join(rows),
        "",
        "## Test counts",
        "",
        "| where | tests |",
        "|---|---|",
    ]
    lines += [f"| `{k}` | {v} |" for k, v in sorted(counts.items())]
    lines += [f"| **total** | **{sum(counts.values())}** |", ""]
    (ROOT / "docs" / "reliability.md").write_text("\n".join(lines))
    print(
        f"wrote docs/reliability.md: {len(CASES)} cases, {sum(counts.values())} tests"
    )


if __name__ == "__main__":
    main()
