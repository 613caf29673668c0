"""Benchmark: roughness generation for the paper's run (issue 5: <= 20 ms).

Generates 0.11 s of CORRUGATED_140 roughness at dt = 2 us (55 001 samples from one 0.2 s,
100 000-sample inverse FFT) and prints the min/median/max wall time, then the same for the
inverse FFT alone (:func:`wheelrail.excitation.synthesis.synthesise`) and for a direct sum of
cosines over
the same lines, the "slow sum of sines" the FFT replaces.

Run: ``python benches/bench_roughness.py [repeats]``.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from wheelrail.excitation.roughness import CORRUGATED_140
from wheelrail.excitation.synthesis import (
    generate,
    line_amplitudes,
    period_samples,
    random_phases,
    synthesise,
)

DT = 2e-6
DURATION = 0.11
BUDGET = 20e-3  # s, issue 5


def timings(func, repeats):
    func()  # warm-up (FFT plan cache, imports)
    out = []
    for _ in range(repeats):
        start = time.perf_counter()
        func()
        out.append(time.perf_counter() - start)
    return np.array(out)


def report(label, seconds):
    ms = 1e3 * seconds
    print(
        f"{label:<44s} min {ms.min():8.2f} ms  median {np.median(ms):8.2f} ms  "
        f"max {ms.max():8.2f} ms  (n={ms.size})"
    )


def main(repeats=50):
    gen = timings(lambda: generate(CORRUGATED_140, DT, DURATION, seed=1), repeats)
    report("generate(CORRUGATED_140, 2e-6, 0.11)", gen)

    n = period_samples(5.0, DT)
    lines = line_amplitudes(CORRUGATED_140)
    phases = random_phases(1, lines.amplitudes.size)
    report("  synthesise (inverse FFT of one period)", timings(
        lambda: synthesise(lines.amplitudes, phases, n), repeats
    ))  # fmt: skip

    t = DT * np.arange(round(DURATION / DT) + 1)
    active = lines.amplitudes > 0

    def direct():
        out = np.zeros_like(t)
        for a, f, p in zip(lines.amplitudes[active], lines.frequencies[active], phases[active]):
            out += a * np.cos(2 * np.pi * f * t + p)
        return out

    slow = timings(direct, max(3, repeats // 10))
    report("  direct sum of cosines (same lines)", slow)
    print(f"median ratio direct / generate: {np.median(slow) / np.median(gen):.0f}x")
    verdict = "PASS" if np.median(gen) <= BUDGET else "FAIL"
    print(f"{verdict}: median {1e3 * np.median(gen):.2f} ms vs budget {1e3 * BUDGET:.0f} ms")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 50)
