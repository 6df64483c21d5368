"""The Mt. St. Helens 2021 area with a covariate read off its DEM of difference.

    python docs/scripts/make_mtsthelens_dod_area.py [--out outputs/mtsthelens_2021_dod]

Copies ``data_samples/mtsthelens_2021`` and adds ``scour_depth`` (m): the
erosion the DEM of difference measured along the path, ``max(0, -DoD)``
outside the source polygon, 0 elsewhere, declared in ``area.toml`` as a
continuous covariate in metres (an erodible depth for ``bed_entrainment``).

This is a back-analysis layer, not a predictor: it is a measurement of the
same event, so it says where the flow went. docs/discovery.md reports what
the diagnosis and the comparison make of it.
"""

import argparse
import shutil
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]


def make(out):
    from landlab_dipm.io import load_area
    from landlab_dipm.io.raster import read_raster_on
    from landlab_dipm.io.writers import OutputFolder, write_geotiff

    src = ROOT / "data_samples" / "mtsthelens_2021"
    area = load_area(src)
    dod = read_raster_on(
        src / "measured" / "dem_of_difference.tif",
        area.geo,
        kind="continuous",
        label="measured/dem_of_difference.tif",
    )
    scour = np.where(np.nan_to_num(dod) < 0.0, -np.nan_to_num(dod), 0.0)
    scour[area.failure_ids_at_node >= 0] = 0.0
    with OutputFolder(out, content="area") as work:
        work = Path(work)
        for name in ("dem.tif", "failures.gpkg", "observed.gpkg", "SOURCE.md"):
            shutil.copy2(src / name, work / name)
        (work / "covariates").mkdir()
        write_geotiff(work / "covariates" / "scour_depth.tif", scour, area.geo)
        toml = (src / "area.toml").read_text(encoding="utf-8")
        toml = toml.replace(
            'observed = "observed.gpkg"\n',
            'observed = "observed.gpkg"\n'
            'covariates = { scour_depth = "covariates/scour_depth.tif" }\n',
        )
        toml = toml.replace('name = "mtsthelens_2021"', 'name = "mtsthelens_2021_dod"')
        toml += '\n[covariates.scour_depth]\nkind = "continuous"\nunits = "m"\n'
        (work / "area.toml").write_text(toml, encoding="utf-8")
    cells = int((scour > 0).sum())
    print(
        f"{out}: scour_depth on {cells} cells, {scour.sum() * area.geo.dx**2:.0f} m3 "
        f"(max {scour.max():.2f} m)"
    )
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--out", type=Path, default=ROOT / "outputs" / "mtsthelens_2021_dod"
    )
    make(ap.parse_args(argv).out)


if __name__ == "__main__":
    sys.exit(main())
