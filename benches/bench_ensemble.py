"""Benchmark: a Monte Carlo ensemble of the paper case (issue 7: 1000 realisations <= 10 s on the
2 cores, peak memory <= 200 MB, statistics only).

Each realisation is 0.11 s at dt = 2 us (55,000 RK4 steps) of CORRUGATED_140 roughness at
W = 100 kN, delta = 10 mm, 140 km/h: phases drawn in Python, roughness synthesised, stepped and
reduced to statistics and four one-third-octave spectra in the kernel. Prints the min/median/max
wall time over repeats for each worker count, ns per RK4 step per realisation (wall, and per core
= wall x workers), the 1 -> 2 worker speed-up, the peak resident memory of this process, and, as
the reference, one simulate() of the same case. Each repeat uses another root seed (the cost does
not depend on it, short of a divergence, which is reported).

The machine is shared: the load average before and after is printed, since other processes on
the two cores slow the parallel run most.

Run: ``python benches/bench_ensemble.py [--n 1000] [--repeats 3] [--workers 1,2]
[--executor process|dask]``.
"""

from __future__ import annotations

import argparse
import os
import resource
import time

import numpy as np

import wheelrail
from wheelrail.excitation.roughness import CORRUGATED_140
from wheelrail.excitation.synthesis import generate

DT = 2e-6
DURATION = 0.11
STEPS = round(DURATION / DT)
BUDGET = 10.0  # s for 1000 realisations on 2 cores (issue 7)
MEMORY = 200.0  # MB


def peak_rss_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # kB on Linux


def cpu_seconds():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def report(label, seconds, n, workers, cpu=None):
    s = np.asarray(seconds)
    ns = 1e9 * s / (n * STEPS)
    print(
        f"{label:<26s} min {s.min():7.2f} s  median {np.median(s):7.2f} s  max {s.max():7.2f} s"
        f"  | {np.median(ns):6.1f} ns/step/realisation wall, "
        f"{np.median(ns) * workers:6.1f} per core  (repeats={s.size})"
    )
    if cpu is not None:
        # On a shared machine the wall time depends on the other processes; the CPU time this
        # process used does not (much), and cpu / wall is how many cores it actually got.
        c = np.asarray(cpu)
        print(
            f"{'':<26s} CPU time median {np.median(c):7.2f} s = "
            f"{1e9 * np.median(c) / (n * STEPS):6.1f} ns/step/realisation; "
            f"cores obtained {np.median(c / s):.2f} of {workers}"
        )


def run(n, repeats, workers, executor=None):
    out, cpu, failed = [], [], 0
    for r in range(repeats):
        start, start_cpu = time.perf_counter(), cpu_seconds()
        res = wheelrail.ensemble(
            n, seed=r, duration=DURATION, dt=DT, workers=workers, executor=executor, progress=False
        )
        out.append(time.perf_counter() - start)
        cpu.append(cpu_seconds() - start_cpu)
        failed += len(res.failed)
    return np.array(out), np.array(cpu), failed


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--workers", default="1,2")
    parser.add_argument("--executor", choices=("process", "dask"))
    args = parser.parse_args()
    workers = [int(w) for w in args.workers.split(",")]

    print(f"{args.n} realisations x {STEPS} steps; cores available: {len(os.sched_getaffinity(0))}")
    print("load average before: {:.2f} {:.2f} {:.2f}".format(*os.getloadavg()))
    r = generate(CORRUGATED_140, DT, DURATION, seed=0)
    wheelrail.simulate(r, DT)  # warm-up
    one = []
    for _ in range(10):
        start = time.perf_counter()
        wheelrail.simulate(r, DT)
        one.append(time.perf_counter() - start)
    report("simulate() x 1 (reference)", one, 1, 1)
    wheelrail.ensemble(4, seed=0, progress=False)  # warm-up
    base_mb = peak_rss_mb()

    medians = {}
    for w in workers:
        seconds, cpu, failed = run(args.n, args.repeats, w)
        medians[w] = np.median(seconds)
        report(f"ensemble workers={w}", seconds, args.n, w, cpu)
        if failed:
            print(f"  ({failed} realisations failed over the repeats)")
    if 1 in medians and 2 in medians:
        print(f"speed-up 1 -> 2 workers: {medians[1] / medians[2]:.2f}x (median)")
    if args.executor == "process":
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=2) as pool:
            seconds, _, _ = run(args.n, args.repeats, 1, pool)
        report("ProcessPoolExecutor(2)", seconds, args.n, 2)
    elif args.executor == "dask":
        from dask.distributed import Client, LocalCluster

        with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster:
            with Client(cluster) as client:
                seconds, _, _ = run(args.n, args.repeats, 1, client.get_executor())
        report("dask LocalCluster(2)", seconds, args.n, 2)

    peak = peak_rss_mb()
    print(
        f"peak memory (max RSS of this process): {peak:.0f} MB "
        f"(after imports and warm-up: {base_mb:.0f} MB); budget {MEMORY:.0f} MB"
    )
    if 2 in medians and args.n == 1000:
        verdict = "within" if medians[2] <= BUDGET else "OVER"
        print(
            f"1000 realisations on 2 workers: {medians[2]:.2f} s, {verdict} the {BUDGET:g} s target"
        )
    print("load average after:  {:.2f} {:.2f} {:.2f}".format(*os.getloadavg()))


if __name__ == "__main__":
    main()
