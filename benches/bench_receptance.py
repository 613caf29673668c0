"""Benchmark: the four track receptances (alpha_v, alpha_ll, alpha_lt, alpha_tt) at 1000
log-spaced frequencies, 50-5000 Hz.  Prints min/median/max wall time over repeated runs.

Issue 3 asks for <= 1 s; the script exits with status 1 if the median exceeds that.

    python benches/bench_receptance.py [repeats]
"""

from __future__ import annotations

import sys
import time

import numpy as np

from wheelrail.track.receptance import TrackParameters, lateral_receptances, vertical_receptance

BUDGET_S = 1.0


def run_once(f: np.ndarray, params: TrackParameters) -> float:
    t0 = time.perf_counter()
    vertical_receptance(f, params)
    lateral_receptances(f, params)
    return time.perf_counter() - t0


def main(repeats: int = 20) -> int:
    f = np.geomspace(50.0, 5000.0, 1000)
    params = TrackParameters()
    run_once(f, params)  # warm-up (imports, BLAS threads)
    times = np.array([run_once(f, params) for _ in range(repeats)])
    vt = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        vertical_receptance(f, params)
        vt.append(time.perf_counter() - t0)
    print(f"4 receptances x 1000 frequencies, {repeats} runs:")
    print(
        f"  total     min {times.min() * 1e3:8.2f} ms  median {np.median(times) * 1e3:8.2f} ms"
        f"  max {times.max() * 1e3:8.2f} ms"
    )
    print(
        f"  vertical  min {min(vt) * 1e3:8.2f} ms  median {np.median(vt) * 1e3:8.2f} ms"
        f"  max {max(vt) * 1e3:8.2f} ms"
    )
    ok = np.median(times) <= BUDGET_S
    print(f"  budget {BUDGET_S:.1f} s: {'met' if ok else 'EXCEEDED'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1]) if len(sys.argv) > 1 else 20))
