"""Time wheelrail.track.fitting.fit_receptance on the issue-4 round trip (target: <= 100 ms per
fit).

Each Table 2 response is sampled at 300 log-spaced points in 50-5000 Hz and refitted at its own
orders with each method; every fit is repeated and min / median / max wall time printed, with the
fit's max dB and phase error.  Run: ``python benches/bench_fitting.py [--repeat N] [--noise 0.01]``.

The least-squares problems are small (600 x 29 at most), so a multithreaded BLAS only adds
contention: on a shared 2-core machine it made single fits take up to 1.6 s instead of 15 ms.  The
script therefore pins the BLAS to one thread unless ``OPENBLAS_NUM_THREADS`` / ``OMP_NUM_THREADS``
/ ``MKL_NUM_THREADS`` are already set (do the same in batch jobs that fit many receptances).
"""

from __future__ import annotations

import argparse
import os
import time

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # before numpy is imported

import numpy as np  # noqa: E402  (after the BLAS thread pinning above)

from wheelrail import TrackModel  # noqa: E402
from wheelrail.track.fitting import FIT_METHODS, fit_receptance  # noqa: E402

TARGET_S = 0.100


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=20, help="fits per case (default 20)")
    parser.add_argument(
        "--noise",
        type=float,
        default=0.0,
        help="relative complex noise on the data, e.g. 0.01 (default 0: the issue's round trip); "
        "noisy data take more Gauss-Newton steps, closer to measured receptances",
    )
    args = parser.parse_args()
    rng = np.random.default_rng(0)

    f = np.geomspace(50.0, 5000.0, 300)
    print(
        f"BLAS threads: OPENBLAS_NUM_THREADS={os.environ['OPENBLAS_NUM_THREADS']}; "
        f"300 points, 50-5000 Hz, noise {args.noise:g}"
    )
    print(
        f"{'model':10s} {'(m, n)':8s} {'method':15s} {'min ms':>8s} {'median':>8s} "
        f"{'max ms':>8s} {'max dB':>9s} {'max deg':>9s}"
    )
    worst = 0.0
    for tf in TrackModel.paper().transfer_functions():
        H = tf.freqresp(f)
        if args.noise:
            H = H * (1.0 + args.noise * (rng.normal(size=f.size) + 1j * rng.normal(size=f.size)))
        m, n = tf.b.size - 1, tf.order
        for method in FIT_METHODS:
            fit_receptance(f, H, m, n, method=method)  # warm-up
            times = []
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                fitted = fit_receptance(f, H, m, n, method=method)
                times.append(time.perf_counter() - t0)
            t = np.array(times) * 1e3
            worst = max(worst, t.max() / 1e3)
            q = fitted.fit
            print(
                f"{tf.name:10s} {f'({m}, {n})':8s} {method:15s} {t.min():8.2f} "
                f"{np.median(t):8.2f} {t.max():8.2f} {q.max_db:9.2e} {q.max_phase_deg:9.2e}"
            )
    verdict = "within" if worst <= TARGET_S else "OVER"
    print(f"slowest fit {worst * 1e3:.1f} ms: {verdict} the {TARGET_S * 1e3:.0f} ms target")
    return 0 if worst <= TARGET_S else 1


if __name__ == "__main__":
    raise SystemExit(main())
