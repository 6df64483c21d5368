"""The ``dipm`` Processing provider and its one setting: the Python to run."""

import os
import shutil
from pathlib import Path

from qgis.core import QgsProcessingProvider

from .algorithms import DiagnoseArea, EnsembleArea, RunArea, SweepArea

#: Processing setting (and environment variable) naming the Python interpreter
#: where landlab-dipm is installed.
PYTHON_SETTING = "DIPM_PYTHON"


def checkout_python():
    """``.venv/bin/python`` of the checkout the plugin folder is linked from,
    or ``None`` (plugin copied elsewhere, or no venv there)."""
    root = Path(__file__).resolve().parents[2]
    python = root / ".venv" / "bin" / "python"
    ok = python.exists() and (root / "landlab_dipm").is_dir()
    return str(python) if ok else None


def dipm_python():
    """The Python with landlab-dipm: the setting, else ``$DIPM_PYTHON``, else
    the checkout's ``.venv`` (the plugin linked from a checkout), else
    ``python3`` on the PATH."""
    try:
        from processing.core.ProcessingConfig import ProcessingConfig

        value = ProcessingConfig.getSetting(PYTHON_SETTING)
    except Exception:  # noqa: BLE001 - no settings outside a full QGIS
        value = None
    return (
        value
        or os.environ.get(PYTHON_SETTING)
        or checkout_python()
        or shutil.which("python3")
        or ""
    )


class DipmProvider(QgsProcessingProvider):
    """Algorithms ``dipm:runarea``, ``dipm:sweep``, ``dipm:ensemble``,
    ``dipm:diagnose``."""

    def id(self):
        return "dipm"

    def name(self):
        return "DIPM runout"

    def longName(self):  # noqa: N802 - QGIS's name
        return "DIPM landslide runout (landlab-dipm)"

    def load(self):
        try:
            from processing.core.ProcessingConfig import ProcessingConfig, Setting

            ProcessingConfig.settingIcons[self.name()] = self.icon()
            ProcessingConfig.addSetting(
                Setting(
                    self.name(),
                    PYTHON_SETTING,
                    "Python with landlab-dipm (e.g. the .venv/bin/python of "
                    "the checkout)",
                    os.environ.get(PYTHON_SETTING, ""),
                    valuetype=Setting.FILE,
                )
            )
            ProcessingConfig.readSettings()
        except Exception:  # noqa: BLE001 - settings are optional
            pass
        self.refreshAlgorithms()
        return True

    def unload(self):
        try:
            from processing.core.ProcessingConfig import ProcessingConfig

            ProcessingConfig.removeSetting(PYTHON_SETTING)
        except Exception:  # noqa: BLE001
            pass

    def loadAlgorithms(self):  # noqa: N802 - QGIS's name
        for alg in (RunArea(), SweepArea(), EnsembleArea(), DiagnoseArea()):
            self.addAlgorithm(alg)
