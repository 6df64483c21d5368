"""The peers' analytic suite: DIPM and AvaFrame com1DFA on the same five cases.

The cases are AvaFrame's ``ana1Tests`` (dam break after Mangeney et al. 2000,
the Savage-Hutter similarity solution, the energy line, a pile at rest on a
flat plane, invariance under grid rotation), set up once in
``tests/analytic/dipm_cases.py``. DIPM runs them here; AvaFrame runs them in
its own venv (``benchmarks/make_avaframe_env.sh``) through
``benchmarks/avaframe_analytic.py``, on the same DEM and release rasters
(written here), scored by AvaFrame's own ana1Tests functions where they exist
(dam break, similarity solution, energy line) and here in the same norms
where they do not (pile, rotation footprints). Prints the error table of both
and writes it with ``--json``.

    python benchmarks/bench_analytic.py [--json FILE] [--skip avaframe]
        [--cases dam_break,similarity,energy_line,flat_pile,rotation]
"""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "analytic"))

import dipm_cases as dc  # noqa: E402
from analytic_solutions import error_norms  # noqa: E402

AVAFRAME_VENV = Path(
    os.environ.get("AVAFRAME_VENV", ROOT / "outputs" / "avaframe-venv")
)
CASES = ("dam_break", "similarity", "energy_line", "flat_pile", "rotation")
ANGLES = (0.0, 30.0, 45.0)
DX = 5.0
#: Below this (m, degrees or relative) an error counts as zero in the ratio:
#: both models put the end point on the flat ground, z = 0 to round-off.
ROUND_OFF = 1e-5

#: The norms of each case, in table order.
NORMS = {
    "dam_break": ("h_l2_rel", "h_lmax_rel", "hu_l2_rel", "hu_lmax_rel"),
    "similarity": ("h_l2_rel", "h_lmax_rel", "hu_l2_rel", "hu_lmax_rel"),
    "energy_line": (
        "runout_s_error",
        "runout_z_error",
        "runout_angle_error",
        "rmse_velocity_altitude",
    ),
    "flat_pile": ("h_l2_rel", "h_lmax_rel", "max_speed"),
    "rotation": ("s_diff", "z_diff", "angle_diff", "footprint_csi"),
}


def git_head():
    try:
        return subprocess.run(
            ["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
            capture_output=True, text=True, check=True,
        ).stdout.strip()  # fmt: skip
    except (OSError, subprocess.CalledProcessError):
        return None


# ---------------------------------------------------------------- rasters
def write_asc(path, values, x0, y0, dx):
    """ESRI ASCII raster; ``values[row, col]`` with row 0 at the bottom."""
    nrows, ncols = values.shape
    with open(path, "w") as f:
        f.write(
            f"ncols {ncols}\nnrows {nrows}\nxllcenter {x0}\nyllcenter {y0}\n"
            f"cellsize {dx}\nnodata_value -9999\n"
        )
        np.savetxt(f, values[::-1], fmt="%.6f")


def read_asc(path):
    """``(values with row 0 at the bottom, x0, y0, dx)`` of an ESRI ASCII raster."""
    head = {}
    with open(path) as f:
        for _ in range(6):
            k, v = f.readline().split()
            head[k.lower()] = float(v)
        values = np.loadtxt(f)
    values = values[::-1].copy()
    values[values == head.get("nodata_value", -9999)] = np.nan
    x0 = head.get("xllcenter", head.get("xllcorner", 0) + head["cellsize"] / 2)
    y0 = head.get("yllcenter", head.get("yllcorner", 0) + head["cellsize"] / 2)
    return values, x0, y0, head["cellsize"]


def mesh(extent, dx=DX):
    xmin, ymin, xmax, ymax = extent
    x = np.arange(int(round((xmax - xmin) / dx)) + 1) * dx + xmin
    y = np.arange(int(round((ymax - ymin) / dx)) + 1) * dx + ymin
    return np.meshgrid(x, y)


def rect_cover(X, Y, angle_deg, xc, box, dx=DX, n=10):
    """Fraction of each cell inside the rotated release rectangle ``box``.

    ``box = (xi0, xi1, eta0, eta1)`` in the path frame ``xi = ca X + sa Y +
    xc``, ``eta = -sa X + ca Y``; sub-sampled ``n x n`` so that the release
    volume is the same for every orientation.
    """
    ca, sa = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))
    off = (np.arange(n) + 0.5) / n - 0.5
    cover = np.zeros_like(X)
    for ox in off:
        for oy in off:
            xs, ys = X + ox * dx, Y + oy * dx
            xi, eta = ca * xs + sa * ys + xc, -sa * xs + ca * ys
            cover += (xi >= box[0]) & (xi <= box[1]) & (eta >= box[2]) & (
                eta <= box[3])  # fmt: skip
    return cover / (n * n)


# ------------------------------------------------------ AvaFrame's configs
def _common(**kw):
    base = {
        "simTypeList": "null",
        "relThFromFile": "True",
        "relTh": "",
        "meshCellSize": DX,
        "sphKernelRadius": DX,
        "sphKernelRadiusTimeStepping": "True",
        "massPerParticleDeterminationMethod": "MPPKR",
        "sphKR0": 5,
        "nPPK0": 20,
        "aPPK": -1,
        "frictModel": "Coulomb",
        "explicitFriction": 1,
    }
    base.update(kw)
    return base


def avaframe_spec(tmp):
    """Inputs and configuration of every case for avaframe_analytic.py."""
    spec = {}
    # (a) dam break: avaDamBreak/Inputs/damBreak_com1DFACfg.ini, one of its
    # nPPK0 values (at sphKernelRadius = sphKR0 = 5 the aPPK list is moot)
    c = dc.DAM_BREAK
    X, Y = mesh(c["extent"])
    write_asc(tmp / "dam_dem.asc", dc.dam_break_bed(X, c), *c["extent"][:2], DX)
    xb, w = c["x_back"], c["half_width"]
    spec["dam_break"] = {
        "dem_file": str(tmp / "dam_dem.asc"),
        # the polygon of avaDamBreak/Inputs/REL/rel1.shp
        "release_polygon": [[xb, -w], [xb, w], [0.0, w], [0.0, -w], [xb, -w]],
        "h0": c["h0"],
        "com1DFA": _common(
            relThFromFile="False",
            relTh=c["h0"],
            # iniStep = True in damBreak_com1DFACfg.ini; avaframe 2.1 refuses
            # it ("currently not supported"), so without the redistribution
            resType="FT|FV|Vx|Vy|Vz",
            tSteps="0:1",
            iniStep="False",
            maxIterations=30,
            bufferZoneFactor=4,
            fdOptionIni="False",
            tEnd=c["t"],
            cMax=0.01,
            sphOption=2,
            viscOption=0,
            thresholdMassSplit=10,
            mucoulomb=math.tan(math.radians(c["delta_deg"])),
        ),  # fmt: skip
        "sections": {
            "DAMBREAK": {
                "phi": c["theta_deg"],
                "delta": c["delta_deg"],
                "u0": 0.0,
                "tEnd": 30,
                "dt": 0.1,
                "dx": 0.5,
                "xStart": -200,
                "xEnd": c["x_end"],
                "yStart": -c["y_band"],
                "yEnd": c["y_band"],
                "xBack": c["x_back"],
                "tSave": c["t"],
                "projectVelocity": "False",
                "paramInfo": "nPart",
                "onlyLast": "False",
                "plotErrorTime": "False",
                "plotSequence": "False",
                "relativError": "True",
                "scaleCoef": 1.05,
            }
        },  # fmt: skip
    }
    # (b) similarity solution: avaSimilaritySol/Inputs/simiSol_com1DFACfg.ini;
    # the release raster is made by AvaFrame's simiSolTest.getReleaseThickness
    c = dc.SIMILARITY
    X, Y = mesh(c["extent"])
    tan_z = math.tan(math.radians(c["zeta_deg"]))
    write_asc(tmp / "simi_dem.asc", 500.0 - X * tan_z, *c["extent"][:2], DX)
    spec["similarity"] = {
        "dem_file": str(tmp / "simi_dem.asc"),
        "com1DFA": _common(
            resType="FT|FV|Vx|Vy|Vz",
            tSteps="0:1",
            initPartDistType="random",
            tEnd=c["t"],
            cMax=0.02,
            sphOption=2,
            viscOption=1,
            thresholdMassSplit=5,
            subgridMixingFactor=10,
            mucoulomb=math.tan(math.radians(c["delta_deg"])),
        ),  # fmt: skip
        "sections": {
            "SIMISOL": {
                "L_x": c["Lx"],
                "L_y": c["Ly"],
                "relTh": c["H"],
                "bedFrictionAngle": c["delta_deg"],
                "internalFrictionAngle": c["delta_deg"],
                "planeinclinationAngle": c["zeta_deg"],
                "flagEarth": "False",
                "dtSol": 50.0,
                "tSave": c["t"],
                "paramInfo": "nPart",
                "onlyLast": "False",
                "plotErrorTime": "False",
                "plotSequence": "False",
                "relativError": "True",
                "scaleCoef": 1.02,
            }
        },  # fmt: skip
    }
    # (c) energy line and (e) rotation: ana1Tests/energyLineTestCfg.ini's
    # com1DFA overrides (no pressure gradient, no curvature), mu = 0.4
    c = dc.ENERGY_LINE

    def energy_case(extent, angle, name):
        X, Y = mesh(extent)
        ca, sa = math.cos(math.radians(angle)), math.sin(math.radians(angle))
        dem = dc.slope_to_flat(ca * X + sa * Y + c["centre"], c)
        cover = rect_cover(X, Y, angle, c["centre"], c["release"])
        write_asc(tmp / f"{name}_dem.asc", dem, *extent[:2], DX)
        write_asc(tmp / f"{name}_rel.asc", c["h0"] * cover, *extent[:2], DX)
        return {
            "dem_file": str(tmp / f"{name}_dem.asc"),
            "release_file": str(tmp / f"{name}_rel.asc"),
            "com1DFA": _common(
                resType="pft|pfv|FT|FV|FM|particles",
                tSteps="0:2",
                tEnd=60,
                cMax=0.02,
                stopCrit=0.0,
                sphOption=0,
                viscOption=0,
                subgridMixingFactor=100.0,
                curvAccInFriction=0,
                curvAccInTangent=0,
                curvAccInGradient=0,
                mucoulomb=c["mu"],
            ),  # fmt: skip
        }

    spec["energy_line"] = energy_case(c["strip"], 0.0, "energy")
    spec["rotation"] = {
        "angles": {str(a): energy_case(c["square"], a, f"rot{int(a)}") for a in ANGLES}
    }
    # (d) pile: avaFPtest/Inputs/FlatPlane_com1DFACfg.ini, mu = 0.2
    c = dc.FLAT_PILE
    X, Y = mesh(c["extent"])
    write_asc(tmp / "pile_dem.asc", np.zeros_like(X), *c["extent"][:2], DX)
    write_asc(tmp / "pile_rel.asc", dc.pile_thickness(np.hypot(X, Y), c),
              *c["extent"][:2], DX)  # fmt: skip
    spec["flat_pile"] = {
        "dem_file": str(tmp / "pile_dem.asc"),
        "release_file": str(tmp / "pile_rel.asc"),
        "com1DFA": _common(
            resType="FT|FV|pft|pfv",
            tSteps="0:5",
            tEnd=c["t"],
            stopCritType="kinEnergy",
            uFlowingThreshold=0.01,
            stopCrit=0.0,
            sphOption=2,
            subgridMixingFactor=0.0,
            mucoulomb=c["mu"],
        ),  # fmt: skip
    }
    return spec


def run_avaframe(cases, work, reuse=False):
    py = AVAFRAME_VENV / "bin" / "python"
    if not py.is_file():
        return {
            "skipped": f"no AvaFrame venv at {AVAFRAME_VENV}: run "
            "`bash benchmarks/make_avaframe_env.sh` (or set AVAFRAME_VENV)"
        }
    work.mkdir(parents=True, exist_ok=True)
    spec = avaframe_spec(work)
    (work / "spec.json").write_text(json.dumps(spec, indent=2))
    out_json = work / "avaframe.json"
    cmd = [str(py), str(Path(__file__).with_name("avaframe_analytic.py")),
           "--spec", str(work / "spec.json"), "--work", str(work / "ava"),
           "--json", str(out_json), "--cases", ",".join(cases)]  # fmt: skip
    env = dict(os.environ, MPLBACKEND="Agg")
    t0 = time.perf_counter()
    if reuse and out_json.is_file():
        proc = subprocess.CompletedProcess(cmd, 0)
    else:
        proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
        if not out_json.is_file():
            return {"skipped": "avaframe_analytic.py failed: " + proc.stderr[-3000:]}
    wall = time.perf_counter() - t0
    info = json.loads(out_json.read_text())
    res = info["cases"]
    if "flat_pile" in res and "failed" not in res["flat_pile"]:
        r = res["flat_pile"]
        e = error_norms(np.load(r["ft_start"]), np.load(r["ft_end"]), r["cellsize"])
        r.update(h_l2_rel=e["l2_rel"], h_lmax_rel=e["lmax_rel"])
    if "rotation" in res and "failed" not in res["rotation"]:
        r = res["rotation"]
        keys = sorted((k for k in r if k.replace(".", "").isdigit()), key=float)
        if all("pft" in r[k] and r[k]["pft"] for k in keys):
            csi = dc.footprint_csi(
                {float(k): read_asc(r[k]["pft"]) for k in keys},
                [float(k) for k in keys],
            )
            for k in keys:
                r[k]["footprint_csi"] = csi[float(k)]
    return {"avaframe": info.get("avaframe"), "cases": res, "wall_s": wall,
            "returncode": proc.returncode}  # fmt: skip


# ------------------------------------------------------------------- DIPM
def run_dipm(cases):
    out = {}
    for name in cases:
        t0 = time.perf_counter()
        if name == "rotation":
            rot = dc.run_rotation(angles=ANGLES, dx=DX)
            # the energy-line indicators of each orientation beside its diffs
            r = {str(a): {k: v for k, v in d.items() if k != "energy"} | d["energy"]
                 for a, d in rot.items()}  # fmt: skip
        else:
            fn = {
                "dam_break": dc.run_dam_break,
                "similarity": dc.run_similarity,
                "energy_line": dc.run_energy_line,
                "flat_pile": dc.run_flat_pile,
            }[name]
            r = {k: v for k, v in fn(dx=DX).items()
                 if not isinstance(v, (np.ndarray, tuple))}  # fmt: skip
        r["wall_s"] = time.perf_counter() - t0
        out[name] = r
        print(f"DIPM {name}: {time.perf_counter() - t0:.1f} s", flush=True)
    return out


def table(dipm, ava):
    """Markdown rows: case, norm, DIPM, AvaFrame, ratio."""
    rows = [
        "| case | norm | DIPM | AvaFrame | DIPM / AvaFrame |",
        "|---|---|---|---|---|",
    ]

    def cell(v):
        return "-" if v is None else f"{v:.4g}"

    for case, norms in NORMS.items():
        if case not in dipm and case not in (ava or {}):
            continue
        if case == "rotation":
            for a in ANGLES[1:]:
                d = dipm.get(case, {}).get(str(a), {})
                f = (ava or {}).get(case, {}).get(str(a), {})
                for n in norms:
                    dv, fv = d.get(n), f.get(n)
                    ratio = _ratio(dv, fv, n)
                    rows.append(f"| rotation {a:g} deg | {n} | {cell(dv)} | "
                                f"{cell(fv)} | {ratio} |")  # fmt: skip
            continue
        f = (ava or {}).get(case, {})
        for n in norms:
            dv, fv = dipm.get(case, {}).get(n), f.get(n)
            rows.append(f"| {case} | {n} | {cell(dv)} | {cell(fv)} | "
                        f"{_ratio(dv, fv, n)} |")  # fmt: skip
    return "\n".join(rows)


def _ratio(dv, fv, norm):
    if dv is None or fv is None:
        return "-"
    if norm == "footprint_csi":  # a score: compare the misses 1 - CSI
        dv, fv = 1 - dv, 1 - fv
    if max(abs(dv), abs(fv)) < ROUND_OFF:
        return "both 0"
    if fv == 0:
        return "inf"
    return f"{abs(dv) / abs(fv):.3g}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", dest="json_path", type=Path)
    ap.add_argument("--cases", default=",".join(CASES))
    ap.add_argument("--skip", default="", help="comma list of dipm,avaframe")
    ap.add_argument("--work", type=Path, help="AvaFrame work folder (default: temp)")
    ap.add_argument(
        "--reuse",
        action="store_true",
        help="score the AvaFrame results already in --work instead of running it",
    )
    args = ap.parse_args(argv)
    cases = [c for c in args.cases.split(",") if c]
    skip = set(args.skip.split(","))
    out = {"commit": git_head(), "cases": cases}
    out["dipm"] = {} if "dipm" in skip else run_dipm(cases)
    if "avaframe" in skip:
        out["avaframe"] = {"skipped": "--skip avaframe"}
    elif args.work is not None:
        out["avaframe"] = run_avaframe(cases, args.work.resolve(), args.reuse)
    else:
        with tempfile.TemporaryDirectory() as tmp:
            out["avaframe"] = run_avaframe(cases, Path(tmp))
    ava = out["avaframe"].get("cases")
    out["table"] = table(out["dipm"], ava)
    print(out["table"])
    if ava is None:
        print(out["avaframe"].get("skipped"))
    else:
        for name, r in ava.items():
            if "failed" in r:
                print(f"AvaFrame {name} failed: {r['failed']}")
    if args.json_path:
        args.json_path.parent.mkdir(parents=True, exist_ok=True)
        args.json_path.write_text(json.dumps(out, indent=2, default=float) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
