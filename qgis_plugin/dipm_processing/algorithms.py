"""The ``dipm:`` Processing algorithms: run, sweep, ensemble, diagnose.

Each declares its inputs and outputs as Processing parameters and runs
``runner.py`` with the Python of landlab-dipm (see ``provider.dipm_python``),
reading its progress and its result back.
"""

import json
import os
import subprocess
from pathlib import Path

from qgis.core import (
    QgsProcessingAlgorithm,
    QgsProcessingContext,
    QgsProcessingException,
    QgsProcessingOutputFile,
    QgsProcessingOutputFolder,
    QgsProcessingOutputNumber,
    QgsProcessingOutputRasterLayer,
    QgsProcessingOutputString,
    QgsProcessingParameterBoolean,
    QgsProcessingParameterFile,
    QgsProcessingParameterFolderDestination,
    QgsProcessingParameterNumber,
    QgsProcessingParameterString,
)

RUNNER = Path(__file__).resolve().with_name("runner.py")

#: Environment variables of QGIS's Python that must not reach the other one.
_PYTHON_VARIABLES = ("PYTHONPATH", "PYTHONHOME", "PYTHONSTARTUP")


def call_runner(job, payload, feedback):
    """Run ``runner.py job payload`` and return its RESULT (a dict).

    Raises QgsProcessingException with the runner's one-line error, when
    the Python cannot be started, or when the user cancels.
    """
    from .provider import PYTHON_SETTING, dipm_python

    python = dipm_python()
    if not python or not Path(python).exists():
        raise QgsProcessingException(
            f"no Python with landlab-dipm: set {PYTHON_SETTING} (Settings > "
            "Options > Processing > Providers > DIPM runout, or the "
            f"environment variable); got {python!r}"
        )
    env = {k: v for k, v in os.environ.items() if k not in _PYTHON_VARIABLES}
    cmd = [python, str(RUNNER), job, json.dumps(payload)]
    feedback.pushCommandInfo(" ".join(cmd[:3]) + " '...'")
    try:
        proc = subprocess.Popen(
            cmd,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            env=env,
        )
    except OSError as exc:
        raise QgsProcessingException(f"{python}: cannot start: {exc}") from None
    result, error, tail = None, None, []
    with proc.stdout:
        for line in proc.stdout:
            line = line.rstrip("\n")
            kind, _, text = line.partition(" ")
            if kind == "PROGRESS":
                feedback.setProgress(float(text))
            elif kind == "LOG":
                feedback.pushInfo(text)
            elif kind == "RESULT":
                result = json.loads(text)
            elif kind == "ERROR":
                error = text
            elif line.strip():
                tail = (tail + [line])[-20:]
                feedback.pushConsoleInfo(line)
            if feedback.isCanceled():
                proc.terminate()
                proc.wait()
                raise QgsProcessingException(f"dipm {job}: canceled")
    code = proc.wait()
    if code != 0 or result is None:
        why = error or (tail[-1] if tail else f"exit code {code}")
        raise QgsProcessingException(f"dipm {job}: {why}")
    return result


def _load_on_completion(context, path, name):
    """Ask QGIS to add a raster to the project when the algorithm ends."""
    project = context.project()
    if project is None or not Path(path).is_file():
        return
    details = QgsProcessingContext.LayerDetails(name, project, name)
    context.addLayerToLoadOnCompletion(str(path), details)


def _effects(text):
    return [s.strip() for s in (text or "").split(";") if s.strip()]


class _DipmAlgorithm(QgsProcessingAlgorithm):
    """What the four algorithms share: group, the area and workers inputs."""

    def group(self):
        return "Runout"

    def groupId(self):  # noqa: N802 - QGIS's name
        return "runout"

    def createInstance(self):  # noqa: N802 - QGIS's name
        return type(self)()

    def add_area(self):
        self.addParameter(
            QgsProcessingParameterFile(
                "AREA",
                "Study-area folder (area.toml, DEM, failures, observed area)",
                behavior=QgsProcessingParameterFile.Folder,
            )
        )

    def add_effects(self):
        self.addParameter(
            QgsProcessingParameterString(
                "EFFECTS",
                "Effects in every run (NAME[:param=value,...], separated by ;)",
                optional=True,
            )
        )

    def add_workers(self):
        p = QgsProcessingParameterNumber(
            "WORKERS",
            "Dask worker processes (0: run one after another in one process)",
            type=QgsProcessingParameterNumber.Integer,
            defaultValue=0,
            minValue=0,
        )
        self.addParameter(p)

    def area(self, parameters, context):
        folder = self.parameterAsFile(parameters, "AREA", context)
        if not folder or not Path(folder).is_dir():
            raise QgsProcessingException(f"AREA {folder!r}: is not a folder")
        return str(Path(folder).resolve())


class RunArea(_DipmAlgorithm):
    """dipm:runarea: one area end to end (as pipelines/run_area.py)."""

    def name(self):
        return "runarea"

    def displayName(self):  # noqa: N802 - QGIS's name
        return "Run an area"

    def shortHelpString(self):  # noqa: N802 - QGIS's name
        return (
            "Runs the DIPM on a study area at one (n, i_cr) and writes its "
            "GeoTIFFs (max flow depth, speed, deposit, affected area, error "
            "classes, each with a QGIS style), results.gpkg, scores.json and "
            "map.png into OUTPUT."
        )

    def initAlgorithm(self, config=None):  # noqa: N802 - QGIS's name
        self.add_area()
        self.addParameter(
            QgsProcessingParameterNumber(
                "MANNING_N",
                "Manning's n (s m^-1/3)",
                type=QgsProcessingParameterNumber.Double,
                defaultValue=0.1,
                minValue=1e-6,
            )
        )
        self.addParameter(
            QgsProcessingParameterNumber(
                "CRITICAL_ANGLE",
                "Critical deposition angle i_cr (degrees)",
                type=QgsProcessingParameterNumber.Double,
                defaultValue=6.0,
                minValue=0.0,
                maxValue=89.9,
            )
        )
        self.add_effects()
        self.addParameter(
            QgsProcessingParameterFolderDestination("OUTPUT", "Output folder")
        )
        for key, label in (
            ("AFFECTED", "Simulated affected area"),
            ("ERROR_CLASSES", "Error classes (TP, FP, FN, TN)"),
            ("MAX_FLOW_DEPTH", "Maximum flow depth"),
            ("DEPOSIT_THICKNESS", "Deposit thickness"),
        ):
            self.addOutput(QgsProcessingOutputRasterLayer(key, label))
        self.addOutput(QgsProcessingOutputFile("RESULTS", "results.gpkg"))
        self.addOutput(QgsProcessingOutputFile("SCORES", "scores.json"))
        self.addOutput(QgsProcessingOutputNumber("ACCURACY_INDEX", "Accuracy index"))

    def processAlgorithm(self, parameters, context, feedback):  # noqa: N802
        out = self.parameterAsString(parameters, "OUTPUT", context)
        payload = {
            "area": self.area(parameters, context),
            "manning_n": self.parameterAsDouble(parameters, "MANNING_N", context),
            "critical_angle_deg": self.parameterAsDouble(
                parameters, "CRITICAL_ANGLE", context
            ),
            "effects": _effects(self.parameterAsString(parameters, "EFFECTS", context)),
            "out": out,
        }
        result = call_runner("run", payload, feedback)
        folder = Path(result["out"])
        outputs = {"OUTPUT": str(folder), "ACCURACY_INDEX": result["accuracy_index"]}
        for key in ("AFFECTED", "ERROR_CLASSES", "MAX_FLOW_DEPTH", "DEPOSIT_THICKNESS"):
            path = folder / f"{key.lower()}.tif"
            outputs[key] = str(path) if path.is_file() else None
            _load_on_completion(context, path, f"{result['area']} {key.lower()}")
        outputs["RESULTS"] = str(folder / "results.gpkg")
        outputs["SCORES"] = str(folder / "scores.json")
        return outputs


def _probability_outputs(alg):
    alg.addOutput(QgsProcessingOutputFolder("FOLDER", "The area's results folder"))
    alg.addOutput(
        QgsProcessingOutputRasterLayer("REACH_PROBABILITY", "Reach probability")
    )
    alg.addOutput(
        QgsProcessingOutputRasterLayer("DEPOSIT_PROBABILITY", "Deposit probability")
    )
    alg.addOutput(QgsProcessingOutputFile("PROBABILITY_JSON", "probability.json"))
    alg.addOutput(QgsProcessingOutputNumber("AUROC", "AUROC of the reach probability"))
    alg.addOutput(QgsProcessingOutputFolder("BEST_FOLDER", "The best run's folder"))


def _probability_results(result, outputs, context):
    outputs["FOLDER"] = result["folder"]
    p = result.get("probability")
    for key in ("REACH_PROBABILITY", "DEPOSIT_PROBABILITY", "PROBABILITY_JSON"):
        outputs[key] = None
    outputs["AUROC"] = None
    if p:
        folder = Path(p["folder"])
        outputs["REACH_PROBABILITY"] = str(folder / "reach_probability.tif")
        outputs["DEPOSIT_PROBABILITY"] = str(folder / "deposit_probability.tif")
        outputs["PROBABILITY_JSON"] = str(folder / "probability.json")
        outputs["AUROC"] = (p.get("auroc") or {}).get("reached")
        _load_on_completion(
            context, folder / "reach_probability.tif", f"{result['area']} reach"
        )
    outputs["BEST_FOLDER"] = (result.get("best") or {}).get("folder")
    return outputs


class _BestFlag:
    def add_best(self):
        self.addParameter(
            QgsProcessingParameterBoolean(
                "BEST",
                "Write the best run's full output folder (best/)",
                defaultValue=False,
            )
        )


class SweepArea(_BestFlag, _DipmAlgorithm):
    """dipm:sweep: the (n, i_cr) grid, calibration and probability maps."""

    def name(self):
        return "sweep"

    def displayName(self):  # noqa: N802 - QGIS's name
        return "Sweep and calibrate (n, i_cr)"

    def shortHelpString(self):  # noqa: N802 - QGIS's name
        return (
            "Runs a grid of Manning's n and i_cr (lo:hi:count or a,b,c), "
            "cached, and writes sweep.csv, sweep.png and calibration.json "
            "into OUTPUT/<area>/; with 'probability maps', the fraction of the "
            "near-best runs (within MARGIN points of the best) that reach "
            "and that deposit on each cell, and its AUROC."
        )

    def initAlgorithm(self, config=None):  # noqa: N802 - QGIS's name
        self.add_area()
        self.addParameter(
            QgsProcessingParameterString(
                "MANNING_N", "Manning's n values", defaultValue="0.03:0.3:8"
            )
        )
        self.addParameter(
            QgsProcessingParameterString(
                "CRITICAL_ANGLE", "i_cr values (degrees)", defaultValue="2:12:6"
            )
        )
        self.add_effects()
        self.addParameter(
            QgsProcessingParameterBoolean(
                "SEARCH", "Successive refinement instead of the whole grid", False
            )
        )
        self.addParameter(
            QgsProcessingParameterBoolean("PROBABILITY", "Probability maps", True)
        )
        self.addParameter(
            QgsProcessingParameterNumber(
                "MARGIN",
                "Near-best margin (accuracy points)",
                type=QgsProcessingParameterNumber.Double,
                defaultValue=2.0,
                minValue=0.0,
            )
        )
        self.add_best()
        self.add_workers()
        self.addParameter(
            QgsProcessingParameterFolderDestination("OUTPUT", "Output folder")
        )
        _probability_outputs(self)
        self.addOutput(QgsProcessingOutputFile("CALIBRATION", "calibration.json"))
        for key, label in (
            ("BEST_MANNING_N", "Best n"),
            ("BEST_CRITICAL_ANGLE", "Best i_cr"),
            ("BEST_ACCURACY", "Best accuracy index"),
        ):
            self.addOutput(QgsProcessingOutputNumber(key, label))

    def processAlgorithm(self, parameters, context, feedback):  # noqa: N802
        out = self.parameterAsString(parameters, "OUTPUT", context)
        payload = {
            "area": self.area(parameters, context),
            "manning_n": self.parameterAsString(parameters, "MANNING_N", context),
            "critical_angle_deg": self.parameterAsString(
                parameters, "CRITICAL_ANGLE", context
            ),
            "effects": _effects(self.parameterAsString(parameters, "EFFECTS", context)),
            "search": self.parameterAsBool(parameters, "SEARCH", context),
            "probability": self.parameterAsBool(parameters, "PROBABILITY", context),
            "margin": self.parameterAsDouble(parameters, "MARGIN", context),
            "best": self.parameterAsBool(parameters, "BEST", context),
            "workers": self.parameterAsInt(parameters, "WORKERS", context),
            "out": out,
        }
        result = call_runner("sweep", payload, feedback)
        outputs = _probability_results(result, {"OUTPUT": out}, context)
        best = result["best_point"]
        outputs["CALIBRATION"] = str(Path(result["folder"]) / "calibration.json")
        outputs["BEST_MANNING_N"] = best["manning_n"]
        outputs["BEST_CRITICAL_ANGLE"] = best["critical_angle_deg"]
        outputs["BEST_ACCURACY"] = best["accuracy_index"]
        return outputs


class EnsembleArea(_BestFlag, _DipmAlgorithm):
    """dipm:ensemble: a Latin-hypercube ensemble and its probability maps."""

    def name(self):
        return "ensemble"

    def displayName(self):  # noqa: N802 - QGIS's name
        return "Probability maps of an ensemble"

    def shortHelpString(self):  # noqa: N802 - QGIS's name
        return (
            "Draws RUNS parameter sets over the RANGES (name=lo:hi, comma "
            "separated; model parameters such as manning_n, "
            "critical_angle_deg, or effect parameters NAME.PARAM) by a Latin "
            "hypercube (SEED), runs them, cached, and writes the fraction of "
            "runs that reach and that deposit on each cell, with its AUROC "
            "against the observed area, into OUTPUT/<area>/probability/."
        )

    def initAlgorithm(self, config=None):  # noqa: N802 - QGIS's name
        self.add_area()
        self.addParameter(
            QgsProcessingParameterString(
                "RANGES",
                "Parameter ranges",
                defaultValue="manning_n=0.05:0.2,critical_angle_deg=4:10",
            )
        )
        self.addParameter(
            QgsProcessingParameterNumber(
                "RUNS",
                "Runs",
                type=QgsProcessingParameterNumber.Integer,
                defaultValue=32,
                minValue=1,
            )
        )
        self.addParameter(
            QgsProcessingParameterNumber(
                "SEED",
                "Seed of the design",
                type=QgsProcessingParameterNumber.Integer,
                defaultValue=20,
            )
        )
        self.add_effects()
        self.add_best()
        self.add_workers()
        self.addParameter(
            QgsProcessingParameterFolderDestination("OUTPUT", "Output folder")
        )
        _probability_outputs(self)
        self.addOutput(QgsProcessingOutputFile("ENSEMBLE_CSV", "ensemble.csv"))

    def processAlgorithm(self, parameters, context, feedback):  # noqa: N802
        out = self.parameterAsString(parameters, "OUTPUT", context)
        payload = {
            "area": self.area(parameters, context),
            "ranges": self.parameterAsString(parameters, "RANGES", context),
            "runs": self.parameterAsInt(parameters, "RUNS", context),
            "seed": self.parameterAsInt(parameters, "SEED", context),
            "effects": _effects(self.parameterAsString(parameters, "EFFECTS", context)),
            "best": self.parameterAsBool(parameters, "BEST", context),
            "workers": self.parameterAsInt(parameters, "WORKERS", context),
            "out": out,
        }
        result = call_runner("ensemble", payload, feedback)
        outputs = _probability_results(result, {"OUTPUT": out}, context)
        outputs["ENSEMBLE_CSV"] = str(Path(result["folder"]) / "ensemble.csv")
        return outputs


class DiagnoseArea(_DipmAlgorithm):
    """dipm:diagnose: where the calibrated model fails and which effect is
    missing (as pipelines/diagnose_area.py)."""

    def name(self):
        return "diagnose"

    def displayName(self):  # noqa: N802 - QGIS's name
        return "Diagnose an area"

    def shortHelpString(self):  # noqa: N802 - QGIS's name
        return (
            "Calibrates the baseline, maps its errors, sets them against every "
            "covariate and fits every built-in effect, scored by "
            "cross-validation over failures, within MINUTES. Writes "
            "diagnosis.md, diagnosis.json, the figures and patches.gpkg into "
            "OUTPUT (runs cached in OUTPUT/cache)."
        )

    def initAlgorithm(self, config=None):  # noqa: N802 - QGIS's name
        self.add_area()
        self.addParameter(
            QgsProcessingParameterNumber(
                "FOLDS",
                "Folds over failures",
                type=QgsProcessingParameterNumber.Integer,
                defaultValue=5,
                minValue=2,
            )
        )
        self.addParameter(
            QgsProcessingParameterNumber(
                "MINUTES",
                "Time budget (minutes)",
                type=QgsProcessingParameterNumber.Double,
                defaultValue=8.5,
                minValue=0.05,
            )
        )
        self.add_workers()
        self.addParameter(
            QgsProcessingParameterFolderDestination("OUTPUT", "Output folder")
        )
        self.addOutput(QgsProcessingOutputFile("REPORT", "diagnosis.md"))
        self.addOutput(QgsProcessingOutputFile("DIAGNOSIS_JSON", "diagnosis.json"))
        self.addOutput(QgsProcessingOutputString("VERDICT", "Verdict"))
        self.addOutput(
            QgsProcessingOutputNumber("BASELINE_ACCURACY", "Baseline accuracy index")
        )

    def processAlgorithm(self, parameters, context, feedback):  # noqa: N802
        out = self.parameterAsString(parameters, "OUTPUT", context)
        payload = {
            "area": self.area(parameters, context),
            "folds": self.parameterAsInt(parameters, "FOLDS", context),
            "minutes": self.parameterAsDouble(parameters, "MINUTES", context),
            "workers": self.parameterAsInt(parameters, "WORKERS", context),
            "out": out,
        }
        result = call_runner("diagnose", payload, feedback)
        return {
            "OUTPUT": out,
            "REPORT": str(Path(out) / "diagnosis.md"),
            "DIAGNOSIS_JSON": str(Path(out) / "diagnosis.json"),
            "VERDICT": result["verdict"],
            "BASELINE_ACCURACY": result["baseline_accuracy"],
        }
