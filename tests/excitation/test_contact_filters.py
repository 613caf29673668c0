"""Tests of wheelrail.excitation.contact_filters: the CNOSSOS-EU table, the Hertz filter, filtered
spectra."""

from __future__ import annotations

import doctest
import importlib
import math

import numpy as np
import pytest
import scipy.integrate
import scipy.special

import wheelrail
from wheelrail import InputError, contact_filter
from wheelrail.analysis.spectra import third_octave
from wheelrail.excitation.contact_filters import cnossos_table, hertz_semi_axes
from wheelrail.excitation.roughness import CORRUGATED_140, ISO3095_LIMIT
from wheelrail.excitation.synthesis import generate
from wheelrail.paper import CONTACT

cf_module = importlib.import_module("wheelrail.excitation.contact_filters")

# A selection of the CNOSSOS-EU contact filter table (Directive (EU) 2015/996, Appendix G, as
# amended by Delegated Directive (EU) 2021/1226), typed in by hand from the NoiseModelling
# project's machine-readable copy (RailwayCnossosEU_2020.json, "ContactFilter"), the only copy
# reachable here: {(wheel load kN, wheel diameter mm): {wavelength mm: A_3 dB}}.
PRINTED = {
    (50, 360): {100: 0.0, 80: -0.1, 40: -0.6, 20: -3.2, 10: -12.2, 5: -17.8, 2: -24.0, 0.8: -27.8},
    (50, 680): {125: 0.0, 100: -0.1, 40: -1.2, 25: -4.1, 10: -17.2, 4: -22.3, 0.8: -29.6},
    (25, 920): {100: 0.0, 80: -0.1, 40: -1.1, 20: -5.3, 12.5: -12.8, 5: -20.5, 0.8: -29.0},
    (50, 920): {160: 0.0, 125: -0.1, 50: -1.1, 31.5: -3.5, 16: -12.0, 6.3: -21.5, 0.8: -29.7},
    (100, 920): {200: 0.0, 160: -0.1, 50: -1.8, 40: -3.2, 25: -8.7, 5: -22.8, 1: -29.4, 0.8: -30.2},
}  # fmt: skip


def exact(nominal_mm):
    """Exact one-third-octave centre 10**(j/10) m of a nominal label in mm."""
    return 10.0 ** (round(10 * math.log10(nominal_mm * 1e-3)) / 10)


# ---------------------------------------------------------------------------- CNOSSOS table
def test_shipped_table_has_35_bands_from_2_m_to_0_8_mm_and_five_columns():
    wl, cols = cnossos_table()
    assert wl.size == 35 and wl[0] == pytest.approx(2.0) and wl[-1] == pytest.approx(0.8e-3)
    assert sorted(cols) == [(25e3, 0.92), (50e3, 0.36), (50e3, 0.68), (50e3, 0.92), (100e3, 0.92)]
    for column in cols.values():
        assert column.size == 35 and np.all(column <= 0.0)
        assert np.all(np.diff(column) <= 0.0)  # attenuation never falls with shorter wavelength


@pytest.mark.parametrize("key", sorted(PRINTED))
def test_shipped_values_reproduce_the_printed_table(key):
    load_kn, diameter_mm = key
    wl, cols = cnossos_table()
    column = cols[(load_kn * 1e3, diameter_mm * 1e-3)]
    for label, value in PRINTED[key].items():
        i = int(np.argmin(np.abs(wl - label * 1e-3)))
        assert column[i] == value, (key, label)  # to the printed 0.1 dB, exactly


@pytest.mark.parametrize("key", sorted(PRINTED))
def test_contact_filter_returns_the_table_at_its_points(key):
    load_kn, diameter_mm = key
    labels = list(PRINTED[key])
    # load is the wheel load W, and the table's columns are wheel loads
    got = contact_filter(
        [exact(v) for v in labels],
        load=load_kn * 1e3,
        wheel_radius=diameter_mm * 1e-3 / 2,
        method="cnossos",
    )
    np.testing.assert_allclose(got, list(PRINTED[key].values()), rtol=0, atol=1e-12)


def test_interpolation_between_loads_and_diameters_lies_between_the_columns():
    wl, cols = cnossos_table()
    centres = np.array([exact(v * 1e3) for v in wl])
    mid_load = contact_filter(centres, load=math.sqrt(50e3 * 100e3), method="cnossos")
    lo, hi = cols[(100e3, 0.92)], cols[(50e3, 0.92)]
    assert np.all((mid_load >= lo - 1e-12) & (mid_load <= hi + 1e-12))
    # halfway in log(load) is the mean of the two columns
    np.testing.assert_allclose(mid_load, 0.5 * (lo + hi), atol=1e-12)
    mid_d = contact_filter(centres, load=50e3, wheel_radius=0.25, method="cnossos")  # 500 mm
    u = (0.5 - 0.36) / (0.68 - 0.36)
    np.testing.assert_allclose(
        mid_d, (1 - u) * cols[(50e3, 0.36)] + u * cols[(50e3, 0.68)], atol=1e-12
    )
    # off both lines: the two increments add about (50 kN, 920 mm)
    both = contact_filter(centres, load=100e3, wheel_radius=0.34, method="cnossos")
    expected = cols[(100e3, 0.92)] + cols[(50e3, 0.68)] - cols[(50e3, 0.92)]
    np.testing.assert_allclose(both, np.minimum(expected, 0.0), atol=1e-12)


def test_long_wavelengths_pass_and_interpolation_in_log_wavelength():
    assert contact_filter(5.0, load=25e3, method="cnossos") == 0.0
    a = contact_filter(exact(40), load=50e3, method="cnossos")
    b = contact_filter(exact(31.5), load=50e3, method="cnossos")
    mid = contact_filter(math.sqrt(exact(40) * exact(31.5)), load=50e3, method="cnossos")
    assert mid == pytest.approx(0.5 * (a + b), abs=1e-12)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"load": 200e3}, "load"),  # beyond the table's 100 kN
        ({"load": 20e3}, "load"),  # below its 25 kN
        ({"load": 25e3, "wheel_radius": 0.5}, "wheel_radius"),  # 1000 mm
        ({"load": 25e3, "wheel_radius": 0.15}, "wheel_radius"),
        ({"load": float("nan")}, "load"),
        ({"load": 25e3, "method": "twins"}, "method"),
    ],
)
def test_outside_the_table_is_an_error_naming_the_parameter(kwargs, name):
    with pytest.raises(InputError, match=rf"^{name}: "):
        contact_filter(0.01, **{"method": "cnossos", **kwargs})


def test_bad_wavelengths():
    with pytest.raises(InputError, match=r"^wavelengths: "):
        contact_filter([0.01, -0.01], load=25e3)
    with pytest.raises(InputError, match=r"^wavelengths: "):
        contact_filter([0.01, float("nan")], load=25e3, method="hertz")
    with pytest.raises(InputError, match=r"^wavelengths: .*0.8 mm"):
        contact_filter(0.5e-3, load=25e3, method="cnossos")  # below the 0.8 mm band


# ------------------------------------------------------------------------------- Hertz
def test_hertz_semi_axes_circular_limit_is_the_closed_form():
    e_star = CONTACT["E"] / (2 * (1 - CONTACT["nu"] ** 2))
    a, b = hertz_semi_axes(80e3, wheel_radius=0.4, rail_radius=0.4)
    assert a == b == pytest.approx((3 * 80e3 * 0.4 / (4 * e_star)) ** (1 / 3), rel=1e-12)
    # nearly circular: continuous with it (the elliptic solution, e -> 0)
    a2, b2 = hertz_semi_axes(80e3, wheel_radius=0.4, rail_radius=0.4 * (1 + 1e-6))
    assert a2 == pytest.approx(a, rel=1e-5) and b2 == pytest.approx(a, rel=1e-5)


def test_hertz_semi_axes_takes_the_poisson_range_contact_takes():
    # One rule for nu everywhere, (-1, 0.5): Contact accepts it, so must the ellipse.
    # E* = E / (2 (1 - nu^2)) grows with |nu| and the eccentricity does not depend on it, so both
    # semi-axes scale as E*^(-1/3) (Johnson 1985, section 4.2); 1e-12: the root finder's tolerance.
    base = hertz_semi_axes(50e3, poisson_ratio=0.0)
    for nu in (-0.5, 0.3):
        a, b = hertz_semi_axes(50e3, poisson_ratio=nu)
        ratio = ((1 - nu * nu) / 1.0) ** (1 / 3)  # a ~ E*^(-1/3), the shape unchanged
        assert a == pytest.approx(base[0] * ratio, rel=1e-12)
        assert b == pytest.approx(base[1] * ratio, rel=1e-12)
    for bad in (-1.0, 0.5, float("nan")):
        with pytest.raises(InputError, match=r"^poisson_ratio: "):
            hertz_semi_axes(50e3, poisson_ratio=bad)


def test_hertz_ellipse_gives_the_papers_hertz_constant():
    # The paper gives C_H = 93.7 GN/m^1.5 (section 4, eq. 7) without the radii; the 0.46 m wheel
    # (its r_w) on a 0.3 m rail head should reproduce it.  From the ellipse: the approach
    # delta = p0 b K(e) / E* (Johnson 1985, section 4.2) with p0 = 3W / (2 pi a b), and
    # C_H = W / delta^1.5.  Independent of how the semi-axes were found; 1 %: the paper prints
    # three digits and may have rounded E or nu.
    e_star = CONTACT["E"] / (2 * (1 - CONTACT["nu"] ** 2))
    for load in (25e3, 100e3):
        a, b = hertz_semi_axes(load)
        assert a > b  # the long axis is along the rail (the wheel curves less than the head)
        e2 = 1 - (b / a) ** 2
        p0 = 3 * load / (2 * math.pi * a * b)
        delta = p0 * b * scipy.special.ellipk(e2) / e_star
        assert load / delta**1.5 == pytest.approx(CONTACT["C_H"], rel=0.01)


def remington(ka):
    """(3/4) int_{-1}^{1} (1 - eta^2) sinc^2(ka sqrt(1 - eta^2)) d eta, by adaptive quadrature."""

    def f(eta):
        u = math.sqrt(1 - eta * eta)
        x = ka * u
        s = 1.0 if x == 0 else math.sin(x) / x
        return (1 - eta * eta) * s * s

    value, _ = scipy.integrate.quad(f, -1, 1, limit=400, epsabs=1e-14, epsrel=1e-12)
    return 0.75 * value


@pytest.mark.parametrize("ka", [0.1, 0.5, 1.0, 2.0, 5.0, 20.0, 50.0])
def test_hertz_filter_is_the_strip_integral(ka):
    a, _ = hertz_semi_axes(50e3)
    wavelength = 2 * math.pi * a / ka
    got = contact_filter(wavelength, load=50e3, method="hertz")
    # 1e-6 dB: the Gauss-Legendre rule against adaptive quadrature (both ~1e-10 relative)
    assert got == pytest.approx(10 * math.log10(remington(ka)), abs=1e-6)


def test_hertz_filter_limits():
    a, _ = hertz_semi_axes(50e3)
    # long waves: |H|^2 = 1 - (ka)^2/5 + ... -> 0 dB
    assert contact_filter(100.0, load=50e3, method="hertz") == pytest.approx(0.0, abs=1e-6)
    # short waves: sin^2 averages to 1/2 over the strips, so |H|^2 ~ 0.75 / (ka)^2, 20 dB per
    # decade (the coherent filter [2 J1(ka)/ka]^2 falls by 30); the strips near the patch edge
    # add a stationary-phase correction of relative size ~sqrt(pi/ka)/2, 9 % (0.4 dB) at ka = 100
    ka = np.array([100.0, 400.0])
    got = contact_filter(2 * np.pi * a / ka, load=50e3, method="hertz")
    assert got[1] - got[0] == pytest.approx(-20.0 * math.log10(4.0), abs=0.6)
    np.testing.assert_allclose(got, 10 * np.log10(0.75 / ka**2), atol=0.5)


def test_the_table_is_read_at_the_wheel_load():
    # W = 100 kN (the paper's own load) gives the table's 100 kN column and 50 kN its 50 kN
    # column, at a 920 mm wheel, band centre by band centre (to rounding of the interpolation)
    wl, cols = cnossos_table()
    centres = np.array([exact(v * 1e3) for v in wl])
    for load in (50e3, 100e3):
        got = contact_filter(centres, load=load, wheel_radius=0.46, method="cnossos")
        np.testing.assert_allclose(got, cols[(load, 0.92)], rtol=0, atol=1e-12)


def test_the_hertz_filter_agrees_better_with_the_table_read_at_the_wheel_load():
    # The evidence for reading the columns as wheel loads, from physics independent of the
    # table: each 920 mm column L against Remington's Hertz-ellipse filter at the wheel load it
    # would mean, W = L (a wheel load) or W = L/2 (an axle load shared by two wheels), rms over
    # the 4-60 mm bands where both attenuate.  Measured: 3.7-3.8 dB against 5.7-5.8 dB.
    wl, cols = cnossos_table()
    band = (wl >= 4e-3 * 0.99) & (wl <= 60e-3 * 1.01)
    centres = np.array([exact(v * 1e3) for v in wl[band]])
    as_wheel, as_axle = [], []
    for column in (25e3, 50e3, 100e3):
        table = cols[(column, 0.92)][band]
        as_wheel.append(contact_filter(centres, load=column, method="hertz") - table)
        as_axle.append(contact_filter(centres, load=column / 2, method="hertz") - table)
    rms_wheel = float(np.sqrt(np.mean(np.square(as_wheel))))
    rms_axle = float(np.sqrt(np.mean(np.square(as_axle))))
    assert rms_wheel < rms_axle, (rms_wheel, rms_axle)


def test_the_earlier_axle_load_name_warns_and_gives_the_wheel_loads(monkeypatch):
    from wheelrail import _validation

    monkeypatch.setattr(_validation, "_warned", set())
    with pytest.warns(DeprecationWarning, match="CNOSSOS_WHEEL_LOADS"):
        loads = cf_module.CNOSSOS_AXLE_LOADS
    assert loads == cf_module.CNOSSOS_WHEEL_LOADS == (25e3, 50e3, 100e3)


def test_hertz_and_cnossos_both_cut_off_at_centimetre_wavelengths():
    # Not a test of either against the other (they differ: docs/impacts.md); a check that both
    # pass long waves and attenuate by more than 10 dB at 5 mm for a 920 mm wheel at 25 kN.
    for method in ("cnossos", "hertz"):
        long, short = contact_filter([0.5, 0.005], load=25e3, method=method)
        assert long > -0.5 and short < -10.0, method


# ---------------------------------------------------------------------- filtered spectra
def test_contact_filtered_spectrum_adds_the_filter_at_band_centres():
    f = CORRUGATED_140.contact_filtered(load=50e3, method="cnossos")
    att = contact_filter(CORRUGATED_140.centre_wavelengths(), load=50e3, method="cnossos")
    np.testing.assert_array_equal(f.levels, CORRUGATED_140.levels + att)
    assert f.speed == CORRUGATED_140.speed and np.array_equal(f.bands, CORRUGATED_140.bands)
    w = ISO3095_LIMIT.contact_filtered(load=100e3, method="hertz")
    assert w.by_wavelength and np.all(w.levels <= ISO3095_LIMIT.levels)


def test_generate_and_ensemble_take_a_filtered_spectrum():
    filtered = CORRUGATED_140.contact_filtered(load=50e3, method="hertz")
    dt = 2e-6
    r = generate(filtered, dt, 0.2 - dt, seed=1)  # one exact period (5 Hz lines)
    _, got = third_octave(r, dt, reference=1e-6, fmin=63, fmax=5000, window="rectangular")
    # 0.05 dB: the generator spreads each band's power over 5 Hz lines; the analysis bands and
    # the generation bands are the same, so one period reproduces the level (see
    # tests/excitation/test_roughness.py for the generator's own accuracy).  The 50 Hz band is
    # left out: the paper's 50 Hz cut-off removes its lower lines.
    np.testing.assert_allclose(got, filtered.levels[1:], atol=0.05)
    ens = wheelrail.ensemble(2, filtered, seed=0, duration=0.02, settle=0.005, progress=False)
    assert ens.n == 2 and not ens.failed


def examples(module):
    """The number of docstring examples in ``module`` (found, not run)."""
    return sum(len(t.examples) for t in doctest.DocTestFinder().find(module))


def test_docstring_examples_exist():
    # Counted, not run: meta/test_doctests.py runs every public module's examples once.
    assert examples(cf_module) >= 4
