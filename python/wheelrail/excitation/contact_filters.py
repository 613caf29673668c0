"""The contact filter: how the finite contact patch attenuates short-wavelength roughness.

Every rolling-noise method passes the combined roughness through a contact filter before it
excites the wheel and rail: the contact patch, ~10-15 mm long, averages out roughness of shorter
wavelength.  Two filters:

* ``method="cnossos"`` -- the table of the EU common noise assessment method CNOSSOS-EU (Commission
  Directive (EU) 2015/996, Annex, Appendix G, as amended by Commission Delegated Directive (EU)
  2021/1226): A_3 in one-third-octave wavelength bands 2000 mm ... 0.8 mm for wheel diameters 360,
  680 and 920 mm and **wheel** loads 25, 50 and 100 kN.  Shipped in
  ``wheelrail/data/cnossos_contact_filter.csv`` with its provenance.
* ``method="hertz"`` -- the analytic filter of the Hertz contact ellipse for roughness incoherent
  across the patch width (Remington 1987), with the semi-axis along the rail from Hertz theory.

``load`` is always the **wheel** load W (N), the ``load`` of :func:`wheelrail.simulate`, and the
CNOSSOS columns are read at W: the machine-readable copy of the table labels its columns "Wheel
load 25/50/100 kN", and the analytic Hertz filter agrees with the table read at W (3.7 dB rms over
4-60 mm) better than read at W/2 (5.5 dB; tested).  Details, formulas and a comparison of the
two: ``docs/impacts.md``.
"""

from __future__ import annotations

import functools
import math
from importlib import resources
from typing import Any

import numpy as np
import scipy.special

from .. import _validation as validation
from ..paper import CONTACT

__all__ = [
    "CNOSSOS_DIAMETERS",
    "CNOSSOS_WHEEL_LOADS",
    "cnossos_table",
    "contact_filter",
    "hertz_semi_axes",
]

METHODS = ("cnossos", "hertz")


#: Wheel loads of the CNOSSOS table, N, at the 920 mm wheel.
CNOSSOS_WHEEL_LOADS = (25e3, 50e3, 100e3)


#: Wheel diameters of the CNOSSOS table, m, at the 50 kN axle load.
CNOSSOS_DIAMETERS = (0.360, 0.680, 0.920)


#: Relative slack at the table's edges (a 460 mm radius is 920 mm to rounding).
_EDGE = 1e-9


#: Gauss-Legendre nodes for the strip integral of the Hertz filter: the integrand oscillates
#: ~ka/pi times over the patch; max(400, 4 ka) nodes integrate it to ~1e-10 (tested against
#: adaptive quadrature up to ka = 50; ka = 60 is the 0.8 mm band for a 7 mm semi-axis).
_NODES = 400


# The package's scalar checks (one grammar, .parameter and .reason set).
_positive = validation.positive


def cnossos_rows() -> tuple[np.ndarray, dict[tuple[float, float], np.ndarray]]:
    """(wavelengths m (descending), {(wheel load N, diameter m): levels dB})."""
    text = resources.files("wheelrail").joinpath("data").joinpath("cnossos_contact_filter.csv")
    rows = [line for line in text.read_text("utf-8").splitlines() if not line.startswith("#")]
    header = rows[0].split(",")
    data = np.array([[float(v) for v in r.split(",")] for r in rows[1:]])
    columns = {}
    for j, name in enumerate(header[1:], start=1):
        # wheel50kN_d360mm
        wheel, diameter = name.split("_")
        key = (float(wheel[5:-2]) * 1e3, float(diameter[1:-2]) * 1e-3)
        columns[key] = data[:, j]
    return data[:, 0] * 1e-3, columns


def cnossos_table() -> tuple[np.ndarray, dict[tuple[float, float], np.ndarray]]:
    """The shipped CNOSSOS-EU contact filter table.

    Returns
    -------
    wavelengths : numpy.ndarray
        Nominal band centre wavelengths, m, from 2 m down to 0.8 mm.
    columns : dict
        ``{(wheel_load_N, wheel_diameter_m): A_3 levels in dB}``, one array per tabulated column.

    Examples
    --------
    >>> wl, cols = cnossos_table()
    >>> sorted(cols)[0], float(cols[(100e3, 0.92)][-1])
    ((25000.0, 0.92), -30.2)
    """
    wl, cols = cnossos_rows()
    return wl.copy(), {k: v.copy() for k, v in cols.items()}


def _exact_centre(nominal):
    """Exact one-third-octave centre 10**(j/10) m of nominal wavelength labels (m)."""
    return 10.0 ** (np.round(10.0 * np.log10(nominal)) / 10.0)


def _cnossos(wavelengths, load, wheel_radius):
    diameter = 2.0 * wheel_radius
    lo_l, hi_l = CNOSSOS_WHEEL_LOADS[0], CNOSSOS_WHEEL_LOADS[-1]
    if not (lo_l * (1 - _EDGE) <= load <= hi_l * (1 + _EDGE)):
        raise validation.error(
            "load",
            f"the CNOSSOS table covers wheel loads W = 25-100 kN; got W = {load!r} N "
            f"({load / 1e3:g} kN); use method='hertz' outside it",
        )
    lo_d, hi_d = CNOSSOS_DIAMETERS[0], CNOSSOS_DIAMETERS[-1]
    if not (lo_d * (1 - _EDGE) <= diameter <= hi_d * (1 + _EDGE)):
        raise validation.error(
            "wheel_radius",
            f"the CNOSSOS table covers wheel diameters 360-920 mm; got a radius of "
            f"{wheel_radius!r} m (diameter {diameter * 1e3:g} mm); use method='hertz' outside it",
        )
    wheel_load = min(max(load, lo_l), hi_l)
    diameter = min(max(diameter, lo_d), hi_d)
    nominal, cols = cnossos_rows()
    centres = _exact_centre(nominal)
    # shortest band's lower edge: below it the table says nothing
    shortest = centres[-1] * 10.0 ** (-0.05)
    if np.any(wavelengths < shortest * (1 - _EDGE)):
        bad = float(wavelengths[wavelengths < shortest * (1 - _EDGE)].min())
        raise validation.error(
            "wavelengths",
            f"the CNOSSOS table ends at the 0.8 mm band (lower edge "
            f"{shortest * 1e3:.3g} mm); got {bad!r} m",
        )

    def column_at(key):
        return np.interp(
            np.log10(wavelengths), np.log10(centres[::-1]), cols[key][::-1]
        )  # constant beyond the band centres at both ends (0 dB at the long end)

    # Along the load line (920 mm): linear in log(wheel load); along the diameter line (50 kN):
    # linear in diameter.  Elsewhere in the box, the two increments add about the common column
    # (50 kN, 920 mm), which is exact on both tabulated lines.
    logs = np.log10(CNOSSOS_WHEEL_LOADS)
    la = math.log10(wheel_load)
    k = 0 if la <= logs[1] else 1
    t = (la - logs[k]) / (logs[k + 1] - logs[k])
    by_load = (1 - t) * column_at((CNOSSOS_WHEEL_LOADS[k], 0.92)) + t * column_at(
        (CNOSSOS_WHEEL_LOADS[k + 1], 0.92)
    )
    m = 0 if diameter <= CNOSSOS_DIAMETERS[1] else 1
    u = (diameter - CNOSSOS_DIAMETERS[m]) / (CNOSSOS_DIAMETERS[m + 1] - CNOSSOS_DIAMETERS[m])
    by_diameter = (1 - u) * column_at((50e3, CNOSSOS_DIAMETERS[m])) + u * column_at(
        (50e3, CNOSSOS_DIAMETERS[m + 1])
    )
    out = by_load + by_diameter - column_at((50e3, 0.92))
    return np.minimum(out, 0.0)


# --------------------------------------------------------------------------------------- Hertz
def hertz_semi_axes(
    load,
    *,
    wheel_radius=0.46,
    rail_radius=0.3,
    youngs_modulus=CONTACT["E"],
    poisson_ratio=CONTACT["nu"],
) -> tuple[float, float]:
    """Semi-axes of the Hertz contact ellipse of a wheel on a rail head.

    The wheel (rolling radius R, flat across the tread) on the rail (straight along its length,
    head radius r across it) is the Hertz problem of two bodies with relative principal curvatures
    ``A = 1/(2R)`` (along the rail) and ``B = 1/(2r)`` (across it).  With the pressure
    ``p0 sqrt(1 - x^2/a^2 - y^2/b^2)``, identical materials (``1/E* = 2(1 - nu^2)/E``) and, for
    ``a >= b``, eccentricity ``e^2 = 1 - b^2/a^2`` (Hertz's solution for an elliptical contact;
    Johnson, *Contact Mechanics*, 1985, section 4.2):

        B / A = ((a/b)^2 E(e) - K(e)) / (K(e) - E(e))
        a^3   = 3 W (K(e) - E(e)) / (2 pi E* e^2 A)

    with K, E the complete elliptic integrals; for ``A > B`` the roles of a and b swap.  The
    circular case (R = r) is ``a = (3 W R / (4 E*))^(1/3)``.

    Parameters
    ----------
    load : float
        W, the wheel load, N.
    wheel_radius : float
        R, m (default 0.46).
    rail_radius : float
        r, the transverse radius of the rail head, m (default 0.3).
    youngs_modulus, poisson_ratio : float
        E (Pa) and nu of wheel and rail (default the paper's 2.1e11 Pa and 0.3).

    Returns
    -------
    a, b : float
        The semi-axes along and across the rail, m.

    Raises
    ------
    InputError
        If any argument is not finite and positive (``poisson_ratio`` in (-1, 0.5), as
        :class:`~wheelrail.Contact` requires).

    Examples
    --------
    >>> a, b = hertz_semi_axes(100e3)                 # the paper's case, W = 100 kN
    >>> round(a * 1e3, 2), round(b * 1e3, 2)          # mm
    (7.16, 5.39)
    """
    load = _positive("load", load)
    rw = _positive("wheel_radius", wheel_radius)
    rr = _positive("rail_radius", rail_radius)
    e_mod = _positive("youngs_modulus", youngs_modulus)
    nu = validation.poisson_ratio("poisson_ratio", poisson_ratio)
    e_star = e_mod / (2.0 * (1.0 - nu * nu))
    big, small = 1.0 / (2.0 * min(rw, rr)), 1.0 / (2.0 * max(rw, rr))  # curvatures B >= A
    ratio = big / small
    if ratio - 1.0 < 1e-12:
        a = float((3.0 * load * rw / (4.0 * e_star)) ** (1.0 / 3.0))
        return a, a

    def mismatch(e2):
        k, e = scipy.special.ellipk(e2), scipy.special.ellipe(e2)
        return ((e / (1.0 - e2)) - k) / (k - e) - ratio

    # the long semi-axis lies along the smaller curvature; solve for e^2 in (0, 1)
    from scipy.optimize import brentq

    e2 = brentq(mismatch, 1e-12, 1.0 - 1e-15, xtol=1e-15, rtol=1e-14, maxiter=500)
    k, e = scipy.special.ellipk(e2), scipy.special.ellipe(e2)
    longer = (3.0 * load * (k - e) / (2.0 * math.pi * e_star * e2 * small)) ** (1.0 / 3.0)
    shorter = longer * math.sqrt(1.0 - e2)
    if rw >= rr:  # smaller curvature along the rail: the long axis is along the rail
        return float(longer), float(shorter)
    return float(shorter), float(longer)


@functools.lru_cache(maxsize=8)
def _legendre(n):
    return scipy.special.roots_legendre(n)  # O(n^2) (numpy's leggauss is O(n^3))


def _hertz(wavelengths, a):
    """|H|^2 in the form of Remington (1987) for roughness incoherent across the patch width.

    The patch is cut into strips along the rail; the strip at ``y = b eta`` has half-length
    ``a sqrt(1 - eta^2)`` and averages the roughness along its length, ``sin(k l)/(k l)``; strips
    are uncorrelated, weighted by their area, and the result is normalised to 1 at k -> 0:

        |H(ka)|^2 = (3/4) * integral_{-1}^{1} (1 - eta^2) sinc^2(k a sqrt(1 - eta^2)) d eta
    """
    ka = 2.0 * np.pi / wavelengths[:, None] * a
    n = _NODES * 2 ** max(0, math.ceil(math.log2(4.0 * float(ka.max()) / _NODES)))
    nodes, weights = _legendre(n)
    u = np.sqrt(1.0 - nodes**2)
    arg = ka * u[None, :]
    sinc = np.sinc(arg / np.pi)  # numpy's sinc is sin(pi x)/(pi x)
    h2 = 0.75 * np.sum(weights * u**2 * sinc**2, axis=1)
    return 10.0 * np.log10(h2)


def contact_filter(
    wavelengths,
    *,
    load,
    wheel_radius=0.46,
    method="cnossos",
    rail_radius=0.3,
) -> Any:
    """Contact-filter attenuation (dB, <= 0) of roughness at the given wavelengths.

    Add it to a roughness level in dB (``RoughnessSpectrum.contact_filtered`` does) to get the
    effective roughness that excites the wheel and rail.

    Parameters
    ----------
    wavelengths : array_like or float
        Roughness wavelengths, m (positive).
    load : float
        W, the static **wheel** load, N (the ``load`` of :func:`wheelrail.simulate`), at which
        the CNOSSOS table is read (its columns are wheel loads).
    wheel_radius : float
        R, the wheel radius, m (default 0.46); CNOSSOS reads the diameter 2R.
    method : {"cnossos", "hertz"}
        ``"cnossos"``: the CNOSSOS-EU table (wheel loads 25-100 kN, diameters 360-920 mm), read at
        the band centres and interpolated linearly in log wavelength; between tabulated loads
        linearly in log(load) at 920 mm, between diameters linearly in diameter at 50 kN wheel
        load, and elsewhere in that box the two increments added about the (50 kN, 920 mm) column
        (exact on both tabulated lines); 0 dB beyond 2 m; an error outside the table.
        ``"hertz"``: Remington's filter for roughness incoherent across the width of the Hertz
        ellipse (:func:`hertz_semi_axes` with ``rail_radius``).
    rail_radius : float
        r, the transverse radius of the rail head, m, for ``"hertz"`` (default 0.3).

    Returns
    -------
    numpy.ndarray or float
        Attenuation, dB, <= 0, of the shape of ``wavelengths``.

    Raises
    ------
    InputError
        If a wavelength is not finite and positive, ``load`` or a radius is not finite and
        positive, ``method`` is unknown, or (``"cnossos"``) the wheel load W, the diameter 2R or a
        wavelength lies outside the table.

    Examples
    --------
    >>> round(float(contact_filter(0.04, load=100e3, method="cnossos")), 1)  # W = 100 kN, 920 mm
    -3.2
    >>> bool(contact_filter(1.0, load=100e3, method="hertz") > -0.01)        # long waves pass
    True
    """
    if method not in METHODS:
        raise validation.error("method", f"expected one of {METHODS}, got {method!r}")
    try:
        wl = np.array(wavelengths, dtype=np.float64)
    except (TypeError, ValueError):
        raise validation.error(
            "wavelengths", f"expected real numbers, got {wavelengths!r}"
        ) from None
    scalar = wl.ndim == 0
    wl = np.atleast_1d(wl)
    if wl.size == 0:
        raise validation.error("wavelengths", "must not be empty")
    bad = ~(np.isfinite(wl) & (wl > 0.0))
    if bad.any():
        raise validation.error("wavelengths", f"must be finite and positive, got {wl[bad][0]!r}")
    load = _positive("load", load)
    radius = _positive("wheel_radius", wheel_radius)
    if method == "cnossos":
        out = _cnossos(wl.ravel(), load, radius)
    else:
        a, _ = hertz_semi_axes(load, wheel_radius=radius, rail_radius=rail_radius)
        out = np.minimum(_hertz(wl.ravel(), a), 0.0)
    out = out.reshape(wl.shape)
    return float(out[0]) if scalar else out


def __getattr__(name: str) -> Any:
    # The table's loads were once named axle loads; they are the wheel loads W.
    if name == "CNOSSOS_AXLE_LOADS":
        validation.deprecated(
            "contact_filters.CNOSSOS_AXLE_LOADS",
            "CNOSSOS_AXLE_LOADS is deprecated: the CNOSSOS table's loads are wheel loads, "
            "CNOSSOS_WHEEL_LOADS (the same numbers)",
        )
        return CNOSSOS_WHEEL_LOADS
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
