"""Benchmark: `wheelrail impact`, one flat at 20 speeds (issue 12: < 30 s), and the trajectory.

1. The command ``wheelrail impact --flat 0.05 --speeds 10:200:10 --out DIR`` in this process
   (table, CSV, both figures), timed ``repeats`` times; then the study alone with all cores and
   with one worker, interleaved, and their ratio (the thread pool's gain).
2. :meth:`Profile.trajectory` of a 10 m random profile at 0.1 mm spacing (100 001 samples)
   against the direct computation it replaces: the minimum over every sample within the wheel
   radius (a sliding window of 9 201 samples), here on 2 000 of the positions and scaled to all.

Run: ``python benches/bench_impact.py [repeats]``.
"""

from __future__ import annotations

import sys
import tempfile
import time

import numpy as np

from wheelrail.cli import main as cli
from wheelrail.cli._options import parse_speeds
from wheelrail.excitation.defects import Profile, wheel_flat
from wheelrail.studies.impacts import impact_study

BUDGET = 30.0  # s, issue 12
R = 0.46


def report(label, seconds, unit=1.0, name="s"):
    s = np.asarray(seconds) / unit
    print(
        f"{label:<52s} min {s.min():8.3f} {name}  median {np.median(s):8.3f} {name}  "
        f"max {s.max():8.3f} {name}  (n={s.size})"
    )


def bench_command(repeats):
    times = []
    with tempfile.TemporaryDirectory() as out:
        argv = ["impact", "--flat", "0.05", "--speeds", "10:200:10", "--out", out]
        for _ in range(repeats):
            start = time.perf_counter()
            code = cli(argv)
            times.append(time.perf_counter() - start)
            assert code == 0
    report("wheelrail impact --flat 0.05 --speeds 10:200:10", times)
    print(f"  budget {BUDGET:g} s: {'OK' if max(times) < BUDGET else 'EXCEEDED'}")

    flat, speeds = wheel_flat(0.05), parse_speeds("10:200:10")
    pool, single = [], []
    for _ in range(repeats):  # interleaved
        start = time.perf_counter()
        impact_study(flat, speeds)
        pool.append(time.perf_counter() - start)
        start = time.perf_counter()
        impact_study(flat, speeds, workers=1)
        single.append(time.perf_counter() - start)
    report("  impact_study, 20 speeds, all cores", pool)
    report("  impact_study, 20 speeds, 1 worker", single)
    print(f"  ratio 1 worker / all cores (median): {np.median(single) / np.median(pool):.2f}")


def direct_trajectory(x, z, indices):
    """min over |x_j - x_i| <= R of z_j + R - sqrt(R^2 - (x_j - x_i)^2), one window per i."""
    out = np.empty(len(indices))
    for k, i in enumerate(indices):
        lo, hi = np.searchsorted(x, [x[i] - R, x[i] + R])
        xi = x[lo:hi] - x[i]
        out[k] = np.min(z[lo:hi] + R - np.sqrt(np.maximum(R * R - xi * xi, 0.0)))
    return out


def bench_trajectory(repeats):
    rng = np.random.default_rng(0)
    x = np.linspace(0.0, 10.0, 100_001)
    # random roughness of ~10 um rms with a 1 m-scale drift (range ~0.1 mm)
    z = 1e-5 * rng.standard_normal(x.size) + 5e-5 * np.sin(2 * np.pi * x / 3.0)
    profile = Profile(x, z)
    fast, slow = [], []
    indices = np.linspace(10_000, 90_000, 2_000).astype(int)
    for _ in range(repeats):
        start = time.perf_counter()
        w = profile.trajectory(R)
        fast.append(time.perf_counter() - start)
        start = time.perf_counter()
        ref = direct_trajectory(x, z, indices)
        slow.append((time.perf_counter() - start) * x.size / indices.size)
    assert np.allclose(w.z[indices], ref, rtol=0, atol=1e-15)
    report("Profile.trajectory, 10 m at 0.1 mm", fast)
    report("  direct window minimum (scaled from 2 000 positions)", slow)
    print(f"  ratio direct / trajectory (median): {np.median(slow) / np.median(fast):.0f}")


if __name__ == "__main__":
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    bench_command(n)
    bench_trajectory(n)
