"""Benchmark of ``wheelrail.simulate()`` on a discrete track against the continuous track.

The paper case (Figure 8): W = 100 kN, delta = 10 mm, V = 140 km/h, 0.11 s at dt = 2 us
(55,000 RK4 steps), roughness from ``CORRUGATED_140``, on

* the continuous track (Table 2, modal realisation; the package's default), and
* ``DiscreteTrack.for_moving_wheel()`` (41 bays with 10 graded end bays, 12 elements per bay,
  Table 1 per support), the contact moving over it, with its causal modes up to
  ``wheelrail.track.moving.MOVING_FMAX`` (7 kHz) and the static residual of the rest: the
  recommended mode set (``docs/discrete.md``, "The moving wheel").

The eigen-solve of the track is done once, before timing (it is cached on the track); the
timed call is the whole ``simulate()`` (layout, per-run setup of the shapes on the path, the
step loop, the outputs).  The two are interleaved, run by run.  Prints the number of modes,
min / median / max wall time per run, ns per step and ns per mode per step, and the ratio.
``--breakdown`` adds two variants to the interleaving: the contact held at its start (no
shapes to set up along the path) and the contact without its series flexibility (the static
residual and the local element part dropped: the Hertz law explicit again), whose differences
from the full run give those parts' cost.  Target (issue 16): <= 100 ms per run.
Run: ``python benches/bench_discrete.py [--repeats 15] [--breakdown]``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import wheelrail as wr
import wheelrail.simulation as simulation
from wheelrail.track.discrete import DiscreteTrack
from wheelrail.track.moving import MOVING_FMAX, kernel_modes

DT = 2e-6
DURATION = 0.11


def stats(times):
    return min(times), statistics.median(times), max(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--n-bays", type=int, default=None, help="default: for_moving_wheel's")
    parser.add_argument("--end-bays", type=int, default=None)
    parser.add_argument("--elements-per-bay", type=int, default=None)
    parser.add_argument("--breakdown", action="store_true")
    args = parser.parse_args()

    r = wr.generate(wr.CORRUGATED_140, DT, DURATION, seed=1, fade_in=0.005)
    steps = r.size - 1
    given = {
        "n_bays": args.n_bays,
        "end_bays": args.end_bays,
        "elements_per_bay": args.elements_per_bay,
    }
    track = DiscreteTrack.for_moving_wheel(**{k: v for k, v in given.items() if v is not None})
    t0 = time.perf_counter()
    modes = track.state_space_modes(fmax=MOVING_FMAX)
    t_modes = time.perf_counter() - t0
    n_modes = modes.lam.size

    def discrete():
        return wr.simulate(r, DT, track=track)

    def continuous():
        return wr.simulate(r, DT)

    def held():
        return wr.simulate(r, DT, track=track, moving=False)

    bare_modes = dict(kernel_modes(modes), residual=None, local=None)

    def explicit():
        # The same run without the series flexibility at the contact (a benchmark-only switch:
        # the layout handed to the kernel without the residual and local parts).
        saved = simulation._moving.kernel_modes
        simulation._moving.kernel_modes = lambda m: bare_modes
        try:
            return wr.simulate(r, DT, track=track)
        finally:
            simulation._moving.kernel_modes = saved

    runs = [("discrete", discrete), ("continuous", continuous)]
    if args.breakdown:
        runs += [("held contact", held), ("no series c", explicit)]
    for _, fn in runs:
        fn()  # warm-up (caches, page faults)
    times = {name: [] for name, _ in runs}
    for _ in range(args.repeats):
        for name, fn in runs:
            t0 = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t0)

    print(
        f"paper case, {DURATION} s at dt = {DT:g} s ({steps} steps), {args.repeats} runs each, "
        f"interleaved"
    )
    print(
        f"discrete track: {track.n_bays} bays, {track.end_bays} end bays, "
        f"{track.elements_per_bay} elements per bay; {n_modes} modes to {MOVING_FMAX:g} Hz "
        f"(eigen-solve {t_modes:.1f} s, once, not timed)"
    )
    print(f"{'':12s} {'ms min':>8s} {'median':>8s} {'max':>8s}   ns/step (min/median/max)")
    for name in times:
        lo, med, hi = stats(times[name])
        print(
            f"{name:12s} {1e3 * lo:8.1f} {1e3 * med:8.1f} {1e3 * hi:8.1f}   "
            f"{1e9 * lo / steps:.0f} / {1e9 * med / steps:.0f} / {1e9 * hi / steps:.0f}"
        )
    lo, med, hi = stats(times["discrete"])
    c_lo, c_med, c_hi = stats(times["continuous"])
    print(
        f"discrete per mode per step: {1e9 * lo / steps / n_modes:.2f} / "
        f"{1e9 * med / steps / n_modes:.2f} / {1e9 * hi / steps / n_modes:.2f} ns "
        f"(the continuous track's whole step subtracted: "
        f"{1e9 * (med - c_med) / steps / n_modes:.2f} ns median)"
    )
    print(f"ratio discrete / continuous (median): {med / c_med:.1f}x")
    if args.breakdown:
        h_med = stats(times["held contact"])[1]
        e_med = stats(times["no series c"])[1]
        print(
            f"breakdown (medians): shapes along the path {1e3 * (med - h_med):.1f} ms, "
            f"the implicit contact (series c) {1e3 * (med - e_med):.1f} ms "
            f"({1e9 * (med - e_med) / steps:.0f} ns/step)"
        )
    print(f"target <= 100 ms: {'met' if med <= 0.1 else 'NOT met'} (median {1e3 * med:.1f} ms)")


if __name__ == "__main__":
    main()
