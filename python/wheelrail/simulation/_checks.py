"""The model's input rules: the wheel, contact and track parameter objects and the whole model
as the kernel accepts it (``src/model.rs``, ``src/contact.rs``), written once so that
:func:`wheelrail.simulate`, :func:`wheelrail.ensemble` and the linear model accept and refuse the
same parameter sets.  The primitive checks they build on are in :mod:`wheelrail._validation`."""

from __future__ import annotations

from typing import Any

from .._core import InputError  # noqa: F401  (the doctests' name)
from .._validation import (
    boolean,
    error,
    instance,
    load,
    offset,
    one_of,
    poisson_ratio,
    positive,
    real,
    speed,
)
from ..contact import CREEP_LAWS, Contact
from ..track.discrete import DiscreteTrack
from ..wheel.parameters import DEFAULT_RADIUS, Wheel

__all__ = [
    "DISCRETE_TAKERS",
    "contact",
    "friction",
    "model",
    "radius",
    "refuse_discrete",
    "track",
    "wheel",
]


def wheel(value: Any) -> Wheel:
    """A :class:`~wheelrail.Wheel` (None: the paper's) with positive masses (``src/model.rs``)."""
    w = Wheel() if value is None else instance("wheel", value, Wheel)
    positive("wheel.vertical_mass", w.vertical_mass)
    positive("wheel.lateral_mass", w.lateral_mass)
    positive("wheel.radius", w.radius)
    return w


def contact(value: Any) -> Contact:
    """A :class:`~wheelrail.Contact` (None: the paper's) checked as ``Contact::validate``
    (``src/contact.rs``): every constant positive and nu in (-1, 0.5), whatever the creep law."""
    c = Contact() if value is None else instance("contact", value, Contact)
    one_of("contact.creep_law", c.creep_law, CREEP_LAWS)
    positive("contact.hertz_constant", c.hertz_constant)
    positive("contact.youngs_modulus", c.youngs_modulus)
    poisson_ratio("contact.poisson_ratio", c.poisson_ratio)
    positive("contact.head_height", c.head_height)
    positive("contact.small_mass", c.small_mass)
    positive("contact.lateral_stiffness_ratio", c.lateral_stiffness_ratio)
    positive("contact.creep_coefficient", c.creep_coefficient)
    positive("contact.wheel_radius", c.wheel_radius)
    friction("contact.friction", c.friction)
    return c


def friction(name: str, value: Any) -> float | None:
    """None (the paper's unbounded creep law) or a friction coefficient, finite in (0, 2]
    (``Contact::validate``)."""
    if value is None:
        return None
    mu = real(name, value)
    if not (0.0 < mu <= 2.0):
        raise error(name, f"expected None or a friction coefficient in (0, 2], got {value!r}")
    return mu


def radius(w: Wheel, c: Contact) -> Contact:
    """The contact with the wheel's radius: :attr:`Wheel.radius` is the one spelling, and
    :attr:`Contact.wheel_radius` still works; set away from the paper's 0.46 m in both, they must
    agree (an InputError naming ``wheel.radius``).

    Examples
    --------
    >>> radius(Wheel(radius=0.5), Contact()).wheel_radius
    0.5
    >>> radius(Wheel(), Contact(wheel_radius=0.4)).wheel_radius
    0.4
    """
    if w.radius == DEFAULT_RADIUS or w.radius == c.wheel_radius:
        return c
    if c.wheel_radius != DEFAULT_RADIUS:
        raise error(
            "wheel.radius",
            f"disagrees with contact.wheel_radius = {c.wheel_radius} m (the same radius, "
            f"Wheel.radius its one spelling): give one, got {w.radius} m",
        )
    return c.replace(wheel_radius=float(w.radius))


#: The entry points that take a :class:`~wheelrail.DiscreteTrack` (the rail on discrete
#: sleepers): the contact moving over it, or (the linear model) held at a position.
DISCRETE_TAKERS = (
    "wheelrail.simulate()",
    "wheelrail.ensemble()",
    "wheelrail.sweep()",
    "wheelrail.impact_study()",
    "wheelrail.stable_time_step()",
    "wheelrail.analysis.linear.transfer_functions() (at a fixed position)",
)


def refuse_discrete(value: Any, where: str, instead: str) -> None:
    """The one refusal of a :class:`~wheelrail.DiscreteTrack` where only a
    :class:`~wheelrail.TrackModel` will do: an InputError naming ``track`` that says what
    needs the TrackModel (``where``), which entry points take a DiscreteTrack, and what to use
    instead (``instead``).

    Examples
    --------
    >>> from wheelrail.track.discrete import DiscreteTrack
    >>> try:
    ...     refuse_discrete(DiscreteTrack(n_bays=5, end_bays=1), "f()", "use g()")
    ... except InputError as exc:
    ...     print(exc.reason[:60])
    f() needs a wheelrail.TrackModel (rational transfer function
    """
    if isinstance(value, DiscreteTrack):
        raise error(
            "track",
            f"{where} needs a wheelrail.TrackModel (rational transfer functions of the rail at "
            f"the contact); a DiscreteTrack (the rail on discrete sleepers) is taken by "
            f"{', '.join(DISCRETE_TAKERS)}; {instead}, got DiscreteTrack",
        )


def track(
    value: Any,
    default,
    cls: type,
    *,
    where: str = "this entry point",
    instead: str = "pass a wheelrail.TrackModel (e.g. fit_track to the discrete track's "
    "receptance)",
) -> Any:
    """A ``cls`` (:class:`~wheelrail.TrackModel`; None: ``default()``): its poles were checked
    when it was built.  A DiscreteTrack is refused by :func:`refuse_discrete`."""
    refuse_discrete(value, where, instead)
    return default() if value is None else instance("track", value, cls)


def model(
    load_, offset_, speed_, lateral, track_, wheel_, contact_, *, default_track, track_type
) -> tuple[float, float, float, bool, Any, Wheel, Contact]:
    """Check a model's parameters with the kernel's rules plus the units checks.

    Returns ``(load, offset, speed, lateral, track, wheel, contact)`` with the scalars as floats
    and the parameter groups filled in (None: the paper's).  The order of the checks is the order
    a user would want to hear about them: the operating point first (where a unit slip shows),
    then the parameter groups.  ``default_track()`` gives the track for None; ``track_type`` is
    :class:`~wheelrail.TrackModel`.

    Examples
    --------
    >>> from wheelrail import TrackModel
    >>> load, offset, speed, lateral, track, wheel, contact = model(
    ...     100e3, 0.03, 40.0, True, None, None, None,
    ...     default_track=TrackModel.paper, track_type=TrackModel)
    >>> offset, wheel.vertical_mass, track.realisation
    (0.03, 595.0, 'modal')
    """
    checked = (
        load(load_),
        offset(offset_),
        speed(speed_),
        boolean("lateral", lateral),
        track(track_, default_track, track_type),
        wheel(wheel_),
        contact(contact_),
    )
    return (*checked[:6], radius(checked[5], checked[6]))
