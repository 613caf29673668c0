"""Benchmark: the batched kernel (eight realisations per core in SIMD lanes, issue 15) against one
scalar ``simulate()`` of the paper case, and the ensemble it drives.

The paper case: CORRUGATED_140 roughness at W = 100 kN, delta = 10 mm, 140 km/h, 0.11 s at
dt = 2 us (55,000 RK4 steps). Each repeat runs, one after the other (interleaved, so that a change
of the machine's load hits every line alike):

1. ``wheelrail.simulate(r, dt)``: the scalar kernel as a user calls it (stability check, every
   series recorded);
2. the scalar kernel with statistics only (``_core.simulate(..., outputs=[], check_step=False)``);
3. the batched kernel with statistics only (``_core.batch_statistics`` on eight roughness rows,
   ``check_step=False``), per realisation: on a CPU with AVX-512 both its AVX-512 path (one
   register of eight lanes, the default) and its AVX2 path (two registers of four), else AVX2;
4. every ``--ensemble-every`` repeats: ``wheelrail.ensemble`` of ``--n`` (1000) paper-case
   realisations with Hann band statistics on 2 workers (realisations/s of wall time, and per
   core from the process CPU time).

Lines 1-3 are timed by the CPU time of the calling thread (``time.thread_time``; the kernel runs
on it with the GIL released), which other processes on a shared machine change far less than the
wall time; the ensemble by wall and process CPU time. Printed: min / median / max, ns per step
per realisation, the ratios of medians, and the fraction of the compute bound the batched kernel
reaches (flops of one step per realisation, counted below from the kernel's code, against 2 cores
x 16 double flops per cycle (AVX2 FMA; 32 with AVX-512) at the clock ``--ghz`` gives, by
default /proc/cpuinfo's, which is the nominal clock: a core may run faster, so measure it).

Run: ``python benches/bench_batch.py [--repeats 7] [--n 1000] [--ensemble-every 3] [--ghz G]``.
"""

from __future__ import annotations

import argparse
import os
import resource
import time

import numpy as np

import wheelrail
from wheelrail import _core
from wheelrail.excitation.roughness import CORRUGATED_140
from wheelrail.excitation.synthesis import generate
from wheelrail.paper import SETTLE
from wheelrail.simulation._kernel import kernel_args

DT = 2e-6
DURATION = 0.11
STEPS = round(DURATION / DT)
LANES = _core.BATCH

# Flops of one RK4 step of one realisation of the paper case in the batched kernel (src/batch.rs,
# src/track/modal/lanes.rs), each lane's arithmetic being the scalar kernel's:
# - the closed-form pass over the track's live modes (23 complex modes: 2 vertical, 4 lateral,
#   5 + 5 cross, 7 torsional; the scalar kernel also steps the 9 padding lanes of its chunks,
#   which the batch skips): per mode G e (7 + 5), R z (8), the four stage outputs D (16) = 36;
MODES = 23
PASS = 36 * MODES
# - the four stages of the contact and wheel: Hertz law and creep damper (11 each, the square
#   root counted as one), wheel and small-mass derivatives (5 each), stage arguments (3 x 12),
#   RK4 accumulation and update (24 + 18), the contact-point outputs of stages 2-4 (48);
STAGES = 4 * 11 + 4 * 5 + 36 + 24 + 18 + 48
# - the next step's stage outputs from this step's forces (136), the pass's reduction (52), the
#   block inputs (12), roughness midpoint (2), divergence guard (14), statistics (8).
REST = 136 + 52 + 12 + 2 + 14 + 8
FLOPS = PASS + STAGES + REST


def clock_ghz():
    """The CPU clock from /proc/cpuinfo (the first "cpu MHz" line), GHz, or None."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("cpu MHz"):
                    return float(line.split(":")[1]) / 1e3
    except OSError:
        pass
    return None


def has_avx512():
    """Whether the CPU reports AVX-512F and AVX-512DQ (the batched kernel's AVX-512 path)."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("flags"):
                    flags = line.split()
                    return "avx512f" in flags and "avx512dq" in flags
    except OSError:
        pass
    return False


def process_cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def line(label, values, unit, fmt="7.2f"):
    v = np.asarray(values)
    print(
        f"{label:<44s} min {v.min():{fmt}}  median {np.median(v):{fmt}}  "
        f"max {v.max():{fmt}} {unit}  (n={v.size})"
    )
    return float(np.median(v))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--n", type=int, default=1000, help="ensemble realisations")
    parser.add_argument("--ensemble-every", type=int, default=3, help="0: no ensemble")
    parser.add_argument("--ghz", type=float, default=None, help="core clock for the flop rate")
    args = parser.parse_args()
    avx512 = has_avx512()

    cores = len(os.sched_getaffinity(0))
    print(f"paper case: {STEPS} steps at dt = {DT:g} s; cores available: {cores}")
    print("load average before: {:.2f} {:.2f} {:.2f}".format(*os.getloadavg()))
    model, _ = kernel_args(100e3, 0.010, wheelrail.paper.SPEED, True, None, None, None)
    settle = round(SETTLE / DT)
    rows = np.stack([generate(CORRUGATED_140, DT, DURATION, seed=s) for s in range(LANES)])
    r = np.ascontiguousarray(rows[0])
    # Warm-up (and a check that the batch reproduces the scalar kernel on this case).
    wheelrail.simulate(r, DT)
    scalar_stats = _core.simulate(r, DT, model=model, check_step=False, outputs=[], settle=settle)
    batch_stats = _core.batch_statistics(rows, DT, model=model, settle=settle, check_step=False)
    assert batch_stats[0] == scalar_stats["statistics"], "batch and scalar statistics differ"

    simulate_ms, scalar_ms, batch_ms, avx2_ms, ens_wall, ens_cpu = [], [], [], [], [], []
    for rep in range(args.repeats):
        t = time.thread_time()
        wheelrail.simulate(r, DT)
        simulate_ms.append(1e3 * (time.thread_time() - t))
        t = time.thread_time()
        _core.simulate(r, DT, model=model, check_step=False, outputs=[], settle=settle)
        scalar_ms.append(1e3 * (time.thread_time() - t))
        t = time.thread_time()
        _core.batch_statistics(rows, DT, model=model, settle=settle, check_step=False)
        batch_ms.append(1e3 * (time.thread_time() - t) / LANES)
        if avx512:
            t = time.thread_time()
            _core.batch_statistics(
                rows, DT, model=model, settle=settle, check_step=False, avx512=False
            )
            avx2_ms.append(1e3 * (time.thread_time() - t) / LANES)
        if args.ensemble_every and rep % args.ensemble_every == 0:
            t, c = time.perf_counter(), process_cpu()
            res = wheelrail.ensemble(
                args.n, seed=rep, duration=DURATION, dt=DT, workers=2, progress=False
            )
            ens_wall.append(time.perf_counter() - t)
            ens_cpu.append(process_cpu() - c)
            if res.failed:
                print(f"  ({len(res.failed)} realisations failed)")

    ns = 1e6 / STEPS  # ms per realisation -> ns per step
    print("CPU time of the calling thread, per realisation:")
    m_sim = line("simulate() (scalar, all series, dt check)", simulate_ms, "ms")
    m_sca = line("scalar kernel, statistics only", scalar_ms, "ms")
    path = "AVX-512" if avx512 else "AVX2"
    m_bat = line(f"batched kernel ({LANES} lanes, {path}), statistics only", batch_ms, "ms")
    if avx2_ms:
        m_avx2 = line(f"batched kernel ({LANES} lanes, AVX2 path)", avx2_ms, "ms")
    print("ns per step per realisation:")
    line("simulate()", np.array(simulate_ms) * ns, "ns", "7.1f")
    line("scalar kernel, statistics only", np.array(scalar_ms) * ns, "ns", "7.1f")
    line(f"batched kernel ({path})", np.array(batch_ms) * ns, "ns", "7.1f")
    if avx2_ms:
        line("batched kernel (AVX2 path)", np.array(avx2_ms) * ns, "ns", "7.1f")
    print(
        f"ratios of medians: simulate() / batched {m_sim / m_bat:.2f}x (target >= 2), "
        f"scalar kernel / batched {m_sca / m_bat:.2f}x"
    )
    if avx2_ms:
        print(
            f"  AVX2 path: simulate() / batched {m_sim / m_avx2:.2f}x, scalar kernel / "
            f"batched {m_sca / m_avx2:.2f}x"
        )
    if ens_wall:
        wall, cpu = np.array(ens_wall), np.array(ens_cpu)
        print(f"ensemble of {args.n} realisations, Hann bands, 2 workers:")
        m_rate = line("realisations/s (wall)", args.n / wall, "/s", "7.0f")
        line("CPU ms per realisation (process)", 1e3 * cpu / args.n, "ms")
        per_core = args.n / np.median(cpu)
        print(
            f"  median {m_rate:.0f}/s (target >= 700/s); per core {per_core:.0f}/s = "
            f"{1e3 / per_core:.2f} ms per realisation, {1e3 / per_core / m_sim:.2f} of a "
            f"simulate(); cores obtained {np.median(cpu / wall):.2f} of 2"
        )
    ghz = args.ghz or clock_ghz()
    print(
        f"flops per step per realisation: {FLOPS} (pass {PASS} over {MODES} modes, "
        f"stages {STAGES}, rest {REST})"
    )
    if ghz:
        rate = FLOPS / (np.median(batch_ms) * ns)  # Gflop/s on one core
        # One core: 2 FMA units x 4 lanes (AVX2) or 8 lanes (AVX-512) x 2 flops per cycle.
        peak = (32 if avx512 else 16) * ghz
        print(
            f"batched kernel: {rate:.2f} Gflop/s per core = {rate / peak:.1%} of the "
            f"{peak:.1f} Gflop/s {path}-FMA peak at {ghz:.2f} GHz ({2 * peak:.1f} on 2 cores; the "
            f"pass and the stage outputs use fused multiply-adds, the contact law does not)"
        )
    print("load average after:  {:.2f} {:.2f} {:.2f}".format(*os.getloadavg()))


if __name__ == "__main__":
    main()
