"""Rational transfer functions of the track at the contact point, eq. (1)-(4).

A :class:`TransferFunction` is H(s) = B(s)/A(s) with a monic denominator,
eq. (1): ``b`` holds b_1 ... b_(m+1) (highest power first) and ``a`` holds the full monic
denominator [1, a_1, ..., a_n].  A :class:`TrackModel` holds the four transfer functions the kernel
needs (H_v, H_ll, H_lt = H_tl, H_tt) and how they are realised in the time domain.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import _validation as validation
from ..paper import TABLE2
from .receptance_csv import write_receptance_csv

__all__ = ["FREQUENCY_SCALE", "PAPER_ORDERS", "REALISATIONS", "TrackModel", "TransferFunction"]

#: Frequency scale (rad/s) used to condition polynomial evaluation and root finding: the Table 2
#: coefficients span 1e-6 ... 1e55, which s / omega_0 with omega_0 = 2 pi 1 kHz brings near 1.
FREQUENCY_SCALE = 2.0 * np.pi * 1000.0


#: The paper's fitting orders (m, n) for (H_v, H_ll, H_lt, H_tt), Table 2.  (The text swaps the
#: cross and torsional labels; the table's coefficient counts are the authority.)
PAPER_ORDERS = ((3, 4), (7, 8), (9, 10), (13, 14))


#: Time-domain realisations offered by the kernel: ``"companion"`` is the paper's eq. (3);
#: ``"modal"`` is the real block-diagonal form built from the poles and residues.
REALISATIONS = ("companion", "modal")


def _coefficients(values, name: str) -> np.ndarray:
    arr = np.asarray(values)
    if arr.ndim != 1 or arr.size == 0:
        raise validation.error(
            name, f"expected a non-empty 1-D sequence of coefficients, got shape {arr.shape}"
        )
    if np.iscomplexobj(arr):
        raise validation.error(name, f"coefficients must be real, got {arr.tolist()}")
    arr = validation.finite_array(name, arr)
    return arr


@dataclass(frozen=True, eq=False)
class TransferFunction:
    """H(s) = B(s) / A(s) with monic A, eq. (1).

    Parameters
    ----------
    b : array_like
        Numerator coefficients b_1 ... b_(m+1), highest power of s first.
    a : array_like
        Denominator coefficients [1, a_1, ..., a_n], highest power first.  A leading coefficient
        other than 1 is divided out (of ``b`` too), so ``a`` is stored monic.
    name : str, optional
        A label used in messages (e.g. ``"vertical"``).

    Notes
    -----
    The kernel needs a strictly proper H (m < n): a numerator shorter than n coefficients is padded
    with leading zeros when realised.  Coefficients are kept at full double precision.

    Examples
    --------
    >>> tf = TransferFunction([2.0], [1.0, 3.0, 2.0], name="demo")   # 2 / ((s + 1)(s + 2))
    >>> tf.order, tf.dc_gain
    (2, 1.0)
    >>> np.round(tf.poles.real, 12).tolist()
    [-1.0, -2.0]
    """

    b: np.ndarray
    a: np.ndarray
    name: str = ""
    fit: object | None = field(default=None, compare=False)

    def __post_init__(self):
        label = self.name or "transfer function"
        b = _coefficients(self.b, f"{label}.b")
        a = _coefficients(self.a, f"{label}.a")
        if a[0] == 0.0:
            raise validation.error(
                f"{label}.a", "the leading denominator coefficient must not be zero, got 0"
            )
        if a.size < 2:
            raise validation.error(
                f"{label}.a", f"the denominator must have order n >= 1, got n = {a.size - 1}"
            )
        if b.size >= a.size:
            raise validation.error(
                f"{label}.b",
                f"the numerator order must be below the denominator order ({a.size - 1}): the "
                f"kernel needs a strictly proper H(s), got order {b.size - 1}",
            )
        lead = a[0]
        b = b / lead
        a = a / lead
        b.flags.writeable = False
        a.flags.writeable = False
        object.__setattr__(self, "b", b)
        object.__setattr__(self, "a", a)

    @classmethod
    def from_table(cls, b, a_tail, name: str = "") -> TransferFunction:
        """Build from the paper's layout: ``b`` and ``a_tail`` = (a_1, ..., a_n) (Table 2)."""
        return cls(np.asarray(b, dtype=float), np.concatenate(([1.0], a_tail)), name=name)

    @property
    def order(self) -> int:
        """n, the denominator order."""
        return self.a.size - 1

    @property
    def padded_numerator(self) -> np.ndarray:
        """b padded with leading zeros to n coefficients (b_1 ... b_n of eq. 3)."""
        return np.concatenate((np.zeros(self.order - self.b.size), self.b))

    def _scaled(self, w0: float):
        n = self.order
        a_hat = self.a / w0 ** np.arange(n + 1)
        bp = self.padded_numerator
        b_hat = bp / w0 ** np.arange(n)
        return a_hat, b_hat

    @property
    def pole_scale(self) -> float:
        """omega_p = |a_n|^(1/n), rad/s: the geometric mean of the pole magnitudes, the scale on
        which the poles are computed, as the kernel computes them (``TransferFunction::scale``,
        ``src/tf.rs``), so that Python and the kernel judge the same roots."""
        w = abs(float(self.a[-1])) ** (1.0 / self.order)
        return w if np.isfinite(w) and w > 0.0 else FREQUENCY_SCALE

    @property
    def poles(self) -> np.ndarray:
        """The roots of A(s), rad/s, sorted by magnitude (computed on s / :attr:`pole_scale`)."""
        w = self.pole_scale
        a_hat, _ = self._scaled(w)
        p = np.roots(a_hat) * w
        return p[np.argsort(np.abs(p), kind="stable")]

    @property
    def residues(self) -> np.ndarray:
        """Residues B(p)/A'(p) at :attr:`poles` (simple poles assumed)."""
        w = self.pole_scale
        a_hat, b_hat = self._scaled(w)
        p_hat = self.poles / w
        return np.polyval(b_hat, p_hat) / np.polyval(np.polyder(a_hat), p_hat)

    @property
    def dc_gain(self) -> float:
        """H(0) = b_(m+1) / a_n (static compliance)."""
        return float(self.b[-1] / self.a[-1])

    def __call__(self, s) -> np.ndarray:
        """H(s) at complex s (rad/s)."""
        s_hat = np.asarray(s, dtype=complex) / FREQUENCY_SCALE
        a_hat, b_hat = self._scaled(FREQUENCY_SCALE)
        return np.polyval(b_hat, s_hat) / (FREQUENCY_SCALE * np.polyval(a_hat, s_hat))

    def freqresp(self, f) -> np.ndarray:
        """The frequency response H(2 pi i f) at frequencies ``f`` in Hz."""
        return self(2j * np.pi * np.asarray(f, dtype=float))

    def check_stable(self, name: str | None = None) -> None:
        """Raise :class:`~wheelrail.InputError` naming the pole if any has Re(p) >= 0.

        The one pole check of the package (:func:`wheelrail._validation.stable_poles`), made
        when a :class:`TrackModel` is built; ``name`` labels the error (default :attr:`name`).

        Examples
        --------
        >>> TransferFunction([1.0], [1.0, -2.0], name="unstable").check_stable()
        ... # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        wheelrail.InputError: unstable: pole not in the left half-plane (...), got 2+0j rad/s ...
        """
        validation.stable_poles(name or self.name or "transfer function", self.poles)

    def __repr__(self) -> str:
        return (
            f"TransferFunction(name={self.name!r}, num_order={self.b.size - 1}, order={self.order})"
        )


_NAMES = ("vertical", "lateral", "cross", "torsional")


@dataclass(frozen=True, eq=False)
class TrackModel:
    """The four track transfer functions at the contact point, section 3.

    Parameters
    ----------
    vertical : TransferFunction
        H_v, vertical rail displacement at the head centre per vertical force, m/N.
    lateral : TransferFunction
        H_ll, lateral head-centre displacement per lateral force, m/N.
    cross : TransferFunction
        H_lt = H_tl, lateral displacement per torque (= rotation per lateral force), m/(N m).
    torsional : TransferFunction
        H_tt, head rotation per torque, rad/(N m).
    realisation : {"companion", "modal"}
        How the kernel realises each transfer function in the time domain: the paper's companion
        form eq. (3), or the real block-diagonal modal form from poles and residues (default;
        better conditioned, the same response).

    Examples
    --------
    >>> track = TrackModel.paper()
    >>> [tf.order for tf in track.transfer_functions()], track.realisation
    ([4, 8, 10, 14], 'modal')
    >>> track.replace(realisation="companion").realisation
    'companion'
    """

    vertical: TransferFunction
    lateral: TransferFunction
    cross: TransferFunction
    torsional: TransferFunction
    realisation: str = "modal"

    def __post_init__(self):
        for name in _NAMES:
            tf = getattr(self, name)
            if not isinstance(tf, TransferFunction):
                raise validation.error(
                    f"track.{name}", f"expected a TransferFunction, got {type(tf).__name__}"
                )
            if tf.name != name:
                tf = TransferFunction(tf.b, tf.a, name=name, fit=tf.fit)
                object.__setattr__(self, name, tf)
            tf.check_stable(f"track.{name}")
        if self.realisation not in REALISATIONS:
            raise validation.error(
                "track.realisation", f"expected one of {REALISATIONS}, got {self.realisation!r}"
            )

    @classmethod
    def paper(cls, realisation: str = "modal") -> TrackModel:
        """The paper's equivalent track models, Table 2, exactly as printed."""
        v, ll, lt, tt = (
            TransferFunction.from_table(TABLE2[k]["b"], TABLE2[k]["a"], name=k) for k in _NAMES
        )
        return cls(v, ll, lt, tt, realisation=realisation)

    def replace(self, **changes) -> TrackModel:
        """Return a copy with the named fields changed."""
        fields = {k: getattr(self, k) for k in (*_NAMES, "realisation")}
        fields.update(changes)
        return TrackModel(**fields)

    def transfer_functions(self) -> tuple[TransferFunction, ...]:
        """(H_v, H_ll, H_lt, H_tt)."""
        return tuple(getattr(self, k) for k in _NAMES)

    def freqresp(self, f) -> tuple[np.ndarray, ...]:
        """(H_v, H_ll, H_lt, H_tt) at frequencies ``f`` in Hz, each a complex array like ``f``."""
        return tuple(tf.freqresp(f) for tf in self.transfer_functions())

    def to_csv(self, path, f) -> None:
        """Write this model's responses (H_v, H_ll, H_lt, H_tt) at ``f`` (Hz) in the layout
        :func:`wheelrail.track.fitting.fit_track_csv` reads (:mod:`wheelrail.track.receptance_csv`),
        17
        significant digits."""
        write_receptance_csv(path, f, *self.freqresp(f))
