"""Figures of the wheel moving over discrete sleepers (``docs/discrete.md``, "The moving wheel").

* :func:`plot_smooth_rail_ripple` -- the force and the rail deflection under the wheel on a
  smooth rail, over the bays, against the static deflection ``W alpha(s)``.
* :func:`plot_discrete_paper_case` -- the paper's Figure 8 case on the discrete track: the
  vertical force spectrum around the pinned-pinned frequency against the continuous track's.

Both need matplotlib (the ``plot`` extra) and return a ``matplotlib.figure.Figure``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .discrete import DiscreteTrack, _mark_pinned_pinned
from .moving import MOVING_FMAX
from .paper import SPEED
from .roughness import CORRUGATED_140, generate
from .simulation import simulate

__all__ = ["plot_smooth_rail_ripple", "plot_discrete_paper_case", "static_deflection"]


def _figure(**kwargs):
    try:
        from matplotlib.figure import Figure
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError("these figures need matplotlib: pip install 'wheelrail[plot]'") from exc
    return Figure(layout="constrained", **kwargs)


def static_deflection(track: DiscreteTrack, x: Any) -> np.ndarray:
    """The exact static deflection under a unit load at fractions ``x`` of the central bay, m/N.

    :meth:`~wheelrail.discrete.DiscreteTrack.static_receptance` at each point (the
    finite-element solution for the consistent load plus the loaded element's own clamped
    flexibility, exact statics): the static influence line the moving contact follows at low
    speed.

    Examples
    --------
    >>> from wheelrail.discrete import DiscreteTrack
    >>> t = DiscreteTrack(n_bays=9, elements_per_bay=4, end_bays=2)
    >>> a = static_deflection(t, [0.0, 0.5])
    >>> bool(a[1] > a[0])  # softer at mid-span
    True
    """
    xs = np.atleast_1d(np.asarray(x, dtype=float))
    out = np.array([np.real(track.static_receptance(position=xi)) for xi in xs])
    return out.reshape(np.shape(x))


def plot_smooth_rail_ripple(
    track: DiscreteTrack | None = None,
    *,
    speeds: Any = (5.0, SPEED),
    bays: float = 4.0,
    load: float = 100e3,
    dt: float = 1e-5,
) -> Any:
    """The wheel on a smooth rail over discrete sleepers: force and rail deflection per bay.

    For each speed, :func:`wheelrail.simulate` from above a sleeper (position 0) over ``bays``
    bays (vertical only: ``lateral=False``, ``offset=0``), plotted against the contact position
    in bays; the rail deflection under the wheel is drawn with the static influence line
    ``W alpha(s)`` (:func:`static_deflection`), which it follows at low speed.  The force
    oscillates at the sleeper-passing frequency V / L.

    Examples
    --------
    >>> from wheelrail.discrete import DiscreteTrack
    >>> t = DiscreteTrack(n_bays=9, elements_per_bay=4, end_bays=2)
    >>> fig = plot_smooth_rail_ripple(t, speeds=(20.0,), bays=1.5, dt=2e-5)
    >>> len(fig.axes)
    2
    """
    t = DiscreteTrack.for_moving_wheel() if track is None else track
    L = t.spacing
    fig = _figure(figsize=(9, 6.5))
    ax_f, ax_u = fig.subplots(2, 1, sharex=True)
    xs = np.linspace(0.0, 1.0, 33)
    alpha = static_deflection(t, xs)
    reps = int(np.ceil(bays))
    xx = np.concatenate([xs[:-1] + k for k in range(reps)] + [[float(reps)]])
    aa = np.concatenate([alpha[:-1]] * reps + [alpha[-1:]])
    ax_u.plot(xx, 1e6 * load * aa, "k-", lw=2.0, label="static: W alpha(s)")
    for v in np.atleast_1d(speeds):
        n = int(bays * L / float(v) / dt) + 1
        res = simulate(
            np.zeros(n), dt, track=t, position=0.0, speed=float(v), lateral=False, offset=0.0
        )
        x = np.asarray(res.contact_position) / L
        label = f"V = {float(v) * 3.6:.0f} km/h, V/L = {float(v) / L:.1f} Hz"
        ax_f.plot(x, (res.series("vertical_force") - load) / 1e3, lw=1.0, label=label)
        ax_u.plot(x, 1e6 * res.series("rail_vertical"), lw=1.0, label=label)
    for ax in (ax_f, ax_u):
        ax.grid(True, alpha=0.3)
        for k in range(reps + 1):
            ax.axvline(k, color="0.6", ls=":", lw=0.8)
    ax_f.set_ylabel("f_v - W, kN")
    ax_f.set_title(
        f"smooth rail: {t.n_bays} bays at L = {L:g} m; sleepers at whole bays (dotted); "
        f"start at rest above a sleeper"
    )
    ax_f.legend(loc="upper right", fontsize=8)
    ax_u.set_ylabel("rail deflection under the wheel, um")
    ax_u.set_xlabel("contact position, bays from the start sleeper")
    ax_u.legend(loc="lower right", fontsize=8)
    return fig


def plot_discrete_paper_case(
    track: DiscreteTrack | None = None,
    *,
    dt: float = 2e-6,
    duration: float = 0.11,
    settle: float = 0.01,
    seed: int = 1,
    fmin: float = 200.0,
    fmax: float = 3000.0,
) -> Any:
    """The paper's Figure 8 case on the discrete track: the f_v spectrum against the continuous.

    The corrugated roughness (``CORRUGATED_140``, seed ``seed``), W = 100 kN, delta = 10 mm,
    140 km/h, on the continuous track (Table 2) and on ``track`` from above a sleeper and from
    mid-span.  Top: f_v over time; bottom: its power spectral density (Welch, Hann, 25 ms
    segments, after ``settle``) over ``fmin``-``fmax``, with the track's pinned-pinned
    frequency (:func:`~wheelrail.discrete.pinned_pinned_frequency`) marked.

    Examples
    --------
    >>> from wheelrail.discrete import DiscreteTrack
    >>> t = DiscreteTrack(n_bays=9, elements_per_bay=4, end_bays=2)
    >>> fig = plot_discrete_paper_case(t, duration=0.03)
    >>> len(fig.axes)
    2
    """
    from scipy.signal import welch

    t = DiscreteTrack.for_moving_wheel() if track is None else track
    r = generate(CORRUGATED_140, dt, duration, seed=seed, fade_in=0.005)
    runs = {"continuous track (Table 2)": simulate(r, dt)}
    for x, name in ((0.0, "above a sleeper"), (0.5, "mid-span")):
        runs[f"discrete, start {name}"] = simulate(r, dt, track=t, position=x)
    fig = _figure(figsize=(9, 7))
    ax_t, ax_s = fig.subplots(2, 1)
    start = int(round(settle / dt))
    nper = min(int(round(0.025 / dt)), r.size - start)
    for (name, res), lw in zip(runs.items(), (2.0, 1.0, 1.0)):
        fv = res.series("vertical_force")
        ax_t.plot(1e3 * res.time, fv / 1e3, lw=lw, label=name)
        f, p = welch(fv[start:], fs=1.0 / dt, window="hann", nperseg=nper)
        band = (f >= fmin) & (f <= fmax)
        ax_s.semilogy(f[band], p[band], lw=lw, label=name)
    _mark_pinned_pinned(t, ax_s)
    ax_t.set_xlabel("time, ms")
    ax_t.set_ylabel("f_v, kN")
    ax_t.set_title(
        f"paper case (corrugation, 100 kN, 10 mm, 140 km/h): discrete track {t.n_bays} bays, "
        f"modes to {MOVING_FMAX / 1e3:g} kHz"
    )
    ax_t.legend(loc="upper right", fontsize=8)
    ax_t.grid(True, alpha=0.3)
    ax_s.set_xlabel("frequency, Hz")
    ax_s.set_ylabel("PSD of f_v, N^2/Hz")
    ax_s.grid(True, which="both", alpha=0.3)
    ax_s.legend(loc="lower left", fontsize=8)
    return fig
