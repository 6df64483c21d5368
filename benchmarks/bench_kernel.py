"""Throughput of the DIPM step: particle-steps per second and bytes per particle.

A square hexagonal lattice of N columns (d0 = 5 m, h0 = 2 m) flows down a
25 degree plane of 10 m cells. Two figures per size and thread count:

- ``kernel``: cell list + pair interaction + motion (the numba step);
- ``component``: the whole internal step of the component, grid fields,
  footprints and tracks included.

At the size nearest 1e5 on one thread it also times the parts of the step
one by one (cell sort + pair interaction, motion, grid fields), and the JSON
(``--json``) gets a ``targets`` block: each target of the performance issue
with the figure measured, whether it is met, by what factor it is missed, and
where the time of a particle-step goes; plus the load average before and
after (the figures only mean something on an idle machine).

    python benchmarks/bench_kernel.py [--sizes 1e3,1e4,1e5,1e6] [--threads 1,2]
                                      [--steps 20] [--json FILE]
"""

import argparse
import json
import math
import os
import time

import numba
import numpy as np
from landlab import RasterModelGrid

from landlab_dipm import DepthIntegratedParticleMethod
from landlab_dipm.seeding import column_area, hex_lattice


def build(n_particles, d0=5.0, h0=2.0, dx=10.0):
    side = math.sqrt(n_particles / (2 / math.sqrt(3))) * d0
    x, y = hex_lattice(0.0, 0.0, side, side, d0)
    x, y = x[:n_particles], y[:n_particles]
    margin = 200.0
    ncols = int((x.max() + 2 * margin) // dx) + 2
    nrows = int((y.max() + 2 * margin) // dx) + 2
    grid = RasterModelGrid((nrows, ncols), xy_spacing=dx)
    z = 1e4 - grid.x_of_node * math.tan(math.radians(25.0))
    grid.add_field("topographic__elevation", z, at="node")
    parts = {
        "x": x + margin,
        "y": y + margin,
        "volume": np.full(x.size, h0 * column_area(d0)),
    }
    dipm = DepthIntegratedParticleMethod(
        grid, spacing=d0, particles=parts, track_stride=1000, track_interval=5.0
    )
    for _ in range(3):  # warm up: compile, get moving
        dipm._substep(1.0)
    return dipm


def time_steps(fn, steps):
    t0 = time.perf_counter()
    for _ in range(steps):
        fn()
    return time.perf_counter() - t0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="1e3,1e4,1e5,1e6")
    ap.add_argument(
        "--threads", default=None, help="comma list (default: 1 and all available)"
    )
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--json", dest="json_path")
    args = ap.parse_args(argv)
    sizes = [int(float(s)) for s in args.sizes.split(",")]
    threads = (
        [int(t) for t in args.threads.split(",")]
        if args.threads
        else sorted({1, numba.config.NUMBA_NUM_THREADS})
    )
    results = []
    breakdown = None
    load0 = list(os.getloadavg())
    print(
        f"{'N':>9} {'thr':>3} {'kernel p-steps/s':>17} {'component p-steps/s':>20}"
        f" {'bytes/particle':>15}"
    )
    for n in sizes:
        dipm = build(n)
        dt = 0.05
        steps = max(3, min(args.steps, int(2e7 // n)))

        def kernel_step(dipm=dipm, dt=dt):
            dipm._refresh_heights()
            _advance(dipm, dt)

        if n == min(sizes, key=lambda v: abs(math.log(v / 1e5))) and 1 in threads:
            numba.set_num_threads(1)
            kernel_step()
            parts = {
                "sort_and_interaction": dipm._refresh_heights,
                "motion": lambda d=dipm, t=dt: _advance(d, t),
                "grid_fields": dipm._record_grid,
                "whole_step": lambda d=dipm: d._substep(1.0),
            }
            n_now = int(dipm.particles.active.sum())
            breakdown = {
                key: 1e9 * time_steps(fn, steps) / (steps * n_now)
                for key, fn in parts.items()
            }
            print(
                f"ns per particle-step at {n_now}, 1 thread: "
                + ", ".join(f"{k} {v:.0f}" for k, v in breakdown.items())
            )
        for thr in threads:
            numba.set_num_threads(thr)
            kernel_step()
            tk = time_steps(kernel_step, steps)
            tc = time_steps(lambda d=dipm: d._substep(1.0), steps)
            n_active = int(dipm.particles.active.sum())
            buffers = 2 * 8 + 3 * 8  # ax, ay + cell_of, order, status
            bpp = dipm.particles.nbytes_per_particle() + buffers
            row = {
                "n_particles": n_active,
                "threads": thr,
                "particle_steps_per_s": n_active * steps / tk,
                "component_particle_steps_per_s": n_active * steps / tc,
                "bytes_per_particle": bpp,
            }
            results.append(row)
            print(
                f"{n_active:>9} {thr:>3} {row['particle_steps_per_s']:>17.3e} "
                f"{row['component_particle_steps_per_s']:>20.3e} {bpp:>15}"
            )
    base = {r["n_particles"]: r for r in results if r["threads"] == 1}
    ns = sorted(base)
    if len(ns) >= 2:
        cost = {n: 1.0 / base[n]["particle_steps_per_s"] for n in ns}
        lo = min((n for n in ns if n >= 1e4), default=ns[0])
        if lo == ns[-1]:  # one size at or above 1e4: against the smallest
            lo = ns[0]
        print(
            f"cost per particle-step, {ns[-1]} vs {lo}: {cost[ns[-1]] / cost[lo]:.2f}x"
        )
    out = {
        "load_avg_start": load0,
        "load_avg_end": list(os.getloadavg()),
        "results": results,
        "breakdown_ns_per_particle_step": breakdown,
        "targets": targets(results, breakdown),
    }
    for t in out["targets"]:
        print(
            f"target {t['target']}: {'met' if t['met'] else 'MISSED'} "
            f"({t['measured']:.3g} vs {t['limit']:.3g})"
            + (f"; short by {t['short_by']:.2f}x" if not t["met"] else "")
        )
    if args.json_path:
        with open(args.json_path, "w") as f:
            json.dump(out, f, indent=2)
    return results


def _advance(dipm, dt):
    """The motion kernel alone: one explicit step of every particle."""
    from landlab_dipm.kernels.motion import advance

    p = dipm.particles
    advance(
        p.x, p.y, p.vx, p.vy, accel=(dipm._ax, dipm._ay), h=p.h, n=p.manning_n,
        tan_icr=p.tan_icr, active=p.active, bed_gradient=dipm._grad,
        grid_geometry=dipm._geom, dt=dt, node=p.node, status=dipm._status,
    )  # fmt: skip


def _row(results, n, thr):
    rows = [r for r in results if r["threads"] == thr]
    if not rows:
        return None
    return min(rows, key=lambda r: abs(math.log(r["n_particles"] / n)))


def targets(results, breakdown=None):
    """The performance issue's targets against ``results`` (see the docstring)."""
    out = []
    one, two = _row(results, 1e5, 1), _row(results, 1e5, 2)
    if one:
        rate = one["particle_steps_per_s"]
        t = {
            "target": "kernel >= 1e7 particle-steps/s on 1 thread at 1e5",
            "n_particles": one["n_particles"],
            "measured": rate,
            "limit": 1e7,
            "met": rate >= 1e7,
            "short_by": 1e7 / rate,
        }
        if not t["met"] and breakdown:
            ns = {k: round(v, 1) for k, v in breakdown.items()}
            t["why"] = (
                f"a whole step costs {ns['whole_step']} ns per particle, "
                f"100 ns would be needed: sort + pair interaction "
                f"{ns['sort_and_interaction']} ns (about 25 candidates, 14 "
                f"neighbours within d_lim, each with a sqrt and a kernel "
                f"evaluation), motion {ns['motion']} ns (bilinear gradient "
                f"reads), grid fields {ns['grid_fields']} ns"
            )
        out.append(t)
    if one and two:
        for key, what in (
            ("particle_steps_per_s", "kernel"),
            ("component_particle_steps_per_s", "component"),
        ):
            ratio = two[key] / one[key]
            out.append(
                {
                    "target": f"{what}: 2 threads >= 1.7x 1 thread at 1e5",
                    "n_particles": one["n_particles"],
                    "measured": ratio,
                    "limit": 1.7,
                    "met": ratio >= 1.7,
                    "short_by": 1.7 / ratio,
                }
            )
    base = {r["n_particles"]: r for r in results if r["threads"] == 1}
    small = [n for n in base if n >= 1e4]
    if len(small) >= 2:
        lo, hi = min(small), max(small)
        growth = base[lo]["particle_steps_per_s"] / base[hi]["particle_steps_per_s"]
        out.append(
            {
                "target": f"cost per particle-step {hi} vs {lo} <= 1.3x",
                "measured": growth,
                "limit": 1.3,
                "met": growth <= 1.3,
                "short_by": growth / 1.3,
            }
        )
    if results:
        bpp = max(r["bytes_per_particle"] for r in results)
        out.append(
            {
                "target": "<= 300 bytes of state per particle",
                "measured": float(bpp),
                "limit": 300.0,
                "met": bpp <= 300,
                "short_by": bpp / 300.0,
            }
        )
    return out


if __name__ == "__main__":
    main()
