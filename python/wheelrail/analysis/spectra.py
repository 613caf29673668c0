"""One-third-octave bands (IEC 61260-1, base 10) and the band levels of a time series.

The paper (Wu & Thompson 2002) gives its roughness input as a one-third-octave spectrum (section 5,
Figure 7) and shows its results as one-third-octave spectra (Figure 11). This module provides
both halves of that: the band definitions and :func:`third_octave`, the band analysis of a
sampled signal.

Bands are numbered by an integer ``n`` relative to 1 kHz:

* exact centre frequency ``f_c = 1000 * 10**(n/10)`` Hz,
* band edges ``f_c * 10**(-1/20)`` and ``f_c * 10**(+1/20)``, so that consecutive bands share an
  edge and together cover the frequency axis without gaps,
* nominal label as printed on a spectrum (..., 50, 63, 80, 100, 125, ..., 5000, ...).

A band is the half-open interval ``[lower, upper)``: a frequency exactly on an edge belongs to the
upper band. :mod:`wheelrail.excitation.roughness` uses the same rule (and the same arithmetic) when
it
distributes a band's power over narrow-band lines, so a generated series analysed here gives back
its band levels to rounding error.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.fft

from .. import _validation as validation
from .._bands import RELATIVE_WIDTH, band_edges, band_number, edge, exact_centre, nominal_centre

__all__ = [
    "BandLevels",
    "WINDOWS",
    "band_edges",
    "band_number",
    "exact_centre",
    "fft_length",
    "nominal_centre",
    "third_octave",
]


class BandLevels(NamedTuple):
    """One-third-octave band levels, as returned by :func:`third_octave`.

    Unpacks as ``centres, levels = third_octave(...)``.

    Attributes
    ----------
    centres : numpy.ndarray
        Nominal band centre frequencies, Hz (the labels 50, 63, 80, ...).
    levels : numpy.ndarray
        Band levels, dB re the ``reference`` given to :func:`third_octave`.
    """

    centres: np.ndarray
    levels: np.ndarray


#: Windows :func:`third_octave` accepts.
WINDOWS = ("rectangular", "hann")


def fft_length(n) -> int:
    """The largest length ``N <= n`` of the form ``2^a 3^b 5^c`` (an ensemble's analysed record).

    :func:`wheelrail.ensemble` (and :func:`wheelrail.sweep`) analyse the last ``fft_length(m)``
    of the ``m`` samples after ``settle`` in bands, so that the kernel's FFT is a fast
    mixed-radix one: ``third_octave(x[settle:][-fft_length(m):], dt, window="hann")`` is what
    they report.  The paper case's 50,001 samples (0.11 s - 10 ms at 2 us; 3 x 7 x 2381, 2381
    prime) become 50,000 = 2^4 5^5: one sample less, and half the cost of the transform.

    Parameters
    ----------
    n : int
        Number of samples available (>= 1).

    Returns
    -------
    int
        The largest 5-smooth integer not above ``n``.

    Examples
    --------
    >>> fft_length(50001), fft_length(7501), fft_length(1024)
    (50000, 7500, 1024)
    """
    n = validation.integer("n", n, minimum=1)
    best, p2 = 1, 1
    while p2 <= n:
        p3 = p2
        while p3 <= n:
            p5 = p3
            while p5 <= n:
                best = max(best, p5)
                p5 *= 5
            p3 *= 3
        p2 *= 2
    return int(best)


def _band_range(size, dt, fmin=None, fmax=None):
    """The bands ``n_lo ... n_hi`` that :func:`third_octave` reports for ``size`` samples at ``dt``.

    Shared with :mod:`wheelrail.studies.montecarlo`, whose kernel analyses series of one length in
    the same
    bands. ``dt`` must already be validated.
    """
    df = 1.0 / (size * dt)
    nyquist = 0.5 / dt

    # Bands that can be resolved: at least one line, and wholly below Nyquist. A band at least df
    # wide always contains a line; narrower bands are checked line by line below.
    n_top = int(band_number(nyquist))
    if edge(n_top + 1) > nyquist:
        n_top -= 1
    if fmin is None:
        # lowest band at least df wide: width(n) = f_c(n) (10^(1/20) - 10^(-1/20))
        n_lo = int(np.ceil(10.0 * np.log10(df / (1000.0 * RELATIVE_WIDTH))))
        while edge(n_lo + 1) - edge(n_lo) < df:
            n_lo += 1
        while edge(n_lo) - edge(n_lo - 1) >= df:
            n_lo -= 1
    else:
        n_lo = int(band_number(validation.positive("fmin", fmin)))
    if fmax is None:
        n_hi = n_top
    else:
        n_hi = int(band_number(validation.positive("fmax", fmax)))
        if n_hi > n_top:
            raise validation.error(
                "fmax",
                f"selects the {nominal_centre(n_hi):g} Hz band, whose upper edge "
                f"{edge(n_hi + 1):.6g} Hz is above the Nyquist frequency {nyquist:.6g} Hz (use a "
                f"smaller fmax or a smaller dt), got {fmax!r}",
            )
    if fmin is not None and fmax is not None and n_lo > n_hi:
        raise validation.error("fmin", f"must not be above fmax = {fmax!r}, got {fmin!r}")
    if fmin is not None and n_lo > n_hi:
        raise validation.error(
            "fmin",
            "selects a band above the highest band below the Nyquist frequency "
            f"{nyquist:.6g} Hz (use a smaller fmin or a smaller dt), got {fmin!r}",
        )
    if n_lo > n_hi:
        raise validation.error(
            "x",
            "too short to resolve any band below the Nyquist frequency: the line spacing is "
            f"{df:.6g} Hz, got {size} samples at dt = {dt!r} s",
        )
    return n_lo, n_hi


class _DefaultWindow(str):
    """The ``window`` of a call that gives none: ``"rectangular"`` today, with a
    ``FutureWarning`` (the default becomes ``"hann"``)."""

    def __repr__(self) -> str:
        return "'rectangular' (becoming 'hann')"


_DEFAULT_WINDOW = _DefaultWindow("rectangular")


def third_octave(
    x, dt, *, reference=1.0, fmin=None, fmax=None, window: str = _DEFAULT_WINDOW
) -> BandLevels:
    """One-third-octave band levels of a sampled signal (the presentation of Figure 11).

    The power of each FFT line of ``x`` (one-sided, so that the lines add up to the mean square,
    Parseval) is summed over the lines ``f_k = k / (N dt)`` with ``lower <= f_k < upper`` of each
    band. The DC line belongs to no band, so the band powers add up to the variance of the part of
    ``x`` that lies within the analysed bands. By default no window is applied: the result is
    exact for a series that holds whole periods of every component (such as one period of
    :func:`wheelrail.excitation.synthesis.generate`); otherwise the usual leakage applies, and
    ``window="hann"`` is the better choice.

    The default will become ``"hann"``, the window of the ensembles and sweeps
    (:func:`wheelrail.ensemble`), so that one call means one analysis everywhere: today a call
    without ``window`` is rectangular and warns (a ``FutureWarning``, once); pass
    ``window="rectangular"`` to keep today's levels.

    Parameters
    ----------
    x : array_like, shape (N,)
        Real, finite signal sampled at ``t = i * dt`` (e.g. roughness or displacement in m, force
        in N).
    dt : float
        Sampling interval, s (> 0).
    reference : float, optional
        Reference rms value for the decibels: 1e-6 for roughness and displacement (dB re 1 um), 1
        (the default) for force (dB re 1 N).
    fmin, fmax : float, optional
        Lowest and highest band to report, given as any frequency in the band (a nominal centre
        such as 63 selects the 63 Hz band). Every requested band must contain at least one FFT
        line (``N * dt`` long enough) and lie wholly below the Nyquist frequency ``1 / (2 dt)``;
        otherwise :class:`InputError` is raised rather than a level that would be wrong. By
        default the range is every band that satisfies both: from the lowest band at least one
        line spacing ``1 / (N dt)`` wide up to the highest band whose upper edge is at or below
        the Nyquist frequency.
    window : {"rectangular", "hann"}, optional
        ``"rectangular"`` (today's default, with a ``FutureWarning``: the default becomes
        ``"hann"``): the record as it is. ``"hann"``: the mean is removed,
        the record is multiplied by the periodic Hann window ``w_i = sin^2(pi i / N)``, and the
        line powers are divided by ``mean(w^2) = 3/8``, so that a band's level is the mean square
        of a stationary signal in the band (power, not amplitude, normalisation). Leakage then
        falls off as ``1/f^6`` away from a strong component instead of ``1/f^2``, at the price of
        a main lobe four lines wide: a band with fewer than about four lines is smeared into its
        neighbours. A component exactly on an FFT line whose neighbouring lines lie in the same
        band keeps its level exactly.

    Returns
    -------
    BandLevels
        ``(centres, levels)``: the nominal centre frequencies (Hz) and the band levels
        ``10 log10(P_band / reference**2)`` (dB). A band whose lines hold no power at all (e.g. a
        zero signal) has level ``-inf``.

    Raises
    ------
    InputError
        If ``x`` is not a finite 1-D array of at least 2 samples, ``dt`` or ``reference`` is not
        finite and positive, ``fmin > fmax``, a requested band cannot be resolved (named as
        ``fmin`` or ``fmax``), or ``window`` is not one of :data:`WINDOWS`.

    Examples
    --------
    A 1 um-amplitude sine at 1 kHz, 100 whole periods, has an rms of 1/sqrt(2) um: -3.01 dB re
    1 um in the 1 kHz band.

    >>> import numpy as np
    >>> dt = 1e-5
    >>> x = 1e-6 * np.sin(2 * np.pi * 1000.0 * dt * np.arange(10000))
    >>> centres, levels = third_octave(
    ...     x, dt, reference=1e-6, fmin=800, fmax=1250, window="rectangular")
    >>> centres.tolist(), np.round(levels, 2).tolist()[1]
    ([800.0, 1000.0, 1250.0], -3.01)
    """
    x = validation.finite_array("x", x, ndim=1, min_size=2)
    dt = validation.positive("dt", dt)
    reference = validation.positive("reference", reference)
    default = window is _DEFAULT_WINDOW
    if default:
        window = "rectangular"  # a plain str from here on
    validation.one_of("window", window, WINDOWS)
    size = x.size
    df = 1.0 / (size * dt)
    n_lo, n_hi = _band_range(size, dt, fmin, fmax)
    if default:  # after the checks: a bad argument is named first
        validation.deprecated(
            "third_octave.window",
            "third_octave: the default window becomes 'hann' (as the ensembles'); pass "
            "window='rectangular' to keep today's levels, or window='hann'",
            FutureWarning,
        )

    if window == "hann":
        # periodic (DFT-even) Hann window; dividing by mean(w^2) keeps the mean square of a
        # stationary signal (Parseval for the windowed record), so band powers stay band powers.
        # The mean is removed first: the window would otherwise leak it into line 1.
        w = np.sin(np.pi * np.arange(size) / size) ** 2
        spectrum = scipy.fft.rfft((x - np.mean(x)) * w)
        power = (spectrum.real**2 + spectrum.imag**2) / (float(size) ** 2 * np.mean(w**2))
    else:
        spectrum = scipy.fft.rfft(x)
        power = (spectrum.real**2 + spectrum.imag**2) / float(size) ** 2
    # One-sided: every line except DC and (for even N) Nyquist stands for two two-sided lines.
    power[1 : (size + 1) // 2] *= 2.0

    bands = np.arange(n_lo, n_hi + 1)
    edges = edge(np.arange(n_lo, n_hi + 2))
    # First line at or above each edge: f_k >= edge  <=>  k >= edge / df. Compare in frequency,
    # with the same arithmetic as the line frequencies of wheelrail.roughness.
    first = np.searchsorted(np.arange(power.size) * df, edges, side="left")
    count = np.diff(first)
    if np.any(count == 0):
        empty = np.asarray(bands[count == 0])
        raise validation.error(
            "fmin",
            f"selects bands with no FFT line (the {nominal_centre(empty[0]):g} Hz band is "
            f"narrower than the line spacing {df:.6g} Hz of a {size * dt:.6g} s series; use a "
            f"longer series or a higher fmin), got {fmin!r}",
        )
    band_power = np.add.reduceat(power[: first[-1]], first[:-1])
    with np.errstate(divide="ignore"):
        levels = 10.0 * np.log10(np.maximum(band_power, 0.0) / reference**2)
    return BandLevels(np.asarray(nominal_centre(bands), dtype=float), levels)
