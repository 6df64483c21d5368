"""Run AvaFrame's com1DFA on one DEM and release-thickness raster; time it.

Runs inside the AvaFrame venv of ``benchmarks/make_avaframe_env.sh`` (numpy < 2),
called by ``benchmarks/bench_peers.py`` as a subprocess; imports nothing of
this project. It lays out an AvaFrame avalanche directory::

    WORK/Inputs/DEM.asc          the DEM (ESRI ASCII, copied)
    WORK/Inputs/REL/release.asc  release thickness (m), 0 outside the source

runs ``com1DFA.com1DFAMain`` with the configuration given on the command line
(a Voellmy friction by default, see ``--mu`` and ``--xi``), and writes a JSON
with the wall and CPU time of the simulation and the path of the peak flow
thickness raster (``pft``) it produced.

    python avaframe_run.py --dem DEM.asc --release REL.asc --work DIR --json OUT
        [--mu 0.105] [--xi 126] [--rho 1800] [--t-end 400] [--cell 10]
"""

import argparse
import json
import resource
import shutil
import sys
import time
from pathlib import Path


def cpu_seconds():
    """CPU time of this process and its waited-for children (s)."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def main_config(work, log_name):
    """AvaFrame's general configuration for ``work``: one CPU, no plots shown,
    no reports; starts AvaFrame's logger there."""
    from avaframe.in3Utils import cfgUtils, logUtils

    cfg_main = cfgUtils.getGeneralConfig()
    cfg_main["MAIN"]["avalancheDir"] = str(work)
    cfg_main["MAIN"]["nCPU"] = "1"
    for flag in ("savePlot", "createReport", "ReportDir", "reportOneFile"):
        cfg_main["FLAGS"][flag] = "False"
    cfg_main["FLAGS"]["showPlot"] = "False"
    logUtils.initiateLogger(str(work), log_name)
    return cfg_main


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dem", type=Path, required=True)
    ap.add_argument("--release", type=Path, required=True)
    ap.add_argument("--work", type=Path, required=True)
    ap.add_argument("--json", dest="json_path", type=Path, required=True)
    ap.add_argument("--mu", type=float, default=0.105)
    ap.add_argument("--xi", type=float, default=126.0)
    ap.add_argument("--rho", type=float, default=1800.0)
    ap.add_argument("--t-end", type=float, default=400.0)
    ap.add_argument("--cell", type=float, default=10.0, help="meshCellSize (m)")
    args = ap.parse_args(argv)

    t_import = time.perf_counter()
    from importlib.metadata import version

    from avaframe.com1DFA import com1DFA
    from avaframe.in3Utils import cfgUtils

    t_import = time.perf_counter() - t_import

    work = args.work.resolve()
    if work.exists():
        shutil.rmtree(work)
    (work / "Inputs" / "REL").mkdir(parents=True)
    shutil.copyfile(args.dem, work / "Inputs" / "DEM.asc")
    shutil.copyfile(args.release, work / "Inputs" / "REL" / "release.asc")

    cfg_main = main_config(work, "avaframe_run")

    cfg = cfgUtils.getModuleConfig(com1DFA, str(work), toPrint=False, onlyDefault=True)
    general = cfg["GENERAL"]
    general["simTypeList"] = "null"
    general["resType"] = "pft|pfv|timeInfo"
    general["relThFromFile"] = "True"
    general["rho"] = str(args.rho)
    general["frictModel"] = "Voellmy"
    general["muvoellmy"] = str(args.mu)
    general["xsivoellmy"] = str(args.xi)
    general["tEnd"] = str(args.t_end)
    general["meshCellSize"] = str(args.cell)
    general["sphKernelRadius"] = "meshCellSize"
    if "REPORT" in cfg:
        cfg["REPORT"]["plotFields"] = ""

    t0 = time.perf_counter()
    c0 = cpu_seconds()
    _dem, _plots, _reports, sim_df = com1DFA.com1DFAMain(cfg_main, cfgInfo=cfg)
    wall = time.perf_counter() - t0
    cpu = cpu_seconds() - c0

    peak = sorted((work / "Outputs" / "com1DFA" / "peakFiles").glob("*_pft.*"))
    result = {
        "avaframe": version("avaframe"),
        "numpy": version("numpy"),
        "import_s": t_import,
        "wall_s": wall,
        "cpu_s": cpu,
        "pft": [str(p) for p in peak],
        "friction": {"model": "Voellmy", "mu": args.mu, "xi": args.xi},
        "rho": args.rho,
        "t_end": args.t_end,
        "mesh_cell_size": args.cell,
        "n_simulations": int(len(sim_df)) if sim_df is not None else 0,
    }
    args.json_path.write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps(result, indent=2))
    return 0 if peak else 1


if __name__ == "__main__":
    sys.exit(main())
