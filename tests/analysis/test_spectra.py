"""Tests of wheelrail.analysis.spectra: IEC 61260-1 bands and one-third-octave analysis."""

from __future__ import annotations

import doctest

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import wheelrail
from wheelrail import InputError
from wheelrail.analysis import spectra
from wheelrail.analysis.spectra import (
    band_edges,
    band_number,
    exact_centre,
    fft_length,
    nominal_centre,
    third_octave,
)

# IEC 61260-1 Annex E nominal mid-band frequencies, 25 Hz to 10 kHz, as printed.
IEC_NOMINAL = [
    25, 31.5, 40, 50, 63, 80, 100, 125, 160, 200, 250, 315, 400, 500, 630, 800,
    1000, 1250, 1600, 2000, 2500, 3150, 4000, 5000, 6300, 8000, 10000,
]  # fmt: skip
IEC_BANDS = np.arange(-16, 11)  # 25 Hz is band -16, 10 kHz band +10


def examples(module):
    """The number of docstring examples in ``module`` (found, not run)."""
    return sum(len(t.examples) for t in doctest.DocTestFinder().find(module))


def test_docstring_examples_exist():
    # Counted, not run: meta/test_doctests.py runs every public module's examples once.
    assert examples(spectra) > 0


def test_nominal_labels_are_iec_61260():
    np.testing.assert_array_equal(nominal_centre(IEC_BANDS), IEC_NOMINAL)


def test_exact_centres_and_edges():
    # 1 kHz, 100 Hz and 10 kHz are exact decades; rtol 1e-15: a couple of ulps of 10**x.
    np.testing.assert_allclose(exact_centre([-10, 0, 10]), [100.0, 1000.0, 10000.0], rtol=1e-15)
    lower, upper = band_edges(IEC_BANDS)
    centre = exact_centre(IEC_BANDS)
    # base-10 third octave: edges at centre * 10**(+-1/20); rtol 1e-14: rounding of the powers.
    np.testing.assert_allclose(lower, centre * 10 ** (-1 / 20), rtol=1e-14)
    np.testing.assert_allclose(upper, centre * 10 ** (1 / 20), rtol=1e-14)
    # consecutive bands share their edge exactly (no gap, no overlap)
    np.testing.assert_array_equal(upper[:-1], lower[1:])


def test_band_number_of_labels_and_edges():
    np.testing.assert_array_equal(band_number(IEC_NOMINAL), IEC_BANDS)
    lower, upper = band_edges(IEC_BANDS)
    # half-open [lower, upper): an edge belongs to the upper band, the float below it does not
    np.testing.assert_array_equal(band_number(lower), IEC_BANDS)
    np.testing.assert_array_equal(band_number(np.nextafter(upper, 0.0)), IEC_BANDS)
    np.testing.assert_array_equal(band_number(upper), IEC_BANDS + 1)


@pytest.mark.parametrize("band", range(-13, 8))  # 50 Hz ... 5 kHz
@pytest.mark.parametrize("periods", [1, 37])
def test_sine_of_whole_periods_at_band_centre(band, periods):
    """Acceptance: the sine's rms in its band within 0.01 dB (and nothing elsewhere)."""
    amplitude, size = 3.0e-6, 4096
    centre = float(exact_centre(band))
    dt = periods / (centre * size)  # `periods` whole periods in `size` samples; Nyquist >> f
    t = dt * np.arange(size)
    x = amplitude * np.sin(2 * np.pi * centre * t + 0.3)
    if periods == 1:  # line spacing = f: only the sine's own band has a line
        fmin = fmax = nominal_centre(band)
    else:  # 37 periods: every band from three below to Nyquist is resolved
        fmin, fmax = nominal_centre(band - 3), None
    centres, levels = third_octave(
        x, dt, reference=1e-6, fmin=fmin, fmax=fmax, window="rectangular"
    )
    own = centres == nominal_centre(band)
    expected = 20 * np.log10(amplitude / np.sqrt(2) / 1e-6)
    assert np.count_nonzero(own) == 1
    # issue 5 acceptance: 0.01 dB (the sine sits exactly on one FFT line, so the error is rounding)
    assert abs(levels[own][0] - expected) < 0.01
    # no leakage into other bands: double rounding noise is ~300 dB down, 200 dB leaves margin
    assert np.all(levels[~own] < expected - 200.0)
    assert periods == 1 or np.count_nonzero(~own) >= 3


def test_default_range():
    dt, size = 1e-4, 1000  # line spacing 10 Hz, Nyquist 5 kHz
    centres, _ = third_octave(
        np.random.default_rng(0).standard_normal(size), dt, window="rectangular"
    )
    # lowest band at least 10 Hz wide is 50 Hz (11.6 Hz; 40 Hz is 9.3 Hz wide); highest band
    # below Nyquist is 4 kHz (its upper edge 4467 Hz; the 5 kHz band ends at 5623 Hz)
    assert centres[0] == 50.0
    assert centres[-1] == 4000.0
    np.testing.assert_array_equal(centres, nominal_centre(np.arange(-13, 7)))


def test_narrow_band_with_a_line_by_luck_is_allowed_on_request():
    # df = 10 Hz: the 40 Hz band [35.5, 44.7) Hz is narrower than df but holds the 40 Hz line
    dt, size = 1e-4, 1000
    x = np.cos(2 * np.pi * 40.0 * dt * np.arange(size))
    centres, levels = third_octave(x, dt, fmin=40, fmax=50, window="rectangular")
    np.testing.assert_array_equal(centres, [40.0, 50.0])
    # rms 1/sqrt(2) -> -3.0103 dB; 1e-9 dB: the cosine is exactly on a line, error is rounding
    assert abs(levels[0] - 10 * np.log10(0.5)) < 1e-9


def test_band_without_a_line_is_an_error_not_a_level():
    dt, size = 1e-4, 1000  # lines at 20 and 30 Hz straddle the 25 Hz band [22.4, 28.2) Hz
    with pytest.raises(InputError, match="fmin"):
        third_octave(np.ones(size), dt, fmin=25, window="rectangular")


def test_band_above_nyquist_is_an_error():
    with pytest.raises(InputError, match="fmax"):
        third_octave(
            np.ones(1000), 1e-4, fmax=5000, window="rectangular"
        )  # 5 kHz band ends above Nyquist 5 kHz


def test_zero_signal_gives_minus_infinity_without_warnings():
    _, levels = third_octave(
        np.zeros(1000), 1e-4, window="rectangular"
    )  # filterwarnings=error catches log10(0)
    assert np.all(levels == -np.inf)


def test_reference_shifts_levels():
    x = np.random.default_rng(1).standard_normal(2000)
    _, re_one = third_octave(x, 1e-4, window="rectangular")
    _, re_micro = third_octave(x * 1e-6, 1e-4, reference=1e-6, window="rectangular")
    # same signal in other units: identical levels up to rounding of the scaling (1e-9 dB)
    np.testing.assert_allclose(re_micro, re_one, atol=1e-9)


def _two_sided_power_between(x, dt, low, high):
    """Independent reference: two-sided DFT power of lines with low <= |f| < high."""
    size = x.size
    power = np.abs(np.fft.fft(x)) ** 2 / size**2
    k = np.arange(size)
    freq = np.minimum(k, size - k) / (size * dt)
    return power[(freq >= low) & (freq < high)].sum()


@settings(max_examples=60, deadline=None)
@given(
    size=st.integers(16, 3000),
    dt=st.floats(1e-6, 1e-2),
    seed=st.integers(0, 2**32 - 1),
)
def test_parseval_random_signals(size, dt, seed):
    x = np.random.default_rng(seed).standard_normal(size) + 0.7  # with a mean: DC is no band
    try:
        centres, levels = third_octave(x, dt, window="rectangular")
    except InputError:
        # too short for any band: only possible when no band is df wide below Nyquist
        assert size < 40
        return
    band = band_number(centres)
    low, high = band_edges(band[0])[0], band_edges(band[-1])[1]
    total = np.sum(10 ** (levels / 10))
    # rtol 1e-9: two summation orders of the same ~1e3 positive terms
    np.testing.assert_allclose(total, _two_sided_power_between(x, dt, low, high), rtol=1e-9)


@settings(max_examples=40, deadline=None)
@given(
    size=st.integers(200, 4000),
    seed=st.integers(0, 2**32 - 1),
)
def test_band_powers_add_up_to_the_variance(size, seed):
    """A signal made of lines inside the analysed range: band powers sum to np.var(x)."""
    rng = np.random.default_rng(seed)
    dt = 1e-4
    centres, _ = third_octave(np.zeros(size), dt, window="rectangular")
    low, high = band_edges(band_number(centres[0]))[0], band_edges(band_number(centres[-1]))[1]
    df = 1 / (size * dt)
    k = np.arange(int(np.ceil(low / df)), int(np.ceil(high / df)))
    k = k[(k * df >= low) & (k * df < high)]
    t = dt * np.arange(size)
    amp = rng.uniform(0.0, 2.0, k.size)
    x = 5.0 + np.sum(
        amp[:, None]
        * np.cos(2 * np.pi * (k * df)[:, None] * t + rng.uniform(-3, 3, k.size)[:, None]),
        axis=0,
    )
    _, levels = third_octave(x, dt, window="rectangular")
    # rtol 1e-9: rounding in the sum of ~1e3 cosines and in the FFT
    np.testing.assert_allclose(np.sum(10 ** (levels / 10)), np.var(x), rtol=1e-9)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"x": np.ones((10, 10))}, "x"),
        ({"x": [1.0]}, "x"),
        ({"x": np.ones(100, dtype=complex)}, "x"),
        ({"x": [1.0, np.nan, 2.0]}, "x"),
        ({"dt": 0.0}, "dt"),
        ({"dt": -1e-4}, "dt"),
        ({"dt": np.inf}, "dt"),
        ({"reference": 0.0}, "reference"),
        ({"fmin": -5.0}, "fmin"),
        ({"fmin": 1000.0, "fmax": 100.0}, "fmin"),
        ({"fmin": 5000.0}, "fmin"),  # above the 4 kHz band, the last below Nyquist
        ({"x": np.ones(4)}, "x"),  # too short for any band
    ],
)
def test_bad_input_names_the_parameter(kwargs, name):
    args = {"x": np.ones(1000), "dt": 1e-4, **kwargs}
    x, dt = args.pop("x"), args.pop("dt")
    with pytest.raises(InputError, match=name):
        third_octave(x, dt, **args)
    assert issubclass(InputError, ValueError)


def test_exported_from_package():
    assert wheelrail.third_octave is third_octave
    assert wheelrail.analysis.spectra is spectra


# ------------------------------------------------------------------------ window="hann"
def test_hann_keeps_a_sine_on_a_line_exactly():
    """A sine on FFT line k: the Hann window spreads it over lines k-1, k, k+1 with powers
    1/16, 1/4, 1/16 of the unwindowed line, which sum to 3/8 = mean(w^2): exact after the
    normalisation, as long as the three lines share a band."""
    dt, size = 1e-5, 20000  # line spacing 5 Hz; the 1 kHz band holds 46 lines
    x = 2e-6 * np.sin(2 * np.pi * 1000.0 * dt * np.arange(size) + 0.7)
    centres, levels = third_octave(x, dt, reference=1e-6, fmin=800, fmax=1250, window="hann")
    expected = 20 * np.log10(2.0 / np.sqrt(2))
    # 1e-9 dB: rounding only
    assert abs(levels[centres == 1000.0][0] - expected) < 1e-9


def test_hann_leaks_far_less_than_rectangular():
    """A sine between two lines (leakage at its worst): Hann keeps the band level within 0.001 dB
    and puts far less power into distant bands than the rectangular window."""
    dt, size = 1e-5, 20000
    x = np.sin(2 * np.pi * 1002.5 * dt * np.arange(size))  # 200.5 periods
    expected = 10 * np.log10(0.5)
    rect = dict(zip(*third_octave(x, dt, fmin=100, fmax=5000, window="rectangular")))
    hann = dict(zip(*third_octave(x, dt, fmin=100, fmax=5000, window="hann")))
    # Hann's side lobes beyond the band (+-23 lines) hold ~1e-6 of the power: 0.001 dB is ample
    assert abs(hann[1000.0] - expected) < 1e-3
    # the rectangular window's side lobes hold ~1 % beyond the band
    assert abs(rect[1000.0] - expected) > 0.01
    for far in (200.0, 4000.0):
        # rectangular side lobes fall as 1/f^2 (about -50 dB here), Hann's as 1/f^6
        assert hann[far] < rect[far] - 40.0


def test_hann_removes_the_mean():
    """A static part (e.g. the load W in f_v) must not leak into the bands through the window."""
    dt, size = 1e-5, 10000  # line spacing 10 Hz
    t = dt * np.arange(size)
    x = np.sin(2 * np.pi * 703.0 * t) + 0.1 * np.sin(2 * np.pi * 2100.0 * t)
    # the 10 Hz band holds line 1, where a windowed mean would land (Hann: lines 0 and +-1)
    for fmin, fmax in ((10, 10), (50, None)):
        _, plain = third_octave(x, dt, fmin=fmin, fmax=fmax, window="hann")
        _, shifted = third_octave(x + 1e5, dt, fmin=fmin, fmax=fmax, window="hann")
        # the mean is removed before windowing; only the rounding of 1e5 + x (~1e-11 per sample)
        # remains, a power floor far below 1e-15 (the sines' bands hold ~0.5 and ~0.005)
        np.testing.assert_allclose(10 ** (shifted / 10), 10 ** (plain / 10), rtol=1e-6, atol=1e-15)


def test_hann_band_powers_of_noise_add_up_to_the_variance():
    """Power normalisation: for white noise the band powers still sum to about the variance of
    the part of the signal in the analysed bands."""
    dt, size = 1e-4, 2**16
    x = np.random.default_rng(3).standard_normal(size)
    centres, levels = third_octave(x, dt, window="hann")
    low = band_edges(band_number(centres[0]))[0]
    high = band_edges(band_number(centres[-1]))[1]
    fraction = (high - low) / (0.5 / dt)  # white noise: power proportional to bandwidth
    # 3 %: the estimate's relative standard deviation is sqrt(2 sum w^4 / (sum w^2)^2) ~ 0.8 %
    np.testing.assert_allclose(np.sum(10 ** (levels / 10)), fraction * np.var(x), rtol=0.03)


@pytest.mark.parametrize("window", ["hanning", "", None, 3])
def test_bad_window_names_the_parameter(window):
    with pytest.raises(InputError, match="window"):
        third_octave(np.ones(1000), 1e-4, window=window)


def test_fft_length_is_the_largest_smooth_length_not_above():
    # Brute force against the definition: the largest m <= n with no prime factor above 5.
    def smooth(m):
        for p in (2, 3, 5):
            while m % p == 0:
                m //= p
        return m == 1

    for n in [*range(1, 2000), *range(49_990, 50_010), 1_000_003]:
        assert fft_length(n) == max(m for m in range(max(1, n - 20_000), n + 1) if smooth(m)), n
    assert fft_length(50_001) == 50_000  # the paper case's statistics window
    with pytest.raises(InputError, match="^n: "):
        fft_length(0)
