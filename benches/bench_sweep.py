"""Benchmark: a parameter sweep of the paper case, sweep() against a loop of ensemble() calls.

The paper's study widened: 4 offsets (0, 10, 20, 30 mm) x 2 loads (50, 100 kN) x 25
realisations, each 0.11 s at dt = 2 us (55,000 RK4 steps) of CORRUGATED_140 roughness at
140 km/h. The competitor is what a user would write without sweep(): a Python loop over the grid
calling ``wheelrail.ensemble(25, ...)`` at each point with every core (the kernel's threads),
each point seeded as sweep() seeds it, so both do exactly the same realisations (checked: the
statistics are compared bit for bit). The two run interleaved (A B A B ...) so drift in the
machine's load hits both alike; printed: min / median / max wall time, realisations per second,
ns per RK4 step per realisation, and the ratio of the medians.

The difference is scheduling only: the loop waits at the end of every point for its slowest
realisation, while sweep() keeps the next points' chunks queued on the same pool. The machine is
shared: the load average before and after is printed.

Run: ``python benches/bench_sweep.py [--n 25] [--repeats 5] [--workers N]``.
"""

from __future__ import annotations

import argparse
import itertools
import os
import time

import numpy as np

import wheelrail
from wheelrail.studies.montecarlo import STATISTICS

DT = 2e-6
DURATION = 0.11
STEPS = round(DURATION / DT)
GRID = {"offset": [0.0, 0.01, 0.02, 0.03], "load": [50e3, 100e3]}


def with_sweep(n, seed, workers):
    return wheelrail.sweep(GRID, n, seed=seed, duration=DURATION, dt=DT, workers=workers)


def with_loop(n, seeds, workers):
    out = {}
    for offset, load in itertools.product(GRID["offset"], GRID["load"]):
        out[offset, load] = wheelrail.ensemble(
            n,
            seed=seeds[offset, load],
            offset=offset,
            load=load,
            duration=DURATION,
            dt=DT,
            workers=workers,
        )
    return out


def report(label, seconds, total):
    s = np.asarray(seconds)
    print(
        f"{label:<28s} min {s.min():6.2f} s  median {np.median(s):6.2f} s  max {s.max():6.2f} s"
        f"  | {total / np.median(s):6.1f} realisations/s, "
        f"{1e9 * np.median(s) / (total * STEPS):6.1f} ns/step/realisation wall"
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=25)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--workers", type=int, default=len(os.sched_getaffinity(0)))
    args = parser.parse_args()
    points = len(GRID["offset"]) * len(GRID["load"])
    total = points * args.n
    print(
        f"grid {len(GRID['offset'])} offsets x {len(GRID['load'])} loads x {args.n} realisations "
        f"= {total} runs of {STEPS} steps; workers {args.workers}"
    )
    print("load average before: {:.2f} {:.2f} {:.2f}".format(*os.getloadavg()))
    wheelrail.sweep({"offset": [0.01]}, 2, seed=0, duration=0.02, settle=0.005)  # warm-up

    a, b = [], []
    for r in range(args.repeats):
        start = time.perf_counter()
        res = with_sweep(args.n, r, args.workers)
        a.append(time.perf_counter() - start)
        seeds = {(p["offset"], p["load"]): res.point_seed(**p) for p in res.points()}
        start = time.perf_counter()
        loop = with_loop(args.n, seeds, args.workers)
        b.append(time.perf_counter() - start)
        for (o, w), ens in loop.items():  # the same work, bit for bit
            for name in STATISTICS:
                mine = res.at(offset=o, load=w)
                assert np.array_equal(getattr(mine, name), getattr(ens, name), equal_nan=True)
    report("sweep()", a, total)
    report("loop of ensemble() calls", b, total)
    print(f"ratio loop / sweep (medians): {np.median(b) / np.median(a):.2f}x")
    print("load average after:  {:.2f} {:.2f} {:.2f}".format(*os.getloadavg()))


if __name__ == "__main__":
    main()
