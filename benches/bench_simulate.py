"""Benchmark of ``wheelrail.simulate()`` against a numba-jitted RK4 and scipy's ``solve_ivp``.

The paper case (Figure 8): W = 100 kN, delta = 10 mm, V = 140 km/h, 0.11 s at dt = 2 us
(55,000 RK4 steps), roughness from ``CORRUGATED_140``.  All three implementations run the same
equations in one process:

* ``wheelrail.simulate`` (Rust kernel; modal realisation by default, and the paper's companion
  form);
* a numba ``@njit`` RK4 written as a performance-minded analyst would: the paper's companion form
  (eq. 3) with the five blocks laid out in flat arrays, constants hoisted out of the loop, the
  contact inlined, stage buffers preallocated;
* ``scipy.integrate.solve_ivp`` (RK45, adaptive) on a shorter span (it is far slower).

Prints min / median / max wall time per run, ns per RK4 step, and the ratios, and the fraction of
the compute bound: the floating-point operations of one step of the paper case (counted from the
kernel's loops below) against the core's peak (AVX2 FMA: 16 double flops per cycle, at the clock
/proc/cpuinfo reports).  Targets: issue 2, <= 10 ms per run (~180 ns per step), >= 2x faster than
numba, Python call overhead <= 5 % of the kernel time; issue 15, <= 5 ms per run (>= 3x numba).
Run: ``python benches/bench_simulate.py [--repeats 30]``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import wheelrail as wr

DT = 2e-6
DURATION = 0.11

#: The clock of the timed rows: thread CPU time by default (both implementations run on the
#: calling thread: numba's compiled loop, and the kernel with the GIL released), which a busy
#: shared machine disturbs far less than wall time; ``--wall`` switches to ``perf_counter``.
clock = time.thread_time


def stats(times):
    return min(times), statistics.median(times), max(times)


def timeit(fn, repeats):
    out = []
    for _ in range(repeats):
        t0 = clock()
        fn()
        out.append(clock() - t0)
    return stats(out)


def build_numba():
    import numba

    c = wr.paper.CONTACT
    w = wr.paper.WHEEL
    tab = wr.paper.TABLE2
    keys = ("vertical", "lateral", "cross", "cross", "torsional")
    a = np.concatenate([np.array(tab[k]["a"]) for k in keys])
    b = np.concatenate([np.array(tab[k]["b"]) for k in keys])
    sizes = np.array([len(tab[k]["a"]) for k in keys])
    offs = np.concatenate(([0], np.cumsum(sizes)))
    nt = int(offs[-1])
    o0, o1, o2, o3, o4, o5 = (int(v) for v in offs)
    n = nt + 6
    ch = c["C_H"]
    kt_c = 1.8 * ch  # k_T = 1.8 C_H^(2/3) f_v^(1/3) = 1.8 C_H d^(1/2)
    half_h = c["h"] / 2
    inv_mwx, inv_mwy, inv_m = 1 / w["M_wx"], 1 / w["M_wy"], 1 / c["m"]
    e13 = c["E"] ** (1 / 3) * ch ** (2 / 3)  # c = E^(1/3) f_v^(2/3) / V = e13 d / V

    @numba.njit(cache=False, fastmath=False)
    def block(x, dx, o, n_, f):
        x1 = x[o]
        for i in range(n_ - 1):
            dx[o + i] = x[o + i + 1] - a[o + i] * x1 + b[o + i] * f
        dx[o + n_ - 1] = b[o + n_ - 1] * f - a[o + n_ - 1] * x1

    @numba.njit(cache=False, fastmath=False)
    def deriv(x, rr, dx, load, delta, cc, out):
        theta = x[o3] + x[o4]
        xr = x[o0] + delta * theta
        yr = x[o1] + x[o2] + half_h * theta
        d = x[nt] - xr - rr
        if d > 0.0:
            sq = np.sqrt(d)
            fv = ch * d * sq
            kt = kt_c * sq
            cd = cc * d
        else:
            fv = 0.0
            kt = 0.0
            cd = 0.0
        fl = kt * (x[nt + 4] - yr)
        flw = cd * (x[nt + 3] - x[nt + 5])
        ft = fv * delta + fl * half_h
        block(x, dx, o0, o1 - o0, fv)
        block(x, dx, o1, o2 - o1, fl)
        block(x, dx, o2, o3 - o2, ft)
        block(x, dx, o3, o4 - o3, fl)
        block(x, dx, o4, o5 - o4, ft)
        dx[nt] = x[nt + 1]
        dx[nt + 1] = (load - fv) * inv_mwx
        dx[nt + 2] = x[nt + 3]
        dx[nt + 3] = -flw * inv_mwy
        dx[nt + 4] = x[nt + 5]
        dx[nt + 5] = (flw - fl) * inv_m
        out[0] = fv
        out[1] = fl

    @numba.njit(cache=False, fastmath=False)
    def run(r, dt, x0, load, delta, speed, fv_out, fl_out):
        cc = e13 / speed
        x = x0.copy()
        k1 = np.empty(n)
        k2 = np.empty(n)
        k3 = np.empty(n)
        k4 = np.empty(n)
        tmp = np.empty(n)
        out = np.empty(2)
        for i in range(r.size - 1):
            rh = 0.5 * (r[i] + r[i + 1])
            deriv(x, r[i], k1, load, delta, cc, out)
            fv_out[i] = out[0]
            fl_out[i] = out[1]
            for j in range(n):
                tmp[j] = x[j] + 0.5 * dt * k1[j]
            deriv(tmp, rh, k2, load, delta, cc, out)
            for j in range(n):
                tmp[j] = x[j] + 0.5 * dt * k2[j]
            deriv(tmp, rh, k3, load, delta, cc, out)
            for j in range(n):
                tmp[j] = x[j] + dt * k3[j]
            deriv(tmp, r[i + 1], k4, load, delta, cc, out)
            for j in range(n):
                x[j] += dt / 6.0 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j])
        deriv(x, r[r.size - 1], k1, load, delta, cc, out)
        fv_out[r.size - 1] = out[0]
        fl_out[r.size - 1] = out[1]

    def static_state(load, delta):
        x = np.zeros(n)
        u0 = [load, 0.0, load * delta, 0.0, load * delta]
        for k in range(5):
            o, m = int(offs[k]), int(sizes[k])
            ak, bk = a[o : o + m], b[o : o + m]
            x1 = bk[-1] / ak[-1] * u0[k]
            x[o] = x1
            x[o + 1 : o + m] = ak[:-1] * x1 - bk[:-1] * u0[k]
        theta = x[o3] + x[o4]
        xr = x[o0] + delta * theta
        yr = x[o1] + x[o2] + half_h * theta
        x[nt] = xr + (load / ch) ** (2 / 3)
        x[nt + 2] = yr
        x[nt + 4] = yr
        return x

    def simulate_numba(r, dt, load=100e3, delta=0.010, speed=wr.paper.SPEED):
        fv = np.empty(r.size)
        fl = np.empty(r.size)
        run(r, dt, static_state(load, delta), load, delta, speed, fv, fl)
        return fv, fl

    return simulate_numba


def step_flops(track):
    """Floating-point operations of one RK4 step of the kernel's modal loop (src/integrate.rs,
    ``run_modal_with``; src/track/modal.rs, ``ModalStep``), rigid wheel, lateral on.

    Returns (executed, useful): the pass runs over chunks of four modes, each block starting a new
    chunk, and its padding lanes compute like the others; ``useful`` leaves them out.
    """
    blocks = (track.vertical, track.lateral, track.cross, track.cross, track.torsional)
    modes = []
    for tf in blocks:
        poles = np.roots(np.concatenate(([1.0], tf.a[1:])))
        real = int(np.sum(np.abs(poles.imag) <= 1e-10 * np.abs(poles)))
        modes.append(real + (poles.size - real) // 2)
    chunks = sum(-(-m // 4) for m in modes)
    # Per chunk and lane: z <- R z + G e (gu: 4 mul + 3 add, gw: 3 + 2, nu and nv: 2 + 2 each)
    # and the four stage sums of the next outputs (4 x (2 mul + 2 add)): 36.
    per_lane = 36
    # Scalar part per step: 4 contact evaluations (d: 2, sqrt, f_v: 2, k_T, c, f_l: 2, f'_l: 2 =
    # 12) and wheel/small-mass derivatives (5); 3 stage arguments and 2 accumulations of the six
    # mechanical states (12 each) and the final update (18); the stage outputs of stages 2-4
    # (8 per earlier stage: 8 + 16 + 24); the next step's outputs (x_r, y_r: 4 lanes x 4 stages
    # x 2 x (2 mul + 1 add) + 3 adds per lane and signal, about 128; theta_r 16); the reduction
    # of the sums (3 x 12 + 16); the stage inputs f_t (12); the guard (about 17); r(t + dt/2): 2.
    scalar = 4 * (12 + 5) + 3 * 12 + 2 * 12 + 18 + 48 + 128 + 16 + 52 + 12 + 17 + 2
    executed = chunks * 4 * per_lane + scalar
    useful = sum(modes) * per_lane + scalar
    return executed, useful, chunks, sum(modes)


def cpu_mhz():
    """The clock /proc/cpuinfo reports (MHz; None where there is none)."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.lower().startswith("cpu mhz"):
                    return float(line.split(":")[1])
    except OSError:
        pass
    return None


def solve_ivp_rhs():
    """The same model as a scipy right-hand side (dense block matrices, roughness interpolated)."""
    c = wr.paper.CONTACT
    w = wr.paper.WHEEL
    tm = wr.TrackModel.paper()
    mats = []
    for tf in (tm.vertical, tm.lateral, tm.cross, tm.cross, tm.torsional):
        n = tf.order
        A = np.zeros((n, n))
        A[:, 0] = -tf.a[1:]
        A[np.arange(n - 1), np.arange(1, n)] = 1.0
        mats.append((A, tf.padded_numerator))
    return mats, c, w


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--repeats", type=int, default=30)
    ap.add_argument("--ivp-span", type=float, default=0.0005, help="solve_ivp span, s")
    ap.add_argument("--wall", action="store_true", help="time wall clock, not thread CPU time")
    ap.add_argument(
        "--ghz",
        type=float,
        default=None,
        help="core clock for the compute bound (default: /proc/cpuinfo's, the nominal clock; "
        "a virtual machine's core may run faster)",
    )
    args = ap.parse_args()
    global clock
    clock = time.perf_counter if args.wall else time.thread_time
    print(f"timing: {'wall clock' if args.wall else 'thread CPU time'}")

    r = wr.generate(wr.CORRUGATED_140, DT, DURATION, seed=1, fade_in=0.005)
    steps = r.size - 1
    print(f"paper case: {r.size} samples, {steps} RK4 steps at dt = {DT:g} s")

    # The implementations are timed interleaved (one call of each per round), so that a slow
    # spell of the shared machine hits them alike and the ratios stay meaningful.
    # Like for like with numba, which runs the paper's model: the paper's unbounded creep law
    # (Contact(friction=None)); the package's default, the friction-bounded law, is a line of
    # its own.
    paper = wr.Contact(friction=None)
    impls = []
    for real in ("modal", "companion"):
        track = wr.TrackModel.paper(real)
        wr.simulate(r, DT, track=track, contact=paper)  # warm-up
        impls.append(
            (
                f"wheelrail.simulate ({real})",
                lambda track=track: wr.simulate(r, DT, track=track, contact=paper),
            )
        )
    impls.append(("wheelrail.simulate (modal, mu=0.3)", lambda: wr.simulate(r, DT)))
    try:
        sim_numba = build_numba()
    except ImportError:
        sim_numba = None
        print("numba not installed: pip install numba")
    if sim_numba is not None:
        t0 = time.perf_counter()
        fv_nb, _ = sim_numba(r, DT)  # compiles
        print(f"numba compile + first run: {time.perf_counter() - t0:.2f} s")
        impls.append(("numba RK4 (companion, eq. 3)", lambda: sim_numba(r, DT)))
        ref = wr.simulate(r, DT, track=wr.TrackModel.paper("companion"), contact=paper)
        err = np.max(np.abs(fv_nb - ref.vertical_force)) / np.max(np.abs(ref.vertical_force))
        print(f"numba vs wheelrail f_v: max relative difference {err:.1e} (same equations)")
    times = [[] for _ in impls]
    for _ in range(args.repeats):
        for k, (_, fn) in enumerate(impls):
            t0 = clock()
            fn()
            times[k].append(clock() - t0)
    rows = [(name, stats(t)) for (name, _), t in zip(impls, times)]

    # The same call keeping every result alive (as a notebook that stores its runs does): each
    # call then gets fresh memory for its 4.4 MB of outputs and pays the page faults that a
    # loop discarding its results (the rows above, numba's included) gets back from the
    # allocator.  Timed on its own, after the others, as it changes what the allocator holds.
    kept = []
    t = timeit(lambda: kept.append(wr.simulate(r, DT, contact=paper)), args.repeats)
    kept.clear()
    rows.append(("wheelrail.simulate (modal, kept)", t))

    # Fixed per-call cost (Python checks, model build, stability check, array conversion):
    # a 2-sample run.
    short = np.zeros(2)
    wr.simulate(short, DT)
    t_over = timeit(lambda: wr.simulate(short, DT), max(args.repeats, 200))

    print()
    print(
        f"{'implementation':34s} {'min ms':>8s} {'median ms':>10s} {'max ms':>8s} {'ns/step':>8s}"
    )
    for name, (lo, med, hi) in rows:
        print(
            f"{name:34s} {lo * 1e3:8.2f} {med * 1e3:10.2f} {hi * 1e3:8.2f} {med / steps * 1e9:8.1f}"
        )
    base = rows[0][1][1]
    print()
    for name, (_, med, _) in rows[1:]:
        print(f"{name} / wheelrail (modal): {med / base:.2f}x")
    if sim_numba is not None:
        # Two ratios against numba, which runs the paper's companion form: the headline one
        # (wheelrail's default, the modal closed-form step) and the like-for-like one (wheelrail
        # running the same companion-form equations with plain RK4 stages).
        med = {name: m for name, (_, m, _) in rows}
        numba = med["numba RK4 (companion, eq. 3)"]
        lo = {name: t[0] for name, t in rows}
        print(
            f"numba / wheelrail (modal) by the minima: "
            f"{lo['numba RK4 (companion, eq. 3)'] / lo['wheelrail.simulate (modal)']:.2f}x"
        )
        print(
            f"numba / wheelrail: {numba / med['wheelrail.simulate (modal)']:.2f}x with "
            f"wheelrail's default (modal closed-form step), "
            f"{numba / med['wheelrail.simulate (companion)']:.2f}x like for like (both the "
            "companion form, eq. 3)"
        )
    lo, med, hi = t_over
    print(
        f"per-call fixed cost (2-sample run): min {lo * 1e6:.0f} us, median {med * 1e6:.0f} us, "
        f"max {hi * 1e6:.0f} us = {100 * med / base:.1f} % of the paper-case run"
    )
    # The compute bound: one step's flops at 16 double flops per cycle (two 4-wide FMA units;
    # an FMA counted as two flops) and the reported clock.
    executed, useful, chunks, modes = step_flops(wr.TrackModel.paper())
    mhz = 1e3 * args.ghz if args.ghz else cpu_mhz()
    print(
        f"flops per step (modal, rigid wheel): {executed} executed ({chunks} chunks of 4 lanes "
        f"for {modes} modes), {useful} without the padding lanes"
    )
    if mhz:
        bound = executed / (16.0 * mhz * 1e6)
        step = base / steps
        print(
            f"compute bound at {mhz:.0f} MHz x 16 flops/cycle: {bound * 1e9:.1f} ns per step; "
            f"wheelrail.simulate (modal, median, whole call) {step * 1e9:.1f} ns per step = "
            f"{100 * bound / step:.0f} % of it ({100 * useful / executed * bound / step:.0f} % "
            "counting useful flops only)"
        )

    # solve_ivp on a short span, extrapolated per simulated second.
    from scipy.integrate import solve_ivp

    mats, c, w = solve_ivp_rhs()
    sizes = [A.shape[0] for A, _ in mats]
    offs = np.cumsum([0, *sizes])
    nt = offs[-1]
    load, delta, speed, half_h = 100e3, 0.010, wr.paper.SPEED, c["h"] / 2
    tgrid = np.arange(r.size) * DT

    def rhs(t, x):
        rr = np.interp(t, tgrid, r)
        out = [x[offs[k]] for k in range(5)]
        th = out[3] + out[4]
        xr = out[0] + delta * th
        yr = out[1] + out[2] + half_h * th
        d = x[nt] - xr - rr
        if d > 0:
            fv = c["C_H"] * d**1.5
            kt = 1.8 * c["C_H"] ** (2 / 3) * fv ** (1 / 3)
            cd = c["E"] ** (1 / 3) * fv ** (2 / 3) / speed
        else:
            fv = kt = cd = 0.0
        fl = kt * (x[nt + 4] - yr)
        flw = cd * (x[nt + 3] - x[nt + 5])
        ft = fv * delta + fl * half_h
        u = (fv, fl, ft, fl, ft)
        dx = np.empty_like(x)
        for k, (A, b) in enumerate(mats):
            dx[offs[k] : offs[k + 1]] = A @ x[offs[k] : offs[k + 1]] + b * u[k]
        dx[nt:] = [
            x[nt + 1],
            (load - fv) / w["M_wx"],
            x[nt + 3],
            -flw / w["M_wy"],
            x[nt + 5],
            (flw - fl) / c["m"],
        ]
        return dx

    x0 = np.zeros(nt + 6)
    u0 = [load, 0.0, load * delta, 0.0, load * delta]
    for k, (A, b) in enumerate(mats):
        x0[offs[k] : offs[k + 1]] = np.linalg.solve(A, -b * u0[k])
    out = [x0[offs[k]] for k in range(5)]
    th = out[3] + out[4]
    x0[nt] = out[0] + delta * th + (load / c["C_H"]) ** (2 / 3)
    x0[nt + 2] = x0[nt + 4] = out[1] + out[2] + half_h * th
    span = args.ivp_span
    t0 = time.perf_counter()
    # Absolute tolerances scaled to each companion state: x_1 is a displacement (1e-12 m), and
    # x_(i+1) ~ a_i x_1 (eq. 3), so the states span 1e-10 ... 1e45.
    atol = np.full(x0.size, 1e-12)
    for k, (A, _) in enumerate(mats):
        a = -A[:, 0]
        atol[offs[k] + 1 : offs[k + 1]] = 1e-12 * np.maximum(np.abs(a[:-1]), 1.0)
    sol = solve_ivp(rhs, (0, span), x0, method="RK45", rtol=1e-6, atol=atol, max_step=DT * 5)
    t_ivp = time.perf_counter() - t0
    per_run = t_ivp * DURATION / span
    print(
        f"solve_ivp RK45 over {span * 1e3:g} ms: {t_ivp:.2f} s ({sol.nfev} evaluations), "
        f"~{per_run:.0f} s per paper case = {per_run / base:.0f}x wheelrail"
    )


if __name__ == "__main__":
    main()
