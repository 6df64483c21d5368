"""Run AvaFrame's com1DFA on the five analytic cases, scored by ana1Tests.

Runs inside the AvaFrame venv of ``benchmarks/make_avaframe_env.sh``, called by
``benchmarks/bench_analytic.py`` as a subprocess; imports nothing of this
project. The avaframe wheel ships ``ana1Tests`` but not the example data of
its repository, so each case's avalanche directory is laid out here from the
DEM and release rasters ``bench_analytic.py`` writes, with the parameters of
the corresponding AvaFrame configuration (given in the spec), and scored by
AvaFrame's own functions where they exist:

- ``dam_break``: ``ana1Tests.damBreak.damBreakSol`` and
  ``postProcessDamBreak`` (relative L2/Lmax of h and h u at tSave);
- ``similarity``: ``ana1Tests.simiSolTest.mainSimilaritySol`` and
  ``postProcessSimiSol``;
- ``energy_line``: ``ana1Tests.energyLineTest.mainEnergyLineTest``;
- ``rotation``: the energy-line case on rotated DEMs, each run through
  ``mainEnergyLineTest`` and differenced against the first angle, as
  ``ana1Tests.rotationTest.mainRotationTest`` does; the peak flow thickness
  rasters are returned for the footprint comparison;
- ``flat_pile``: the flat-plane pile (``ana1Tests.FPtest`` has no error
  measure), its FT rasters at the start and the end are returned.

    python avaframe_analytic.py --spec SPEC.json --work DIR --json OUT
"""

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np


def lay_out(work, case):
    """Avalanche directory of one case: the DEM and release rasters of its spec.

    ``bench_analytic.py`` writes them (ESRI ASCII) from the same functions
    that set up the DIPM runs, so both models see the same inputs.
    """
    import shutil

    if work.exists():
        shutil.rmtree(work)
    (work / "Inputs" / "REL").mkdir(parents=True)
    shutil.copyfile(case["dem_file"], work / "Inputs" / "DEM.asc")
    if case.get("release_file"):
        shutil.copyfile(case["release_file"], work / "Inputs" / "REL" / "rel1.asc")
    if case.get("release_polygon"):
        # a release polygon (the shapefile AvaFrame's own test data carries)
        import shapefile

        with shapefile.Writer(str(work / "Inputs" / "REL" / "rel1"),
                              shapeType=shapefile.POLYGON) as w:  # fmt: skip
            w.field("name", "C")
            w.poly([case["release_polygon"]])
            w.record("rel1")


def configs(work, case):
    """AvaFrame's general and com1DFA configurations of one case."""
    from avaframe.com1DFA import com1DFA
    from avaframe.in3Utils import cfgUtils
    from avaframe_run import main_config

    cfg_main = main_config(work, "avaframe_analytic")
    cfg = cfgUtils.getModuleConfig(com1DFA, str(work), toPrint=False, onlyDefault=True)
    for key, value in case["com1DFA"].items():
        cfg["GENERAL"][key] = str(value)
    for section, values in case.get("sections", {}).items():
        if not cfg.has_section(section):
            cfg.add_section(section)
        for key, value in values.items():
            cfg[section][key] = str(value)
    if "REPORT" in cfg:
        cfg["REPORT"]["plotFields"] = ""
    return cfg_main, cfg


def run_com1dfa(cfg_main, cfg):
    from avaframe.com1DFA import com1DFA

    t0 = time.perf_counter()
    dem, _plots, _reports, sim_df = com1DFA.com1DFAMain(cfg_main, cfgInfo=cfg)
    return dem, sim_df, time.perf_counter() - t0


def case_dam_break(work, case):
    import copy

    from avaframe.ana1Tests import damBreak

    lay_out(work, case)
    cfg_main, cfg = configs(work, case)
    dem, sim_df, wall = run_com1dfa(cfg_main, cfg)
    out_dir = work / "Outputs" / "ana1Tests"
    out_dir.mkdir(parents=True, exist_ok=True)
    cfg_ana = copy.deepcopy(cfg)
    cfg_ana["GENERAL"]["relTh"] = str(case["h0"])
    sol = damBreak.damBreakSol(str(work), cfg_main, cfg_ana, out_dir)
    sim_df = damBreak.postProcessDamBreak(work, cfg_main, cfg_ana, sim_df, sol, out_dir)
    return errors_of(sim_df.iloc[0]) | {"wall_s": wall}


def errors_of(row):
    """The relative errors ana1Tests wrote into a simulation's row."""
    out = {
        "h_l2_rel": float(row["hErrorL2"]),
        "h_lmax_rel": float(row["hErrorLMax"]),
        "hu_l2_rel": float(row["vhErrorL2"]),
        "hu_lmax_rel": float(row["vhErrorLMax"]),
        "time_error": float(row["timeError"]),
    }
    if "nPart" in row:
        out["n_particles"] = int(row["nPart"])
    return out


def case_similarity(work, case):
    from avaframe.ana1Tests import simiSolTest

    lay_out(work, case)
    cfg_main, cfg = configs(work, case)
    cfg_file = work / "Inputs" / "simiSol_com1DFACfg.ini"
    with open(cfg_file, "w") as fh:
        cfg.write(fh)
    # AvaFrame's own release: the parabolic cap raster of simiSolTest
    simiSolTest.getReleaseThickness(work, cfg, work / "Inputs" / "DEM.asc")
    rel_shp = work / "Inputs" / "RELShp"
    dem, sim_df, wall = run_com1dfa(cfg_main, cfg)
    sol = simiSolTest.mainSimilaritySol(cfg_file)
    out_dir = work / "Outputs" / "ana1Tests"
    out_dir.mkdir(parents=True, exist_ok=True)
    sim_df = simiSolTest.postProcessSimiSol(work, cfg_main, cfg, sim_df, sol, out_dir)
    return errors_of(sim_df.iloc[0]) | {
        "release_shp_written": rel_shp.exists(),
        "wall_s": wall,
    }


def energy_line(work, case):
    from avaframe.ana1Tests import energyLineTest
    from avaframe.in3Utils import cfgUtils

    lay_out(work, case)
    cfg_main, cfg = configs(work, case)
    dem, sim_df, wall = run_com1dfa(cfg_main, cfg)
    el_cfg = cfgUtils.getModuleConfig(energyLineTest, toPrint=False, onlyDefault=True)
    results = []
    for sim_name in sim_df.index:
        res, _path = energyLineTest.mainEnergyLineTest(work, el_cfg, cfg, sim_name, dem)
        results.append({k: float(v) for k, v in res.items()})
    peak = sorted((work / "Outputs" / "com1DFA" / "peakFiles").glob("*_pft.asc"))
    out = {
        "runout_s_error": results[0]["runOutSError"],
        "runout_z_error": results[0]["runOutZError"],
        "runout_angle_error": results[0]["runOutAngleError"],
        "rmse_velocity_altitude": results[0]["rmseVelocityElevation"],
        "s_end": results[0]["sEnd"],
        "z_end": results[0]["zEnd"],
        "runout_angle": results[0]["runoutAngle"],
        "pft": str(peak[0]) if peak else None,
        "wall_s": wall,
    }
    return out


def case_energy_line(work, case):
    return energy_line(work, case)


def case_rotation(work, case):
    out = {}
    for angle, sub in case["angles"].items():
        out[angle] = energy_line(work / f"rot{angle}", sub)
    ref = out[min(out, key=float)]
    for r in out.values():
        r["s_diff"] = r["s_end"] - ref["s_end"]
        r["z_diff"] = r["z_end"] - ref["z_end"]
        r["angle_diff"] = r["runout_angle"] - ref["runout_angle"]
    return out


def case_flat_pile(work, case):
    from avaframe.com1DFA import com1DFA

    lay_out(work, case)
    cfg_main, cfg = configs(work, case)
    dem, sim_df, wall = run_com1dfa(cfg_main, cfg)
    sim_name = sim_df["simName"].iloc[0]
    fields, header, times = com1DFA.readFields(
        work, ["FT", "FV"], simName=sim_name, flagAvaDir=True, comModule="com1DFA"
    )
    ft0, ft1 = fields[0]["FT"], fields[-1]["FT"]
    np.save(work / "ft_start.npy", ft0)
    np.save(work / "ft_end.npy", ft1)
    vmax = max(float(np.nanmax(f["FV"])) for f in fields)
    return {
        "ft_start": str(work / "ft_start.npy"),
        "ft_end": str(work / "ft_end.npy"),
        "t_end": float(times[-1]),
        "max_speed": vmax,
        "cellsize": float(header["cellsize"]),
        "wall_s": wall,
    }


CASES = {
    "dam_break": case_dam_break,
    "similarity": case_similarity,
    "energy_line": case_energy_line,
    "flat_pile": case_flat_pile,
    "rotation": case_rotation,
}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spec", type=Path, required=True)
    ap.add_argument("--work", type=Path, required=True)
    ap.add_argument("--json", dest="json_path", type=Path, required=True)
    ap.add_argument("--cases", default=",".join(CASES))
    args = ap.parse_args(argv)
    from importlib.metadata import version

    spec = json.loads(args.spec.read_text())
    out = {"avaframe": version("avaframe"), "numpy": version("numpy"), "cases": {}}
    for name in args.cases.split(","):
        if name not in spec:
            continue
        t0 = time.perf_counter()
        try:
            res = CASES[name](args.work.resolve() / name, spec[name])
        except Exception as exc:  # report, go on with the other cases
            import traceback

            res = {"failed": f"{type(exc).__name__}: {exc}",
                   "traceback": traceback.format_exc()[-3000:]}  # fmt: skip
        res["case_wall_s"] = time.perf_counter() - t0
        out["cases"][name] = res
        args.json_path.write_text(json.dumps(out, indent=2) + "\n")
        print(name, json.dumps(res)[:400], flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
