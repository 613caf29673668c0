"""A/B of two builds of the kernel in one process: the paper case's batched kernel, scalar kernel
and ``simulate()`` path, the two builds called in turn.

On a shared machine the speed drifts between runs, and on some CPUs (a Zen 2 among them) the
kernel's time also moves with where the code lands in the library, so a figure from one build
says little about a change; this loads two compiled ``_core`` libraries side by side (each its
own extension module, from its own file) and times them alternately, A B A B ..., with the thread
CPU time of the call (the kernel runs on the calling thread, the GIL released). Printed per
line: min / median / max of each build and the median of the B/A ratios pair by pair (below 1:
B is faster). Both builds must give the same statistics on the batch (checked), as every change
to the kernel's code shape must.

Lines: ``batch`` (``_core.batch_statistics`` of eight realisations, per realisation), ``scalar``
(``_core.simulate`` with statistics only), ``full`` (``_core.simulate`` recording every series,
with the stability check, as ``wheelrail.simulate`` calls it).

Run: ``python benches/compare_builds.py A.so B.so [--rounds 15] [--lines batch,scalar,full]``,
e.g. with A the ``_core.abi3.so`` of a checkout of the previous commit and B
``target/release/libwheelrail.so`` of this one (``cargo build --release --features python``).
"""

from __future__ import annotations

import argparse
import importlib.machinery
import importlib.util
import time
from types import ModuleType
from typing import Callable

import numpy as np

import wheelrail
from wheelrail.excitation.roughness import CORRUGATED_140
from wheelrail.excitation.synthesis import generate
from wheelrail.paper import SETTLE
from wheelrail.simulation._kernel import kernel_args

DT = 2e-6
DURATION = 0.11
LANES = 8


def load(path: str) -> ModuleType:
    """The compiled kernel at ``path`` as a module of its own."""
    loader = importlib.machinery.ExtensionFileLoader("_core", path)
    spec = importlib.util.spec_from_file_location("_core", path, loader=loader)
    if spec is None:
        raise SystemExit(f"{path}: not a loadable extension module")
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    if getattr(module, "BATCH", None) != LANES:
        raise SystemExit(f"{path}: not a wheelrail kernel with {LANES}-lane batches")
    return module


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("a", help="build A: a compiled _core library")
    parser.add_argument("b", help="build B")
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--lines", default="batch,scalar,full")
    args = parser.parse_args()
    builds = (load(args.a), load(args.b))

    model, _ = kernel_args(100e3, 0.010, wheelrail.paper.SPEED, True, None, None, None)
    settle = round(SETTLE / DT)
    rows = np.stack([generate(CORRUGATED_140, DT, DURATION, seed=s) for s in range(LANES)])
    r = np.ascontiguousarray(rows[0])

    def batch(m: ModuleType) -> float:
        t = time.thread_time()
        m.batch_statistics(rows, DT, model=model, settle=settle, check_step=False)
        return (time.thread_time() - t) / LANES * 1e3

    def scalar(m: ModuleType) -> float:
        t = time.thread_time()
        m.simulate(r, DT, model=model, check_step=False, outputs=[], settle=settle)
        return (time.thread_time() - t) * 1e3

    def full(m: ModuleType) -> float:
        t = time.thread_time()
        m.simulate(r, DT, model=model, check_step=True, settle=settle)
        return (time.thread_time() - t) * 1e3

    lines: dict[str, Callable[[ModuleType], float]] = {
        "batch": batch,
        "scalar": scalar,
        "full": full,
    }
    chosen = [k.strip() for k in args.lines.split(",")]
    unknown = [k for k in chosen if k not in lines]
    if unknown:
        raise SystemExit(f"--lines: unknown {unknown}; choose from {sorted(lines)}")
    a, b = (m.batch_statistics(rows, DT, model=model, settle=settle) for m in builds)
    if a != b:
        raise SystemExit("the two builds give different batch statistics: not the same kernel")
    for m in builds:  # warm-up
        for k in chosen:
            lines[k](m)
    times = {k: ([], []) for k in chosen}
    for _ in range(args.rounds):
        for k in chosen:
            for side, m in zip(times[k], builds):
                side.append(lines[k](m))
    print(f"thread CPU time per realisation, {args.rounds} rounds, A = {args.a}, B = {args.b}")
    for k in chosen:
        ta, tb = (np.array(v) for v in times[k])
        print(
            f"{k:7s} A {ta.min():7.3f} / {np.median(ta):7.3f} / {ta.max():7.3f} ms   "
            f"B {tb.min():7.3f} / {np.median(tb):7.3f} / {tb.max():7.3f} ms   "
            f"B/A {np.median(tb / ta):.3f} (median of pairs; "
            f"{tb.min() / ta.min():.3f} by the minima)"
        )


if __name__ == "__main__":
    main()
