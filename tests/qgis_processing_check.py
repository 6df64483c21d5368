"""Run the dipm Processing algorithms headless in QGIS: PyQGIS only.

Run by the *system* Python that has PyQGIS (Debian's python3-qgis):

    QT_QPA_PLATFORM=offscreen DIPM_PYTHON=.venv/bin/python \\
        /usr/bin/python3 tests/qgis_processing_check.py JOBS.json

JOBS.json is a list of ``{"algorithm": "dipm:runarea", "parameters": {...}}``
(with ``"cancel_at_progress": true``, the job is canceled at its first
progress report).
The plugin is loaded from qgis_plugin/ as QGIS loads it (``classFactory``),
its provider registered, and every job run with ``processing.run``. Prints a
JSON summary: the provider's algorithms with their declared parameters and
outputs, and per job either its ``outputs`` or its ``error`` (the message of
the QgsProcessingException). Exits non-zero, with Python's traceback, when
QGIS or the plugin cannot start.
"""

import json
import os
import sys
from pathlib import Path

PLUGINS = Path(__file__).resolve().parents[1] / "qgis_plugin"


def describe(registry):
    provider = registry.providerById("dipm")
    out = {}
    for alg in provider.algorithms():
        out[alg.id()] = {
            "name": alg.displayName(),
            "parameters": {p.name(): p.type() for p in alg.parameterDefinitions()},
            "outputs": {o.name(): o.type() for o in alg.outputDefinitions()},
        }
    return out


def main(argv):
    jobs = json.loads(Path(argv[0]).read_text())
    from qgis.core import (
        QgsApplication,
        QgsProcessingException,
        QgsProcessingFeedback,
    )

    QgsApplication.setPrefixPath("/usr", True)
    app = QgsApplication([], False)
    app.initQgis()
    sys.path.append("/usr/share/qgis/python/plugins")
    import processing
    from processing.core.Processing import Processing

    Processing.initialize()
    sys.path.insert(0, str(PLUGINS))
    import dipm_processing

    plugin = dipm_processing.classFactory(None)
    plugin.initProcessing()
    summary = {"algorithms": describe(QgsApplication.processingRegistry()), "jobs": []}
    from dipm_processing.provider import dipm_python

    given = os.environ.pop("DIPM_PYTHON", None)
    summary["python_without_setting"] = dipm_python()
    if given is not None:
        os.environ["DIPM_PYTHON"] = given
    summary["python"] = dipm_python()
    for job in jobs:
        feedback = QgsProcessingFeedback()
        progress = []
        feedback.progressChanged.connect(progress.append)
        if job.get("cancel_at_progress"):
            # the user presses Cancel as soon as the first run is done
            feedback.progressChanged.connect(lambda p, f=feedback: p > 0 and f.cancel())
        try:
            outputs = processing.run(
                job["algorithm"], job["parameters"], feedback=feedback
            )
            summary["jobs"].append(
                {"outputs": {k: v for k, v in outputs.items()}, "progress": progress}
            )
        except QgsProcessingException as exc:
            summary["jobs"].append({"error": str(exc), "progress": progress})
    plugin.unload()
    print(json.dumps(summary, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
