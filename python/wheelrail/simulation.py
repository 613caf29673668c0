"""The time-domain simulation: :func:`simulate` and its :class:`SimulationResult`.

The model is sections 3-5 of Wu & Thompson (2002); the equations, state layout, units and sign
conventions are in ``docs/model.md``.  The stepping runs in the Rust kernel with the GIL released.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from . import _core, validation
from . import moving as _moving
from .discrete import DiscreteTrack
from .paper import SETTLE, SPEED
from .parameters import Contact, Wheel
from .track import TrackModel

__all__ = ["simulate", "SimulationResult", "stable_time_step", "OUTPUTS", "STATISTICS"]

#: The series :func:`simulate` can keep (``outputs=``); ``time``, ``roughness`` and
#: ``in_contact`` are always kept.
OUTPUTS = (
    "vertical_force",
    "lateral_force",
    "lateral_force_wheel",
    "wheel_vertical",
    "rail_vertical",
    "wheel_lateral",
    "rail_lateral",
    "rail_rotation",
    "small_mass_lateral",
    "wheel_contact_vertical",
    "wheel_contact_lateral",
    "in_contact",
)

#: The statistics of a run, computed in the kernel over every sample with ``t >= settle``
#: (properties of :class:`SimulationResult`, the same definitions as :func:`wheelrail.ensemble`).
STATISTICS = (
    "peak_vertical_force",
    "min_vertical_force",
    "mean_vertical_force",
    "rms_vertical_force",
    "peak_lateral_force",
    "rms_lateral_force",
    "contact_loss_fraction",
    "contact_loss_events",
    "wheel_lateral_drift",
)


def settle_index(settle: float, dt: float) -> int:
    """The first sample with ``t_i = i dt >= settle`` (within 1e-9 of a step, so that a settle
    that is a whole number of steps is that number): the start of the statistics window of
    :func:`simulate`, :func:`wheelrail.ensemble` and :mod:`wheelrail.reproduce`."""
    return max(int(math.ceil(settle / dt - 1e-9)), 0)


@functools.lru_cache(maxsize=1)
def _paper_track() -> TrackModel:
    # TrackModel is immutable; building it (and checking its poles) costs ~0.4 ms, so the default
    # is built once.
    return TrackModel.paper()


def _discrete_track(track, position, moving) -> tuple[DiscreteTrack | None, bool]:
    """The :class:`DiscreteTrack` in ``track`` (None for the continuous track) and ``moving``
    checked; ``position`` and ``moving`` apply to a discrete track only (``position`` itself is
    checked against the track's path, :func:`wheelrail.moving.contact_path`)."""
    discrete = track if isinstance(track, DiscreteTrack) else None
    if discrete is None and (position != 0.0 or moving is not True):
        raise validation.error(
            "position" if position != 0.0 else "moving",
            f"applies to a DiscreteTrack only (the continuous track is the same everywhere), "
            f"got track {type(track).__name__}",
        )
    return discrete, validation.boolean("moving", moving)


def _kernel_args(
    load, offset, speed, lateral, track, wheel, contact
) -> tuple[dict[str, Any], tuple[TrackModel, Wheel, Contact]]:
    """Check the model arguments (:func:`wheelrail.validation.model`, the kernel's rules plus the
    units checks) and lay them out for the kernel."""
    load, offset, speed, lateral, track, wheel, contact = validation.model(
        load,
        offset,
        speed,
        lateral,
        track,
        wheel,
        contact,
        default_track=_paper_track,
        track_type=TrackModel,
    )
    return _layout(load, offset, speed, lateral, track, wheel, contact), (track, wheel, contact)


def _layout(load, offset, speed, lateral, track, wheel, contact) -> dict[str, Any]:
    """The kernel's model dictionary from checked arguments."""
    # The modes the contact sees (split for rotation at this speed); the kernel steps plain modes.
    modes = wheel.contact_modes(speed)
    wheel_modes = (
        None
        if modes is None
        else tuple(
            getattr(modes, name).tolist()
            for name in ("frequencies", "damping", "modal_mass", "vertical", "lateral")
        )
    )
    return {
        "track": [
            (tf.padded_numerator.tolist(), tf.a[1:].tolist()) for tf in track.transfer_functions()
        ],
        "realisation": track.realisation,
        "load": float(load),
        "offset": float(offset),
        "speed": float(speed),
        "lateral": bool(lateral),
        "wheel": (float(wheel.vertical_mass), float(wheel.lateral_mass)),
        "wheel_modes": wheel_modes,
        "contact": {
            f.name: getattr(contact, f.name)
            if f.name == "creep_law"
            else float(getattr(contact, f.name))
            for f in fields(contact)
        },
    }


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Time series of one run as float64 numpy arrays, and its statistics.

    By default every output is kept at every sample: arrays of the roughness's length, sample
    ``i`` at ``time[i] = i * dt``.  With ``simulate(..., outputs=..., every=k)`` only the named
    outputs are kept (the others are ``None``) at samples ``0, k, 2k, ...`` (``time``,
    ``roughness`` and ``in_contact`` too): ``time[j] = j * k * dt``.  The statistics
    (:data:`STATISTICS`) are computed in the kernel from every step over ``t >= settle``,
    whatever is kept.

    Sample ``i`` is at ``time[i] = i * every * dt``.  Displacements are measured from the unloaded
    position, positive downward (x) and towards the positive lateral direction (y), so at t = 0 they
    hold the static deflection under the load.  Forces are positive in compression (f_v) and, for
    f_l, in the positive y direction on the rail.

    The float series from ``vertical_force`` to ``wheel_contact_lateral`` are row views of one
    (11, n) block (one allocation per run, which a loop of runs gets back from the allocator
    instead of faulting in fresh memory each time).  Keeping one of them keeps the block: store
    ``res.vertical_force.copy()`` to keep a single series of many runs.

    Attributes
    ----------
    time : ndarray
        t, s.
    roughness : ndarray
        r, m (negative = asperity), eq. (7).
    vertical_force : ndarray
        f_v, N, eq. (7).
    lateral_force : ndarray
        f_l, the lateral force on the rail, N, eq. (8a).
    lateral_force_wheel : ndarray
        f'_l, the lateral (creep) force on the wheel, N, eq. (8b).
    wheel_vertical, rail_vertical : ndarray
        x_w (the wheel's rigid body) and x_r (rail at the contact point, eq. 9a), m.
    wheel_lateral, rail_lateral : ndarray
        y_w (the wheel's rigid body) and y_r (rail at the contact point, eq. 9b), m.
    rail_rotation : ndarray
        theta_r, rotation of the rail head, rad.
    small_mass_lateral : ndarray
        y_m, the small mass between the contact spring and the creep damper, m, eq. (8d).
    wheel_contact_vertical, wheel_contact_lateral : ndarray
        The wheel's contact point: x_w + sum_n phi_vn q_n and y_w + sum_n phi_ln q_n, m (the
        rigid body plus the wheel's modes, ``docs/model.md``); equal to ``wheel_vertical`` and
        ``wheel_lateral`` for a rigid wheel.
    in_contact : ndarray of bool
        f_v > 0.
    every : int
        Samples kept: every ``every``-th step (their spacing is :attr:`sample_interval`).
    settle : float
        Start of the statistics window, s (default :data:`wheelrail.paper.SETTLE`).
    statistics : dict
        The kernel's statistics over ``t >= settle``, also available as properties
        (:data:`STATISTICS`); ``statistics["samples"]`` is the window's length.
    dt, load, offset, speed, lateral, track, wheel, contact
        The inputs of the run (``track`` the :class:`~wheelrail.discrete.DiscreteTrack` for a
        run on discrete sleepers).
    contact_position : ndarray or None
        On a :class:`~wheelrail.discrete.DiscreteTrack`: the contact's position along the rail
        at each kept sample, m from the central bay's left sleeper (``position * L`` at t = 0,
        then ``+ V t``; constant with ``moving=False``).  None on the continuous track.
    """

    time: np.ndarray
    roughness: np.ndarray
    vertical_force: np.ndarray | None
    lateral_force: np.ndarray | None
    lateral_force_wheel: np.ndarray | None
    wheel_vertical: np.ndarray | None
    rail_vertical: np.ndarray | None
    wheel_lateral: np.ndarray | None
    rail_lateral: np.ndarray | None
    rail_rotation: np.ndarray | None
    small_mass_lateral: np.ndarray | None
    wheel_contact_vertical: np.ndarray | None
    wheel_contact_lateral: np.ndarray | None
    in_contact: np.ndarray | None
    every: int
    settle: float
    dt: float
    load: float
    offset: float
    speed: float
    lateral: bool
    track: TrackModel
    wheel: Wheel
    contact: Contact
    contact_position: np.ndarray | None = None
    #: The kernel's statistics of a partial recording (None for a full one, whose statistics are
    #: computed from its series on first use: the same kernel code, the same bits).
    _statistics: dict | None = None

    #: Names of the per-sample arrays.
    SERIES = (
        "time",
        "roughness",
        "vertical_force",
        "lateral_force",
        "lateral_force_wheel",
        "wheel_vertical",
        "rail_vertical",
        "wheel_lateral",
        "rail_lateral",
        "rail_rotation",
        "small_mass_lateral",
        "wheel_contact_vertical",
        "wheel_contact_lateral",
        "in_contact",
    )

    @functools.cached_property
    def statistics(self) -> dict:
        """The kernel's statistics over ``t >= settle`` (:data:`STATISTICS` and ``samples``, the
        window's length)."""
        if self._statistics is not None:
            return self._statistics
        return _core.statistics(
            self.series("vertical_force"),
            self.series("lateral_force"),
            self.series("wheel_lateral"),
            load=self.load,
            settle=settle_index(self.settle, self.dt),
        )

    def series(self, name: str) -> np.ndarray:
        """The series ``name`` (one of :data:`OUTPUTS`), or an InputError naming ``outputs`` if
        the run did not keep it (``simulate(..., outputs=...)``).

        Examples
        --------
        >>> import numpy as np, wheelrail as wr
        >>> res = wr.simulate(np.zeros(2000), 4e-6, outputs=("vertical_force",), settle=0.0)
        >>> res.series("vertical_force").shape
        (2000,)
        >>> res.series("lateral_force")  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        wheelrail.InputError: outputs: the run did not keep 'lateral_force', got outputs (...)
        """
        validation.one_of("name", name, OUTPUTS)
        value = getattr(self, name)
        if value is None:
            kept = tuple(n for n in OUTPUTS if getattr(self, n) is not None)
            raise validation.error("outputs", f"the run did not keep {name!r}, got outputs {kept}")
        return value

    def _statistic(self, name):
        if self.statistics["samples"] == 0:
            raise validation.error(
                "settle",
                f"{self.settle!r} s leaves no sample of this {self.dt * (self._steps()):.6g} s run "
                "for the statistics; pass a smaller settle= to simulate()",
            )
        return self.statistics[name]

    def _steps(self) -> int:
        return (self.time.size - 1) * self.every

    @property
    def sample_interval(self) -> float:
        """The spacing of the kept samples, s: ``dt * every`` (``dt`` is the integration step).
        Spectra of the kept series use it: ``third_octave(res.vertical_force,
        res.sample_interval)``.

        Examples
        --------
        >>> import numpy as np, wheelrail as wr
        >>> res = wr.simulate(np.zeros(1001), 4e-6, every=10, settle=0.0)
        >>> res.sample_interval == 10 * res.dt, bool(res.time[1] == res.sample_interval)
        (True, True)
        """
        return self.dt * self.every

    @property
    def peak_vertical_force(self) -> float:
        """max f_v over ``t >= settle``, N (every step, whatever ``every`` keeps)."""
        return float(self._statistic("peak_vertical_force"))

    @property
    def min_vertical_force(self) -> float:
        """min f_v over ``t >= settle``, N (0 when contact is lost)."""
        return float(self._statistic("min_vertical_force"))

    @property
    def mean_vertical_force(self) -> float:
        """mean f_v over ``t >= settle``, N."""
        return float(self._statistic("mean_vertical_force"))

    @property
    def rms_vertical_force(self) -> float:
        """rms of the dynamic vertical force f_v - mean(f_v) over ``t >= settle``, N."""
        return float(self._statistic("rms_vertical_force"))

    @property
    def peak_lateral_force(self) -> float:
        """max |f_l| over ``t >= settle``, N."""
        return float(self._statistic("peak_lateral_force"))

    @property
    def rms_lateral_force(self) -> float:
        """rms f_l over ``t >= settle``, N."""
        return float(self._statistic("rms_lateral_force"))

    @property
    def contact_loss_fraction(self) -> float:
        """Fraction of the steps with ``t >= settle`` where f_v = 0 (as :func:`wheelrail.ensemble`
        reports it)."""
        return float(self._statistic("contact_loss_fraction"))

    @property
    def contact_loss_events(self) -> int:
        """Number of transitions from contact to loss of contact over ``t >= settle``."""
        return int(self._statistic("contact_loss_events"))

    @property
    def wheel_lateral_drift(self) -> float:
        """y_w at the end minus y_w at ``t = settle``, m."""
        return float(self._statistic("wheel_lateral_drift"))

    def summary(self) -> str:
        """A few lines: peak forces and contact statistics over ``t >= settle``."""
        steps = self._steps() + 1
        head = (
            f"W = {self.load / 1e3:g} kN, offset = {self.offset * 1e3:g} mm, "
            f"V = {self.speed * 3.6:g} km/h, lateral {'on' if self.lateral else 'off'}, "
            f"{steps} samples at dt = {self.dt:g} s"
            + (f" (every {self.every}th kept)" if self.every > 1 else "")
        )
        if self.statistics["samples"] == 0:
            return "\n".join(
                [
                    head,
                    f"statistics: none (settle = {self.settle:g} s is beyond the end of the "
                    f"run, {self.dt * (steps - 1):g} s; pass a smaller settle= to simulate())",
                ]
            )
        return "\n".join(
            [
                head,
                f"statistics over t >= {self.settle:g} s:",
                f"vertical force: min {self.min_vertical_force / 1e3:.2f} kN, "
                f"max {self.peak_vertical_force / 1e3:.2f} kN, "
                f"rms dynamic {self.rms_vertical_force / 1e3:.2f} kN",
                f"lateral force:  max |f_l| {self.peak_lateral_force / 1e3:.3f} kN, "
                f"rms {self.rms_lateral_force / 1e3:.3f} kN",
                f"loss of contact: {100 * self.contact_loss_fraction:.2f} % of the time, "
                f"{self.contact_loss_events} events",
                f"wheel lateral drift: {self.wheel_lateral_drift * 1e6:.2f} um",
            ]
        )

    def to_npz(self, path) -> None:
        """Save the kept series, the statistics and the scalar inputs to a ``.npz`` file."""
        data = {k: getattr(self, k) for k in self.SERIES if getattr(self, k) is not None}
        for k in ("dt", "load", "offset", "speed", "lateral", "every", "settle"):
            data[k] = np.asarray(getattr(self, k))
        for k, v in self.statistics.items():
            data[f"statistics_{k}"] = np.asarray(v)
        np.savez(path, **data)


def simulate(
    roughness,
    dt,
    *,
    load=100e3,
    offset=0.010,
    speed=SPEED,
    lateral=True,
    track=None,
    wheel=None,
    contact=None,
    outputs=None,
    every=1,
    settle=SETTLE,
    position=0.0,
    moving=True,
) -> SimulationResult:
    """Simulate the coupled vertical/lateral wheel/rail interaction under a roughness input.

    Parameters
    ----------
    roughness : array_like, shape (n,)
        r, the combined wheel/rail roughness (m) sampled at t = i dt, as a relative vertical
        displacement input between wheel and rail (negative = asperity), eq. (7).  At least two
        samples.  Between samples the kernel interpolates linearly.
    dt : float
        The RK4 time step and sample interval, s (the paper's case: 2e-6 s works well).  A step
        outside the RK4 stability region of the model linearised at static equilibrium is refused
        with the stable limit (see :func:`stable_time_step`).
    load : float, keyword-only
        W, the static wheel load, N (default 100 kN), eq. (5).
    offset : float, keyword-only
        delta, the contact offset from the rail centre line, m (default 10 mm); zero or negative is
        allowed (the other side of the centre line), eq. (9)-(10).  It must lie on the rail head,
        |delta| <= 0.0364 m (:data:`wheelrail.validation.OFFSET_LIMIT`).
    speed : float, keyword-only
        V, the rolling speed, m/s (default 140 km/h); it sets the creep damper, eq. (12)-(13).
        At most the rail speed record, 159.7 m/s; above 350 km/h a ``UserWarning``.
    lateral : bool, keyword-only
        False sets the lateral interaction forces to zero (f_l = f'_l = 0) while the offset still
        twists the rail: the paper's Figure 12 case.
    track : TrackModel or DiscreteTrack, optional
        The rail transfer functions at the contact point (default: Table 2, modal realisation),
        or a :class:`~wheelrail.discrete.DiscreteTrack`: the rail on discrete sleepers, the
        contact moving along it at ``speed`` from ``position`` (modal superposition of the
        finite track's causal modes up to :data:`wheelrail.moving.MOVING_FMAX` with the static
        residual of the rest, the shapes evaluated at the moving contact; the lateral, cross and
        torsional receptances stay Table 2's; ``docs/discrete.md``, "The moving wheel").
        The modes are solved on the first call and cached on the track object: use
        :meth:`DiscreteTrack.for_moving_wheel() <wheelrail.discrete.DiscreteTrack.for_moving_wheel>`
        (263 modes, ~2 s to solve, ~70 ms per paper-case run); the default 81-bay
        ``DiscreteTrack()`` has 520 modes and takes ~80 s to solve.
    wheel : Wheel, optional
        M_wx, M_wy (default: the paper's 595 kg and 865 kg) and optionally the wheel's modes at
        the contact (:class:`WheelModes`; split for rotation at ``speed`` when
        ``wheel.rotation`` is set): each mode adds two states driven by the contact forces, and
        the Hertz law and the creep damper see the contact point's motion (``docs/model.md``).
    contact : Contact, optional
        Hertz constant, creep law, head height, small mass, ... (default: the paper's values).
    outputs : sequence of str, optional
        The series to keep (names in :data:`OUTPUTS`; default all); the others are ``None`` in
        the result.  ``time``, ``roughness`` and ``in_contact`` are always kept.
    every : int, optional
        Keep samples ``0, every, 2 every, ...`` of the kept series (default 1: all).  The
        statistics still see every step.  A 20 s run at 2 us keeping two forces every 50th step
        needs ~3 MB of outputs instead of 800 MB.
    settle : float, optional
        Start of the statistics window, s (default :data:`wheelrail.paper.SETTLE` = 0.01 s, as
        :func:`wheelrail.ensemble` and :mod:`wheelrail.reproduce`): the start-up from static
        equilibrium is left out.  ``settle=0`` takes every sample.
    position : float, keyword-only
        On a :class:`~wheelrail.discrete.DiscreteTrack`: where the contact starts, a fraction of
        the central bay from its left sleeper (0 above a sleeper, 0.5 mid-span), as
        :meth:`~wheelrail.discrete.DiscreteTrack.vertical_receptance`.  The run starts at the
        static equilibrium there.
    moving : bool, keyword-only
        On a :class:`~wheelrail.discrete.DiscreteTrack`: False holds the contact at
        ``position`` (the creep damper still sees ``speed``): the track's receptance there,
        as the linear model at a fixed position sees it.

    Returns
    -------
    SimulationResult
        The kept series as float64 arrays of length ``ceil(n / every)`` (``in_contact``
        boolean), and the statistics.

    Raises
    ------
    InputError
        (a ``ValueError``) for bad input, naming the parameter (``.parameter``, ``.reason``;
        the rules of :mod:`wheelrail.validation`, the kernel's): an offset outside the rail head
        or a speed above the rail speed record (checked first: a value in the wrong unit is
        named, not the dt it would make too large), non-positive or non-finite masses, load,
        speed or contact constants, nu outside (-1, 0.5), non-finite, empty or 2-D roughness,
        a non-finite dt, malformed or unstable transfer functions, a dt beyond the stable
        limit, an unknown name in ``outputs``, ``every < 1`` or a negative ``settle``; on a
        discrete track a ``position`` outside [0, 1], or (naming ``track``) a run whose contact
        path, ``speed`` times the roughness's duration, reaches the track's absorbing end zone.
    MemoryError
        If the machine cannot hold the kept series (keep fewer, or fewer samples with ``every``).
    SimulationError
        (a ``RuntimeError``) if the state diverges while stepping (e.g. a large impact makes the
        creep damper stiffer than dt can follow); the message gives the time and the step, as do
        its attributes ``time`` (s) and ``step``.

    Notes
    -----
    The state starts at the exact static equilibrium under W with zero roughness (f_v = W,
    f_l = 0); a roughness that does not start at zero therefore gives a start-up transient (fade
    it in, see :func:`wheelrail.roughness.generate`).  Equations: wheel (5)-(6), Hertz contact
    (7), lateral contact (8), (11), (13) or (12), kinematics (9), torque (10), track (1)-(4).

    Examples
    --------
    >>> import numpy as np, wheelrail
    >>> dt = 2e-6
    >>> t = np.arange(5000) * dt
    >>> r = 2e-6 * np.sin(2 * np.pi * 900 * t)            # 2 um at 900 Hz
    >>> res = wheelrail.simulate(r, dt, load=100e3, offset=0.010)
    >>> res.vertical_force.shape
    (5000,)
    >>> bool(res.in_contact.all())
    True
    """
    # The model first: a units slip in the offset or the speed is named before dt is judged.
    discrete, moving = _discrete_track(track, position, moving)
    # On a discrete track the lateral, cross and torsional blocks are Table 2's.
    args, (track, wheel, contact) = _kernel_args(
        load, offset, speed, lateral, None if discrete is not None else track, wheel, contact
    )
    r = np.asarray(roughness)
    if r.ndim != 1:
        raise validation.error("roughness", f"expected a 1-D array, got shape {r.shape}")
    if r.dtype == bool or not (
        np.issubdtype(r.dtype, np.floating) or np.issubdtype(r.dtype, np.integer)
    ):
        raise validation.error("roughness", f"expected real numbers, got dtype {r.dtype}")
    # Contiguous and aligned (an unpickled array can be unaligned, which the kernel refuses).
    r = np.require(r, dtype=np.float64, requirements=["C", "A"])
    dt = validation.real("dt", dt)
    names = _outputs(outputs)
    every = _every(every)
    settle = validation.non_negative("settle", settle)
    # The RK4 stability limit of the linearised model (an eigenvalue problem, ~0.5 ms) depends only
    # on the model, so it is cached; a dt beyond it goes to the kernel's own check, which raises
    # the error with the limit and the limiting mode.
    limit = _stability_limit(
        track, wheel, contact, args["load"], args["offset"], args["speed"], args["lateral"]
    )
    if discrete is not None:
        return _simulate_discrete(
            r, dt, args, discrete, wheel, contact, limit, names, every, settle, position, moving
        )
    out = _core.simulate(
        r,
        dt,
        model=args,
        check_step=not dt <= limit,
        outputs=None if names is None else list(names),
        every=every,
        settle=settle_index(settle, dt) if dt > 0.0 else 0,
    )
    time = np.arange(0, r.size, every, dtype=np.float64) * dt
    return _result(out, time, r, dt, every, settle, args, track, wheel, contact)


def _result(
    out, time, r, dt, every, settle, args, track, wheel, contact, **extra
) -> SimulationResult:
    """The :class:`SimulationResult` of a kernel run: its output dict ``out`` (the kept series
    and the statistics, None for a full recording, computed on demand), the kept samples'
    ``time``, the roughness ``r`` and the run's parameters; ``extra`` are further fields."""
    statistics = out.pop("statistics")
    series = {name: out.get(name) for name in OUTPUTS}
    return SimulationResult(
        time=time,
        roughness=r[::every].copy(),
        **series,
        every=every,
        settle=settle,
        dt=dt,
        load=args["load"],
        offset=args["offset"],
        speed=args["speed"],
        lateral=args["lateral"],
        track=track,
        wheel=wheel,
        contact=contact,
        _statistics=statistics,
        **extra,
    )


def _moving_run(
    track, dt, args, limit, position, moving, samples
) -> tuple[float, float, dict[str, Any], bool]:
    """The moving kernel's inputs for a run of ``samples`` on a discrete track: the contact's
    start ``s_0`` (m, its path checked to stay between the end zones), its speed along the rail,
    the laid-out modes (:func:`wheelrail.moving.kernel_modes`; the eigen-solve is cached on the
    track) and whether the kernel must check ``dt`` (:func:`simulate` and
    :func:`wheelrail.ensemble` share it)."""
    path_speed = args["speed"] if moving else 0.0
    # The kernel's last step looks one step ahead (its stage positions of the step after).
    duration = max(samples, 1) * dt if dt > 0.0 else 0.0
    s0, _ = _moving.contact_path(track, position=position, speed=path_speed, duration=duration)
    modes = track.state_space_modes(fmax=_moving.MOVING_FMAX)
    # RK4 on every rail mode (|R(lam dt)| <= 1), besides the contact's limit on the continuous
    # track; otherwise the kernel checks and names the limiting mode.
    a = np.asarray(modes.lam) * dt
    amp = np.abs(1.0 + a * (1.0 + a * (0.5 + a * (1.0 / 6.0 + a / 24.0))))
    check = not (dt <= limit and bool(np.all(amp <= 1.0)))
    return s0, path_speed, _moving.kernel_modes(modes), check


def _simulate_discrete(
    r, dt, args, track, wheel, contact, limit, names, every, settle, position, moving
) -> SimulationResult:
    """:func:`simulate` on a :class:`~wheelrail.discrete.DiscreteTrack` (``src/moving.rs``)."""
    s0, path_speed, modes, check = _moving_run(track, dt, args, limit, position, moving, r.size)
    out = _core.simulate_moving(
        r,
        dt,
        model=args,
        modes=modes,
        start=s0,
        path_speed=path_speed,
        check_step=check,
        outputs=None if names is None else list(names),
        every=every,
        settle=settle_index(settle, dt) if dt > 0.0 else 0,
    )
    origin = float(track.sleeper_positions[track.central_bay])
    time = np.arange(0, r.size, every, dtype=np.float64) * dt
    return _result(
        out,
        time,
        r,
        dt,
        every,
        settle,
        args,
        track,
        wheel,
        contact,
        contact_position=(s0 - origin) + path_speed * time,
    )


def _outputs(outputs):
    """The names of ``outputs=`` (None: all), or InputError naming ``outputs``."""
    if outputs is None:
        return None
    if isinstance(outputs, str):
        outputs = (outputs,)
    try:
        names = tuple(outputs)
    except TypeError:
        raise validation.error(
            "outputs", f"expected a sequence of names such as ('vertical_force',), got {outputs!r}"
        ) from None
    unknown = [n for n in names if not isinstance(n, str) or n not in OUTPUTS]
    if unknown:
        raise validation.error(
            "outputs", f"unknown output {unknown[0]!r}; expected some of {OUTPUTS}"
        )
    # in_contact is kept always, as time and roughness (one byte a sample).
    return tuple(dict.fromkeys(names + ("in_contact",)))


def _every(every):
    every = validation.integer("every", every, minimum=1)
    return int(every)


def stable_time_step(
    *, load=100e3, offset=0.010, speed=SPEED, lateral=True, track=None, wheel=None, contact=None
) -> float:
    """The largest RK4 step (s) stable for the model linearised at static equilibrium.

    Every eigenvalue lambda of the Jacobian at static equilibrium must satisfy
    |R(lambda dt)| <= 1 with R the RK4 amplification polynomial.  For the paper's case the limit,
    about 8.6e-6 s, is set by the small mass on the creep damper (lambda ~ -c/m).  The creep damper
    grows with f_v^(2/3), so during impacts the limit shrinks; the kernel watches for that while
    stepping.  Use a step well below this limit for accuracy (2e-6 s for the paper's case).

    Examples
    --------
    >>> import wheelrail
    >>> round(wheelrail.stable_time_step() * 1e6, 2)   # us, the paper's case
    8.6
    >>> wheelrail.stable_time_step(contact=wheelrail.Contact(small_mass=2.0)) > 8.6e-6
    True
    """
    args, (track, wheel, contact) = _kernel_args(
        load, offset, speed, lateral, track, wheel, contact
    )
    return _stability_limit(
        track, wheel, contact, args["load"], args["offset"], args["speed"], args["lateral"]
    )


@functools.lru_cache(maxsize=256)
def _stability_limit(track, wheel, contact, load, offset, speed, lateral) -> float:
    # Keyed by the (immutable) track object itself, so a key can never refer to a dead object.
    args = _layout(load, offset, speed, lateral, track, wheel, contact)
    limit, _mode = _core.stability_limit(model=args)
    return float(limit)
