"""Tests of wheelrail.track.fitting: rational fits of receptances, section 3, eq. (1)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import wheelrail
from wheelrail import InputError, TrackModel, TransferFunction
from wheelrail.track.fitting import (
    FIT_METHODS,
    FitQuality,
    fit_receptance,
    fit_track,
    fit_track_csv,
)
from wheelrail.track.model import PAPER_ORDERS
from wheelrail.track.receptance_csv import CSV_COLUMNS, read_receptance_csv, write_receptance_csv

# The acceptance band and sampling of issue 4: 300 log-spaced points in 50-5000 Hz.
F = np.geomspace(50.0, 5000.0, 300)
PAPER = TrackModel.paper()
NAMES = ("vertical", "lateral", "cross", "torsional")


def db_and_phase_error(tf: TransferFunction, f, H):
    """Independent of FitQuality: level error in dB and phase error in degrees, per point."""
    ratio = tf.freqresp(f) / H
    return 20.0 * np.log10(np.abs(ratio)), np.degrees(np.angle(ratio))


def from_poles(poles, zeros, gain) -> TransferFunction:
    """A real rational H(s) = gain prod(s - z) / prod(s - p), poles and zeros in rad/s."""
    return TransferFunction(gain * np.atleast_1d(np.real(np.poly(zeros))), np.real(np.poly(poles)))


def hz_pair(f0, zeta):
    """A complex-conjugate pole pair of natural frequency f0 (Hz) and damping ratio zeta."""
    w = 2.0 * np.pi * f0
    p = -zeta * w + 1j * w * np.sqrt(1.0 - zeta**2)
    return [p, np.conj(p)]


# --------------------------------------------------------------------------------------------
# acceptance: the Table 2 round trip


@pytest.mark.parametrize("method", FIT_METHODS)
@pytest.mark.parametrize("name", NAMES)
def test_table2_round_trip(name, method):
    target = getattr(PAPER, name)
    H = target.freqresp(F)
    m, n = target.b.size - 1, target.order
    tf = fit_receptance(F, H, m, n, method=method, name=name)
    db, deg = db_and_phase_error(tf, F, H)
    # Issue 4 acceptance: within 1e-3 dB and 0.01 degrees at every sample.  (The data are exactly
    # rational at these orders; the fits reach ~1e-11 dB, so this is far from marginal.)
    assert np.max(np.abs(db)) <= 1e-3
    assert np.max(np.abs(deg)) <= 0.01
    assert np.all(tf.poles.real < 0.0)
    assert (tf.b.size, tf.a.size) == (m + 1, n + 1)
    # The fit recovers the target itself: poles to 1e-6 relative.  A far looser bound than the
    # ~1e-11 reached, but tight enough to fail if a pole were lost or swapped for another one.
    np.testing.assert_allclose(np.sort_complex(tf.poles), np.sort_complex(target.poles), rtol=1e-6)
    # The reported quality is the one measured independently (same formula, so to rounding).
    q = tf.fit
    assert isinstance(q, FitQuality)
    assert q.method == method and q.points == F.size and q.band == (50.0, 5000.0)
    f_poles = np.abs(target.poles) / (2 * np.pi)
    np.testing.assert_allclose(q.pole_range_hz, (f_poles.min(), f_poles.max()), rtol=1e-6)
    np.testing.assert_allclose(q.max_db, np.max(np.abs(db)), rtol=1e-6, atol=1e-15)
    np.testing.assert_allclose(q.max_phase_deg, np.max(np.abs(deg)), rtol=1e-6, atol=1e-13)


def test_fit_track_reproduces_paper_model():
    track = fit_track(F, *PAPER.freqresp(F), method="invfreqs", realisation="companion")
    assert isinstance(track, TrackModel) and track.realisation == "companion"
    for name, tf in zip(NAMES, track.transfer_functions()):
        assert tf.name == name
        assert tf.fit.max_db <= 1e-3 and tf.fit.max_phase_deg <= 0.01  # acceptance tolerances
        assert (tf.b.size, tf.order) == (
            PAPER_ORDERS[NAMES.index(name)][0] + 1,
            PAPER_ORDERS[NAMES.index(name)][1],
        )


# --------------------------------------------------------------------------------------------
# synthetic cases with known answers


@pytest.mark.parametrize("method", FIT_METHODS)
def test_recovers_known_coefficients(method):
    # Two lightly to moderately damped modes, zeros in band, m = n - 1: the noise-free data
    # determine b and a uniquely, so both must come back (not merely the response).
    target = from_poles(
        hz_pair(120.0, 0.3) + hz_pair(900.0, 0.05) + [-2.0 * np.pi * 3000.0],
        hz_pair(400.0, 0.1) + [-2.0 * np.pi * 2000.0],
        1.0e-3,
    )
    tf = fit_receptance(F, target.freqresp(F), 3, 5, method=method)
    # rtol 1e-8: coefficients are recovered to ~1e-12; 1e-8 leaves room for the conditioning of
    # the coefficient map (span 1e-3 ... 1e19 here) without admitting a wrong model.
    np.testing.assert_allclose(tf.a, target.a, rtol=1e-8)
    np.testing.assert_allclose(tf.b, target.b, rtol=1e-8)


@pytest.mark.parametrize("method", FIT_METHODS)
def test_recovers_numerator_of_low_order(method):
    # m = n - 3 (a receptance falling as 1/f^3 at high frequency) and n odd (a real pole): the
    # numerator-order constraint is honoured and the exact model recovered.
    target = from_poles(hz_pair(200.0, 0.2) + [-2.0 * np.pi * 800.0], [], 5.0e4)
    tf = fit_receptance(F, target.freqresp(F), 0, 3, method=method)
    assert tf.b.size == 1
    # Same reasoning as above: ~1e-13 reached, 1e-8 is a safe but discriminating bound.
    np.testing.assert_allclose(tf.a, target.a, rtol=1e-8)
    np.testing.assert_allclose(tf.b, target.b, rtol=1e-8)


def random_model(rng) -> tuple[TransferFunction, int, int]:
    """A random stable H of order n = 2..14 with modes in 60-4500 Hz (damping ratio 0.005-0.6)
    and zeros anywhere in that range, in either half-plane (non-minimum phase allowed)."""
    k = int(rng.integers(1, 8))
    poles = []
    for f0, zeta in zip(
        np.exp(rng.uniform(np.log(60.0), np.log(4500.0), k)),
        np.exp(rng.uniform(np.log(0.005), np.log(0.6), k)),
    ):
        poles += hz_pair(f0, zeta)
    n = len(poles)
    m = n - 1 - int(rng.integers(0, 2))
    zeros = []
    while len(zeros) < m:
        fz = np.exp(rng.uniform(np.log(60.0), np.log(4500.0)))
        if m - len(zeros) >= 2 and rng.random() < 0.7:
            zeros += hz_pair(fz, rng.uniform(-0.5, 0.5))
        else:
            zeros.append(2.0 * np.pi * fz * rng.choice([-1.0, 1.0]))
    gain = 1e-3 * np.prod(np.abs(poles)) / np.prod(np.abs(zeros)) if zeros else 1e-3
    return from_poles(poles, zeros, gain), m, n


@pytest.mark.parametrize("method", FIT_METHODS)
def test_random_rational_models_are_recovered(method):
    # 30 seeded random models, including clustered lightly damped modes near the band edge (the
    # case that needs vector fitting's QR elimination) and right-half-plane zeros.
    rng = np.random.default_rng(20021)
    for _ in range(30):
        target, m, n = random_model(rng)
        tf = fit_receptance(F, target.freqresp(F), m, n, method=method)
        # The acceptance tolerances of the Table 2 round trip: these are exact rational data too.
        assert tf.fit.max_db <= 1e-3 and tf.fit.max_phase_deg <= 0.01, (m, n, target.poles)
        assert np.all(tf.poles.real < 0.0)


@pytest.mark.parametrize("method", FIT_METHODS)
def test_noisy_data_fit_stays_well_behaved(method):
    # 1 % complex noise on the Table 2 lateral and torsional responses, fitted at their own orders.
    rng = np.random.default_rng(7)
    for target in (PAPER.lateral, PAPER.torsional):
        H = target.freqresp(F) * (
            1.0 + 0.01 * (rng.normal(size=F.size) + 1j * rng.normal(size=F.size))
        )
        tf = fit_receptance(F, H, target.b.size - 1, target.order, method=method)
        # 1 % noise is ~0.1 dB rms, 0.5 dB at the worst of 300 points; 2x headroom.
        assert tf.fit.rms_db <= 0.2 and tf.fit.max_db <= 1.0
        # No pole creeps up to the imaginary axis (an integrator-like pole at s ~ 0, which the
        # output-error descent would produce without its 0.1 omega_min floor, 1/10 of 50 Hz).
        assert np.max(tf.poles.real) <= -0.1 * 2.0 * np.pi * 50.0 * (1.0 - 1e-9)


@pytest.mark.parametrize("method", FIT_METHODS)
@pytest.mark.parametrize("name", NAMES)
def test_over_parametrised_fit_keeps_poles_near_the_band(name, method):
    # Exactly rational data fitted at (m + 2, n + 2): the spare pole pair is undetermined.  Left
    # alone, vector fitting put it at 1e11-1e14 Hz (no in-band effect, but an impossibly stiff
    # time-domain model); both methods must keep every pole below 10 f_max = 50 kHz.
    target = getattr(PAPER, name)
    H = target.freqresp(F)
    tf = fit_receptance(F, H, target.b.size + 1, target.order + 2, method=method)
    assert tf.fit.pole_range_hz[1] <= 10.0 * F[-1]
    assert tf.fit.max_db <= 1e-3 and tf.fit.max_phase_deg <= 0.01  # the round-trip tolerances
    assert np.all(tf.poles.real < 0.0)


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(1, 14),
    data=st.data(),
    kind=st.sampled_from(["noise", "lognormal", "power"]),
    method=st.sampled_from(FIT_METHODS),
)
def test_any_data_gives_a_stable_fit_or_a_refusal(seed, n, data, kind, method):
    # "All poles stable, always": whatever the data, the result is a stable TransferFunction or
    # an InputError; never another exception, a warning (pytest turns them into errors) or an
    # unstable pole.
    m = data.draw(st.integers(0, n - 1), label="m")
    rng = np.random.default_rng(seed)
    f = np.unique(rng.uniform(1.0, 1e4, int(rng.integers(20, 200))))
    if kind == "noise":
        H = rng.normal(size=f.size) + 1j * rng.normal(size=f.size)
    elif kind == "lognormal":
        H = np.exp(3.0 * rng.normal(size=f.size) + 1j * rng.uniform(-np.pi, np.pi, f.size))
    else:  # a non-rational fractional power law, like a beam's receptance
        H = 1e-9 * (1.0 / (1j * f)) ** rng.uniform(0.0, 3.0)
    try:
        tf = fit_receptance(f, H, m, n, method=method)
    except InputError as err:
        assert "pole" in str(err) or "frequency points" in str(err)
        return
    assert np.all(tf.poles.real < 0.0)
    assert np.isfinite(tf.fit.max_db) and np.isfinite(tf.fit.max_phase_deg)


@pytest.mark.parametrize("method", FIT_METHODS)
def test_scale_invariance(method):
    # Fitting c H gives c B / A: the internal scaling by median|H| and omega_0 must cancel.
    H = PAPER.lateral.freqresp(F)
    tf1 = fit_receptance(F, H, 7, 8, method=method)
    tf2 = fit_receptance(F, 1e-9 * H, 7, 8, method=method)
    # 1e-7: both fits land on the exact model to ~1e-12; this only has to catch a missed factor.
    np.testing.assert_allclose(tf2.b, 1e-9 * tf1.b, rtol=1e-7)
    np.testing.assert_allclose(tf2.a, tf1.a, rtol=1e-7)


@pytest.mark.parametrize("method", FIT_METHODS)
def test_zero_weight_drops_outliers(method):
    H = PAPER.cross.freqresp(F).copy()
    w = 1.0 / np.abs(H)
    bad = np.arange(10, 300, 37)
    H[bad] *= 100.0 * np.exp(1j)  # gross outliers
    w[bad] = 0.0
    tf = fit_receptance(F, H, 9, 10, weights=w, method=method)
    good = np.setdiff1d(np.arange(F.size), bad)
    db, deg = db_and_phase_error(tf, F[good], H[good])
    assert np.max(np.abs(db)) <= 1e-3 and np.max(np.abs(deg)) <= 0.01  # acceptance tolerances
    assert tf.fit.points == F.size - bad.size


@pytest.mark.parametrize("method", FIT_METHODS)
def test_unstable_target_comes_out_stable(method):
    # The 700 Hz pair of the target is in the right half-plane.  The left-half-plane model with
    # that pair reflected has the same magnitude but not the same phase, so no stable model fits
    # exactly: the fit must still return stable poles and report its (non-zero) error honestly.
    unstable = [-p.real + 1j * p.imag for p in hz_pair(700.0, 0.08)]
    target = from_poles(hz_pair(150.0, 0.3) + unstable, hz_pair(300.0, 0.2), 1.0)
    H = target.freqresp(F)
    tf = fit_receptance(F, H, 2, 4, method=method)
    assert np.all(tf.poles.real < 0.0)
    tf.check_stable()
    db, deg = db_and_phase_error(tf, F, H)
    assert tf.fit.max_phase_deg > 1.0  # a stable model cannot match the unstable phase
    np.testing.assert_allclose(tf.fit.max_db, np.max(np.abs(db)), rtol=1e-6)
    # The natural stable answer is the target with its pair reflected (same magnitude): the fit
    # lands near it.  5 %: the least-squares compromise on the phase moves the poles by ~1.5 %.
    reflected = np.sort_complex(np.array(hz_pair(150.0, 0.3) + hz_pair(700.0, 0.08)))
    got = np.sort_complex(tf.poles)
    assert np.all(np.abs(got - reflected) <= 0.05 * np.abs(reflected))
    assert tf.fit.max_db <= 1.5  # reflection keeps |H|; ~1 dB is lost to the phase compromise


@pytest.mark.parametrize("method", FIT_METHODS)
def test_undamped_target_is_refused_naming_the_pole(method):
    # H = 1 / (s^2 + w_n^2): the pole pair sits on the imaginary axis, where reflection leaves it.
    wn = 2.0 * np.pi * 777.0
    target = TransferFunction([1.0], [1.0, 0.0, wn**2])
    f = np.geomspace(50.0, 5000.0, 301)  # odd count: no sample lands on 777 Hz
    with pytest.raises(InputError, match=r"pole at .*rad/s \(777 Hz\)"):
        fit_receptance(f, target.freqresp(f), 0, 2, method=method)


@pytest.mark.parametrize("method", FIT_METHODS)
def test_rigid_body_pole_is_refused(method):
    # H = 1 / s (a free mass's velocity-like term): the pole at s = 0 cannot be reflected away.
    target = TransferFunction([1.0], [1.0, 0.0])
    with pytest.raises(InputError, match=r"^integrator: the .* fit at orders \(0, 1\) has a pole"):
        fit_receptance(F, target.freqresp(F), 0, 1, method=method, name="integrator")


@pytest.mark.parametrize("method", FIT_METHODS)
def test_first_order(method):
    # n = 1 (one real pole; vector fitting starts from a real pole only).
    target = TransferFunction([3.0], [1.0, 2.0 * np.pi * 300.0])
    tf = fit_receptance(F, target.freqresp(F), 0, 1, method=method)
    np.testing.assert_allclose(tf.a, target.a, rtol=1e-10)  # reached ~1e-15
    np.testing.assert_allclose(tf.b, target.b, rtol=1e-10)


def test_paper_orders_are_table2():
    assert PAPER_ORDERS == tuple((tf.b.size - 1, tf.order) for tf in PAPER.transfer_functions())


# --------------------------------------------------------------------------------------------
# bad input

_H = PAPER.vertical.freqresp(F)


def _with(arr, index, value):
    out = np.array(arr)
    out[index] = value
    return out


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"f": _with(F, 5, np.nan)}, "^f: contains NaN or inf at index 5"),
        ({"f": _with(F, 7, np.inf)}, "^f: contains NaN or inf"),
        ({"f": _with(F, 9, F[8])}, "^f: frequencies must be strictly increasing"),
        ({"f": F[::-1].copy()}, "^f: frequencies must be strictly increasing"),
        ({"f": F - 50.0}, "^f: frequencies must be positive"),
        ({"f": F[:7], "H": _H[:7]}, "^f: 7 frequency points .* 8 unknown"),
        ({"H": _with(_H, 3, np.nan)}, "^H: contains NaN or inf at index 3"),
        ({"H": _with(_H, 3, complex(np.inf, 0.0))}, "^H: contains NaN or inf"),
        ({"H": _with(_H, 3, 0.0)}, "^H: zero"),
        ({"H": _H[:-1]}, "^H: expected 300 values"),
        ({"num_order": -1}, "^num_order: must be at least 0, got -1"),
        ({"den_order": 0, "num_order": 0}, "^den_order: must be at least 1, got 0"),
        ({"num_order": 4}, "^num_order: must be below den_order"),
        ({"num_order": 5}, "^num_order: must be below den_order"),
        ({"num_order": 2.5}, "^num_order: expected an integer"),
        ({"den_order": True}, "^den_order: expected an integer"),
        ({"weights": np.full(300, -1.0)}, "^weights: must be non-negative"),
        ({"weights": _with(np.ones(300), 0, np.nan)}, "^weights: contains NaN"),
        ({"weights": np.ones(299)}, "^weights: expected 300 values"),
        ({"weights": _with(np.zeros(300), slice(0, 5), 1.0)}, "^f: 5 frequency points"),
        ({"method": "prony"}, "^method: expected one of"),
    ],
)
def test_bad_input_names_the_parameter(kwargs, match):
    args = {"f": F, "H": _H, "num_order": 3, "den_order": 4}
    args.update(kwargs)
    method = args.pop("method", "invfreqs")
    weights = args.pop("weights", None)
    with pytest.raises(InputError, match=match):
        fit_receptance(**args, weights=weights, method=method)
    assert issubclass(InputError, ValueError)


def test_fit_track_names_the_receptance():
    alphas = list(PAPER.freqresp(F))
    alphas[2] = _with(alphas[2], 4, np.nan)
    with pytest.raises(InputError, match=r"^alpha_lt: contains NaN .*index 4 \(cross receptance\)"):
        fit_track(F, *alphas)
    orders = r"^orders\[3\]: num_order: must be below .*\(the torsional model\)"
    with pytest.raises(InputError, match=orders):
        fit_track(F, *PAPER.freqresp(F), orders=((3, 4), (7, 8), (9, 10), (14, 14)))
    with pytest.raises(InputError, match="^f: frequencies must be strictly increasing"):
        fit_track(F[::-1].copy(), *PAPER.freqresp(F))
    with pytest.raises(InputError, match="^orders: expected four"):
        fit_track(F, *PAPER.freqresp(F), orders=((3, 4), (7, 8)))


# --------------------------------------------------------------------------------------------
# CSV


def test_from_csv_round_trip(tmp_path):
    path = tmp_path / "track.csv"
    PAPER.to_csv(path, F)
    header = path.read_text().splitlines()[0]
    assert header == ",".join(CSV_COLUMNS)
    track = fit_track_csv(path, method="vector-fitting")
    for name, tf in zip(NAMES, track.transfer_functions()):
        db, deg = db_and_phase_error(tf, F, getattr(PAPER, name).freqresp(F))
        # The file holds 17 significant digits (lossless), so the acceptance tolerances apply.
        assert np.max(np.abs(db)) <= 1e-3 and np.max(np.abs(deg)) <= 0.01


def test_from_csv_orders_and_column_order(tmp_path):
    # Columns matched by name in any order, comments and extra columns ignored.
    H = PAPER.freqresp(F)
    cols = {"frequency_Hz": F, "note": np.zeros_like(F)}
    for name, h in zip(NAMES, H):
        cols[f"{name}_im"], cols[f"{name}_re"] = h.imag, h.real
    names = list(cols)[::-1]
    lines = ["# measured on track X", ",".join(n.upper() for n in names)]
    lines += [",".join(repr(float(cols[n][i])) for n in names) for i in range(F.size)]
    path = tmp_path / "m.csv"
    path.write_text("\n".join(lines) + "\n")
    f, *alphas = read_receptance_csv(path)
    np.testing.assert_array_equal(f, F)
    for a, h in zip(alphas, H):
        np.testing.assert_array_equal(a, h)
    track = fit_track_csv(path, orders=((1, 2), (3, 4), (3, 4), (5, 6)))
    assert [tf.order for tf in track.transfer_functions()] == [2, 4, 4, 6]


@settings(max_examples=50, deadline=None)
@given(
    st.lists(
        st.tuples(*[st.floats(allow_nan=False, allow_infinity=False, width=64)] * 8),
        min_size=1,
        max_size=20,
    )
)
def test_csv_write_read_is_lossless(tmp_path_factory, rows):
    path = tmp_path_factory.mktemp("csv") / "r.csv"
    v = np.array(rows, dtype=float)
    f = np.arange(1.0, v.shape[0] + 1.0)
    alphas = [v[:, 2 * k] + 1j * v[:, 2 * k + 1] for k in range(4)]
    write_receptance_csv(path, f, *alphas)
    g, *back = read_receptance_csv(path)
    np.testing.assert_array_equal(g, f)
    for a, b in zip(alphas, back):
        np.testing.assert_array_equal(b, a)  # 17 significant digits round-trip a double exactly


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("", "has no header line"),
        ("frequency_Hz,vertical_re\n1,2\n", "missing column 'vertical_im'"),
        (",".join(CSV_COLUMNS) + "\n1,2,3,4,5,6,7,8,x\n", "line 2: column 'torsional_im' is not"),
        (",".join(CSV_COLUMNS) + "\n1,2,3\n", "line 2: no value in column 'lateral_re'"),
    ],
)
def test_bad_csv(tmp_path, text, match):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(InputError, match=match):
        fit_track_csv(path)


def test_missing_csv(tmp_path):
    with pytest.raises(InputError, match="^path: cannot read"):
        fit_track_csv(tmp_path / "nope.csv")


def test_public_names():
    assert wheelrail.fit_receptance is fit_receptance
    assert wheelrail.fit_track is fit_track
    assert wheelrail.fit_track_csv is fit_track_csv
    assert wheelrail.FitQuality is FitQuality
