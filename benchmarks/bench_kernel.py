"""Throughput of the DIPM step: particle-steps per second and bytes per column.

A square hexagonal lattice of N columns (d0 = 5 m, h0 = 2 m) flows down a
25 degree plane of 10 m cells. Per size and thread count, in one run and on
the same state, interleaved (best of three), so that the ratios hold however
fast the machine is at the moment:

- ``kernel``: the numba step, neighbour-list upkeep (the displacement test
  and, when due, the cell sort, reorder and list rebuild) + pair interaction
  + motion;
- ``frozen``: the same step as it was before issue 17
  (``benchmarks/frozen_step.py``: cell sort and reorder every step, every
  pair evaluated twice);
- ``component``: the whole internal step of the component, time step,
  grid fields, footprints and tracks included;
- ``reference`` (1 thread, near 1e5): the numpy + cKDTree step of
  ``reference_numpy.py`` on the same columns;
- bytes per column: every array the component holds that grows with the
  particle count (state, reorder spares, buffers, neighbour list, halos);
- neighbour-list rebuilds per component step.

At the size nearest 1e5 on one thread it also times the parts of the step
one by one, and the JSON (``--json``) gets a ``targets`` block: each target
of issue 17 as a ratio measured in this run, whether it is ``met``, by what
factor it is missed (``short_by``) and, for a missed kernel target, ``why``
(where a particle-step's nanoseconds go); plus the load average before and
after.

    python benchmarks/bench_kernel.py [--sizes 1e3,1e4,1e5,1e6] [--threads 1,2]
                                      [--steps 20] [--no-reference] [--json FILE]
"""

import argparse
import json
import math
import os
import sys
import time

import numba
import numpy as np
from landlab import RasterModelGrid

from landlab_dipm import DepthIntegratedParticleMethod

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from frozen_step import FrozenStep  # noqa: E402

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


def best_rate(fn, n, steps, repeat=3):
    """Particle-steps per second of ``fn``: the best of ``repeat`` timings."""
    return max(n * steps / time_steps(fn, steps) for _ in range(repeat))


def bytes_per_column(dipm):
    """Bytes the component holds per column: state, spares and step buffers.

    Everything sized by the particle count: the particle arrays and the
    spares their reorder swaps with, the interaction and sort buffers, the
    reference positions, the resting flags (held ones and their streaks, the
    list's pruned and found-back flags and pairs) and the neighbour list with
    its halos.
    """
    p = dipm.particles
    arrays = list(p.arrays.values()) + list(p.__dict__.get("_spare", {}).values())
    arrays += [dipm._ax, dipm._ay, dipm._cell_of, dipm._cell_sorted, dipm._order]
    arrays += [dipm._status, dipm._x_ref, dipm._y_ref, *dipm._halo]
    arrays += [dipm._f_spare, dipm._frozen, dipm._moving, dipm._rested]
    arrays += [dipm._held, dipm._streak, dipm._streak_spare]
    arrays += [dipm._pruned, dipm._listed, *dipm._extra]
    if dipm._pairs is not None:
        arrays += [dipm._pairs.start, dipm._pairs.nbr]
    return sum(a.nbytes for a in arrays) / p.size


def reference_rate(dipm, steps=3):
    """Particle-steps/s of the numpy + cKDTree reference on ``dipm``'s state."""
    import reference_numpy as ref

    p = dipm.particles
    a = p.active
    model = ref.ReferenceModel(
        dipm.grid.at_node["topographic__elevation"], dipm._geom, p.x[a], p.y[a],
        p.volume[a], p.h0[a], d0=dipm.spacing,
    )  # fmt: skip
    model.state["vx"][:] = p.vx[a]
    model.state["vy"][:] = p.vy[a]
    model.step(0.05)
    return best_rate(lambda: model.step(0.05), int(a.sum()), steps, repeat=2)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="1e3,1e4,1e5,1e6")
    ap.add_argument(
        "--threads", default=None, help="comma list (default: 1 and all available)"
    )
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument(
        "--no-reference", action="store_true", help="skip the numpy reference"
    )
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
        f"{'N':>9} {'thr':>3} {'kernel':>10} {'frozen':>10} {'component':>10}"
        f" {'reference':>10} {'B/column':>9} {'rebuilds/step':>13}"
        "   (particle-steps/s)"
    )
    near_1e5 = min(sizes, key=lambda v: abs(math.log(v / 1e5)))
    for n in sizes:
        dipm = build(n)
        dt = 0.05
        steps = max(3, min(args.steps, int(2e7 // n)))

        def kernel_step(dipm=dipm, dt=dt):
            dipm._refresh_heights()
            _advance(dipm, dt)

        frozen = FrozenStep(dipm)

        def frozen_step(frozen=frozen, dt=dt):
            frozen.step(dt)

        frozen_step()  # compile (or load from the cache) before any timing
        if n == near_1e5 and 1 in threads:
            numba.set_num_threads(1)
            kernel_step()
            parts = {
                "interaction_and_list_upkeep": dipm._refresh_heights,
                "list_rebuild_with_cell_sort": dipm._rebuild_pairs,
                "motion": lambda d=dipm, t=dt: _advance(d, t),
                "grid_fields": dipm._record_grid,
                "whole_step": lambda d=dipm: d._substep(1.0),
                "frozen_step": frozen_step,
                "frozen_sort_and_interaction": frozen.sort_and_interaction,
                "frozen_motion": lambda f=frozen, t=dt: f.motion(t),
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
            frozen.step(dt)
            n_active = int(dipm.particles.active.sum())
            # interleaved, best of three, so a slow spell hits both alike
            rk = rf = rc = 0.0
            b0, s0 = dipm.neighbour_rebuilds, dipm.n_steps
            for _ in range(3):
                rf = max(rf, best_rate(frozen_step, n_active, steps, 1))
                rk = max(rk, best_rate(kernel_step, n_active, steps, 1))
                rc = max(
                    rc, best_rate(lambda d=dipm: d._substep(1.0), n_active, steps, 1)
                )
            row = {
                "n_particles": n_active,
                "threads": thr,
                "particle_steps_per_s": rk,
                "frozen_particle_steps_per_s": rf,
                "component_particle_steps_per_s": rc,
                "bytes_per_particle": bytes_per_column(dipm),
                "rebuilds_per_component_step": (dipm.neighbour_rebuilds - b0)
                / max(1, dipm.n_steps - s0),
            }
            if thr == 1 and n == near_1e5 and not args.no_reference:
                row["reference_particle_steps_per_s"] = reference_rate(dipm)
            results.append(row)
            ref_txt = (
                f"{row['reference_particle_steps_per_s']:>10.3e}"
                if "reference_particle_steps_per_s" in row
                else f"{'-':>10}"
            )
            print(
                f"{n_active:>9} {thr:>3} {rk:>10.3e} {rf:>10.3e} {rc:>10.3e} "
                f"{ref_txt} {row['bytes_per_particle']:>9.0f} "
                f"{row['rebuilds_per_component_step']:>13.3f}"
            )
        del dipm, frozen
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
        grid_geometry=dipm._geom, dt=dt, has_nodata=dipm._grad_has_nan,
        node=p.node, status=dipm._status,
    )  # fmt: skip


def _row(results, n, thr):
    rows = [r for r in results if r["threads"] == thr]
    if not rows:
        return None
    return min(rows, key=lambda r: abs(math.log(r["n_particles"] / n)))


def _target(name, measured, limit, *, at_least=True, **extra):
    met = measured >= limit if at_least else measured <= limit
    short = limit / measured if at_least else measured / limit
    return {"target": name, "measured": measured, "limit": limit, "met": bool(met),
            "short_by": short, **extra}  # fmt: skip


def targets(results, breakdown=None):
    """Issue 17's targets against ``results``: ratios measured in one run."""
    out = []
    one, two = _row(results, 1e5, 1), _row(results, 1e5, 2)
    if one:
        n1 = {"n_particles": one["n_particles"]}
        ratio = one["particle_steps_per_s"] / one["frozen_particle_steps_per_s"]
        t = _target("kernel >= 2x the frozen step, 1 thread at 1e5", ratio, 2.0, **n1)
        if not t["met"] and breakdown:
            ns = {k: round(v, 1) for k, v in breakdown.items()}
            t["interaction_ratio"] = (
                ns["frozen_sort_and_interaction"] / ns["interaction_and_list_upkeep"]
            )
            t["motion_ratio"] = ns["frozen_motion"] / ns["motion"]
            t["why"] = (
                f"ns per particle-step: frozen step {ns['frozen_step']} "
                f"(sort + interaction {ns['frozen_sort_and_interaction']}, motion "
                f"{ns['frozen_motion']}); now interaction "
                f"{ns['interaction_and_list_upkeep']} "
                f"({t['interaction_ratio']:.2f}x faster: each pair once, but the "
                f"partners read through the list and their shares written back, "
                f"not vectorised), motion {ns['motion']} "
                f"({t['motion_ratio']:.2f}x faster: the same work per column); "
                f"a list rebuild, {ns['list_rebuild_with_cell_sort']}, is paid "
                f"once per "
                f"{1 / max(one['rebuilds_per_component_step'], 1e-9):.0f} steps; "
                f"grid fields {ns['grid_fields']}"
            )
        out.append(t)
        if "reference_particle_steps_per_s" in one:
            ratio = one["particle_steps_per_s"] / one["reference_particle_steps_per_s"]
            out.append(
                _target(
                    "kernel >= 20x the numpy + cKDTree reference, 1 thread at 1e5",
                    ratio,
                    20.0,
                    **n1,
                )  # fmt: skip
            )
        ratio = one["particle_steps_per_s"] / one["component_particle_steps_per_s"]
        out.append(
            _target(
                "component's whole step within 1.3x of the kernel, 1 thread at 1e5",
                ratio,
                1.3,
                at_least=False,
                **n1,
            )  # fmt: skip
        )
    for n in (1e5, 1e6):
        one, two = _row(results, n, 1), _row(results, n, 2)
        if not (one and two) or abs(math.log(one["n_particles"] / n)) > 1.0:
            continue
        for key, what in (
            ("particle_steps_per_s", "kernel"),
            ("component_particle_steps_per_s", "component"),
        ):
            out.append(
                _target(
                    f"{what}: 2 threads >= 1.8x 1 thread at {n:.0e}",
                    two[key] / one[key],
                    1.8,
                    n_particles=one["n_particles"],
                )  # fmt: skip
            )
    base = {r["n_particles"]: r for r in results if r["threads"] == 1}
    small = [n for n in base if n >= 0.5e4]
    if len(small) >= 2:
        lo, hi = min(small), max(small)
        growth = base[lo]["particle_steps_per_s"] / base[hi]["particle_steps_per_s"]
        out.append(
            _target(
                f"kernel cost per particle-step {hi} vs {lo} <= 1.3x",
                growth,
                1.3,
                at_least=False,
            )  # fmt: skip
        )
    if results:
        bpp = max(r["bytes_per_particle"] for r in results)
        out.append(_target("<= 300 bytes per column", bpp, 300.0, at_least=False))
    return out


if __name__ == "__main__":
    main()
