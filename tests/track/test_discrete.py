"""The rail on discrete sleepers (wheelrail.track.discrete): elements, receptance, statics,
modes."""

from __future__ import annotations

import math

import numpy as np
import pytest

import wheelrail as wr
from wheelrail.track._timoshenko import element_mass, element_stiffness, shape_functions
from wheelrail.track.discrete import DiscreteTrack, TrackModes, pinned_pinned_frequency
from wheelrail.track.receptance import TrackParameters

P = TrackParameters()
F = np.geomspace(50.0, 5000.0, 60)


def db(a, b):
    return np.abs(20.0 * np.log10(np.abs(a) / np.abs(b)))


@pytest.fixture(scope="module")
def small(small_discrete_track):
    # 21 bays (8 end-zone bays) and 8 elements per bay: a few hundred DOFs, fast
    # (tests/conftest.py: one track for the session, its eigen-solves cached on it)
    return small_discrete_track


# ------------------------------------------------------------------------- the element


def test_element_stiffness_is_the_strain_energy_of_the_shape_functions():
    # F&K 1993's closed-form stiffness against the energy integral
    # int EI theta'^2 + kGA (w' - theta)^2 of their shape functions (8-point Gauss, exact for
    # these polynomials; derivatives by central differences, error ~1e-10 relative)
    le, EI, kGA = 0.0375, P.E * P.I, P.kappa * P.G * P.A
    phi = 12.0 * EI / (kGA * le * le)
    t, w = np.polynomial.legendre.leggauss(8)
    xi, h = 0.5 * (t + 1.0), 1e-6
    nw, nt = shape_functions(xi, le, phi)
    dnw = (shape_functions(xi + h, le, phi)[0] - shape_functions(xi - h, le, phi)[0]) / (
        2.0 * h * le
    )
    dnt = (shape_functions(xi + h, le, phi)[1] - shape_functions(xi - h, le, phi)[1]) / (
        2.0 * h * le
    )
    wq = 0.5 * le * w
    k = EI * (dnt.T * wq) @ dnt + kGA * ((dnw - nt).T * wq) @ (dnw - nt)
    ref = element_stiffness(le, EI, kGA)
    np.testing.assert_allclose(k, ref, rtol=1e-6, atol=1e-6 * np.abs(ref).max())


def test_element_mass_reduces_to_the_euler_bernoulli_consistent_mass():
    # phi = 0 and no rotary inertia: the textbook (rho A L / 420) [156, 22L, ...] matrix
    le = 0.3
    m = element_mass(le, 420.0 / le, 0.0, 0.0)
    ref = np.array(
        [
            [156.0, 22.0 * le, 54.0, -13.0 * le],
            [22.0 * le, 4.0 * le**2, 13.0 * le, -3.0 * le**2],
            [54.0, 13.0 * le, 156.0, -22.0 * le],
            [-13.0 * le, -3.0 * le**2, -22.0 * le, 4.0 * le**2],
        ]
    )
    np.testing.assert_allclose(m, ref, rtol=1e-12, atol=1e-12)


def test_simply_supported_bay_converges_to_the_timoshenko_frequency():
    # one bay pinned at both ends against the exact simply supported Timoshenko beam: the
    # first frequency converges monotonically from above, at second order (error / 4 per
    # halving, measured 4.0-4.1); 16 elements are within 0.1 % (measured 0.064 %)
    import scipy.linalg

    EI, kGA, rA, rI = P.E * P.I, P.kappa * P.G * P.A, P.rho * P.A, P.rho * P.I
    exact = pinned_pinned_frequency(P, spacing=0.6)
    err = []
    for ne in (4, 8, 16):
        le = 0.6 / ne
        n = 2 * (ne + 1)
        k, m = np.zeros((n, n)), np.zeros((n, n))
        for e in range(ne):
            d = slice(2 * e, 2 * e + 4)
            k[d, d] += element_stiffness(le, EI, kGA)
            m[d, d] += element_mass(le, rA, rI, 12.0 * EI / (kGA * le * le))
        keep = [i for i in range(n) if i not in (0, n - 2)]
        w2 = scipy.linalg.eigh(k[np.ix_(keep, keep)], m[np.ix_(keep, keep)], eigvals_only=True)
        err.append(math.sqrt(w2[0]) / (2.0 * math.pi) / exact - 1.0)
    assert all(e > 0 for e in err)
    assert 3.5 < err[0] / err[1] < 4.5 and 3.5 < err[1] / err[2] < 4.5
    assert err[2] < 1e-3


def test_pinned_pinned_estimates():
    # Euler-Bernoulli textbook value (pi/L)^2 sqrt(EI/rho A)/(2 pi) = 1427 Hz for Table 1 at
    # 0.6 m; shear (kappa = 0.4) and rotary inertia lower it by a quarter
    eb = pinned_pinned_frequency(spacing=0.6, beam="euler-bernoulli")
    assert eb == pytest.approx(
        (math.pi / 0.6) ** 2 * math.sqrt(P.E * P.I / (P.rho * P.A)) / (2 * math.pi)
    )
    assert 1400.0 < eb < 1450.0
    assert 1040.0 < pinned_pinned_frequency(spacing=0.6) < 1080.0


def test_mid_span_peak_is_the_pinned_pinned_resonance():
    # the pinned-pinned mode has nodes at the sleepers, so the supports do not move it: the
    # mid-span receptance peaks within 2 % of the simply supported Timoshenko bay (the FE
    # error at 16 elements is 0.06 %; the damping and the band's neighbouring modes shift the
    # peak of |alpha| by ~1 %), not at the Euler-Bernoulli estimate (35 % higher)
    t = DiscreteTrack(n_bays=31, end_bays=8)
    f = np.linspace(900.0, 1300.0, 81)
    a = np.abs(t.vertical_receptance(f, position=0.5))
    f_peak = f[np.argmax(a)]
    assert f_peak == pytest.approx(pinned_pinned_frequency(P, spacing=0.6), rel=0.02)
    # and above the sleeper the receptance has its minimum there (within 5 %: a broad trough)
    a0 = np.abs(t.vertical_receptance(f, position=0.0))
    assert f[np.argmin(a0)] == pytest.approx(pinned_pinned_frequency(P, spacing=0.6), rel=0.05)


# ------------------------------------------------------------------------- convergence


def test_receptance_converges_with_element_count():
    # the coarse/fine pair: 4 and 8 elements per bay against 16 (rms of the dB difference over
    # 50 Hz - 5 kHz).  Against 32 elements the error falls ~2x per halving (the features'
    # frequencies converge at second order, their dB error less regularly); against 16, which
    # carries its own error, measured 1.18 -> 0.52 dB, so the test asks for a factor 2 (16
    # elements are within 0.41 dB rms of the exact solution: docs/discrete.md, "Mesh convergence")
    ref = DiscreteTrack(n_bays=21, end_bays=4, elements_per_bay=16).vertical_receptance(
        F, position=0.5
    )
    rms = []
    for ne in (4, 8):
        a = DiscreteTrack(n_bays=21, end_bays=4, elements_per_bay=ne).vertical_receptance(
            F, position=0.5
        )
        rms.append(np.sqrt(np.mean(db(a, ref) ** 2)))
    assert rms[1] < rms[0] / 2.0
    assert rms[1] < 0.6


def test_receptance_converges_with_track_length():
    # 21 and 41 bays against 81 (all with 6 graded end bays; 4 elements, enough to compare
    # lengths since the element error is common to all three): the rms difference falls
    # (measured 0.40 -> 0.13 dB) and 41 bays are within 0.25 dB rms
    kw = dict(elements_per_bay=4, end_bays=6)
    ref = DiscreteTrack(n_bays=81, **kw).vertical_receptance(F, position=0.0)
    rms = []
    for nb in (21, 41):
        a = DiscreteTrack(n_bays=nb, **kw).vertical_receptance(F, position=0.0)
        rms.append(np.sqrt(np.mean(db(a, ref) ** 2)))
    assert rms[1] < rms[0] / 2.0
    assert rms[1] < 0.25


def test_receptance_is_symmetric_about_mid_span(small):
    # an odd number of bays and a symmetric mesh: x and 1 - x are mirror images, so the
    # receptances agree to roundoff (1e-9 relative leaves room for the sparse LU)
    f = np.array([60.0, 550.0, 1060.0, 3000.0])
    for x in (0.0, 0.125, 0.3):
        np.testing.assert_allclose(
            small.vertical_receptance(f, position=x),
            small.vertical_receptance(f, position=1.0 - x),
            rtol=1e-9,
        )


def test_receptance_is_continuous_within_an_element(small):
    # the load moves continuously: inside an element and across a node the receptance varies
    # smoothly (a point 1e-7 of a bay either side of a node differs by < 1e-5 relative)
    node = 3 / 8
    a = small.vertical_receptance(800.0, position=node - 1e-7)
    b = small.vertical_receptance(800.0, position=node + 1e-7)
    assert abs(a / b - 1.0) < 1e-5


# ------------------------------------------------------------------- against the continuous track


def test_low_frequency_tends_to_the_continuous_track():
    # at 5 Hz the track deflects quasi-statically over ~5 m, many bays: the bay average of the
    # discrete receptance is within 2 % of the continuous one (measured 1.1 %: the rail sags
    # between point supports, a small effect of order k_s L^3 / EI) and the variation across
    # the bay is a few per cent
    t = DiscreteTrack(n_bays=41, end_bays=8, elements_per_bay=8)
    xs = np.linspace(0.0, 1.0, 9)[:-1]
    a = np.array([t.vertical_receptance(5.0, position=x) for x in xs])
    c = wr.vertical_receptance(5.0, P)
    assert abs(np.mean(a) / c - 1.0) < 0.02
    assert 0.01 < abs(a[4]) / abs(a[0]) - 1.0 < 0.1


def test_closer_sleepers_tend_to_the_continuous_track():
    # per-length values held, the spacing shrinks 0.6 -> 0.3 -> 0.15 m (same element length,
    # same rail length, same end zone length): the bay-averaged receptance approaches the
    # continuous one over 50 Hz - 5 kHz (rms dB error measured 1.69, 0.19, 0.14; the 0.6 m
    # track's error is mostly the pinned-pinned resonance at 1.06 kHz, which moves out of the
    # band as L shrinks)
    f = np.geomspace(50.0, 5000.0, 40)
    c = wr.vertical_receptance(f, P)
    rms = []
    for L, ne in ((0.6, 8), (0.3, 4), (0.15, 2)):
        scale = round(0.6 / L)
        t = DiscreteTrack(spacing=L, n_bays=30 * scale + 1, end_bays=8 * scale, elements_per_bay=ne)
        xs = np.arange(ne) / ne
        avg = np.mean([t.vertical_receptance(f, position=x) for x in xs], axis=0)
        rms.append(np.sqrt(np.mean(db(avg, c) ** 2)))
    assert rms[0] > rms[1] > rms[2]
    assert rms[2] < 0.4


# ------------------------------------------------------------------------- statics, independently


def bloch_static(p, L, x0, nq=64, m_max=4000):
    """Static deflection of an INFINITE periodically supported Timoshenko beam at x0 per load.

    Floquet-Bloch: loads at x0 + nL with phase exp(i q n L) give the periodic Green's function
    g(y) = (1/L) sum_m H(k_m) exp(i k_m y), k_m = q + 2 pi m / L, H(k) = 1/(EI k^4) +
    1/(kGA k^2); the support reaction R solves g(-x0) - R g(0) = R / k_s, and the deflection at
    x0 is g(0) - R g(x0); averaging over q in the Brillouin zone gives the single load.  The
    m = 0 term (~ 1/q^4) cancels analytically.  Complex stiffnesses carry the loss factors.
    """
    EI = p.E * p.I * (1 + 1j * p.eta_r)
    kGA = p.kappa * p.G * p.A * (1 + 1j * p.eta_r)
    kp, kb = p.k_pv * L * (1 + 1j * p.eta_p), p.k_bv * L * (1 + 1j * p.eta_b)
    ks = kp * kb / (kp + kb)
    q = (np.arange(nq) + 0.5) / nq * 2 * np.pi / L - np.pi / L  # midpoint rule, periodic
    m = np.arange(-m_max, m_max + 1)
    m = m[m != 0]
    k = q[:, None] + 2 * np.pi * m[None, :] / L
    h = (1 / (EI * k**4) + 1 / (kGA * k**2)) / L
    a = (1 / (EI * q**4) + 1 / (kGA * q**2)) / L
    h0, hp, hm = h.sum(1), (h * np.exp(1j * k * x0)).sum(1), (h * np.exp(-1j * k * x0)).sum(1)
    ep, em = np.exp(1j * q * x0), np.exp(-1j * q * x0)
    g0 = a + h0
    num = g0 / ks + a * (2 * h0 - hp * em - hm * ep) + h0 * h0 - hp * hm
    return (num / (1 / ks + g0)).mean()


@pytest.mark.parametrize("x", [0.0, 0.25, 0.5])
def test_static_receptance_matches_the_infinite_periodic_beam(x):
    # The FE is exact statically for loads at nodes; the Bloch sum is a different method on
    # an infinite track.  Agreement to 1e-4 relative (measured 2e-6 - 6e-6: the Fourier series
    # is cut at |m| = 4000, whose shear tail is ~1e-5 of the total; the finite track's ends,
    # ~24 m away against a static decay length of ~1 m, are invisible)
    t = DiscreteTrack(n_bays=41, elements_per_bay=8)
    fe = t.static_receptance(position=x, damped=True)
    ref = bloch_static(P, 0.6, x * 0.6)
    assert abs(fe / ref - 1.0) < 1e-4
    # the f -> 0 limit of the dynamic receptance is the same number (0.01 Hz: inertia terms
    # are (f / 50 Hz)^2 ~ 4e-8 of the stiffness)
    assert abs(t.vertical_receptance(0.01, position=x) / fe - 1.0) < 1e-5


def test_static_stiffness_varies_across_the_bay():
    # mid-span is softer than above a sleeper, by 4.2 % in |alpha| for Table 1 (both methods);
    # with stiffer pads relative to the rail the variation grows (Euler-Bernoulli periodic
    # theory: it scales with k_s L^3 / EI)
    for kpv in (583e6, 2000e6):
        p = P.replace(k_pv=kpv)
        t = DiscreteTrack(p, n_bays=41, elements_per_bay=8)
        fe = [abs(t.static_receptance(position=x, damped=True)) for x in (0.0, 0.5)]
        ref = [abs(bloch_static(p, 0.6, x * 0.6)) for x in (0.0, 0.5)]
        np.testing.assert_allclose(fe, ref, rtol=1e-4)
    r583 = abs(bloch_static(P, 0.6, 0.3)) / abs(bloch_static(P, 0.6, 0.0)) - 1.0
    r2000 = (
        abs(bloch_static(P.replace(k_pv=2000e6), 0.6, 0.3))
        / abs(bloch_static(P.replace(k_pv=2000e6), 0.6, 0.0))
        - 1.0
    )
    assert 0.03 < r583 < 0.06 and r2000 > r583


# ------------------------------------------------------------------------- modes


def test_modes_are_mass_normalised_and_their_sum_converges_to_the_direct_solve(small):
    modes = small.modes(fmax=15e3)
    m = small.mass_matrix()
    np.testing.assert_allclose(
        modes.shapes.T @ (m @ modes.shapes), np.eye(modes.n_modes), atol=1e-9
    )
    f = np.geomspace(50.0, 5000.0, 120)
    for x in (0.0, 0.5):
        direct = small.vertical_receptance(f, position=x)
        full = modes.receptance(f, position=x, coupling="full")
        # fmax = 3 x the band plus the static residual: within 0.1 dB and 1 % over 50 Hz -
        # 5 kHz (measured 0.015 dB on 41 bays; the truncation error falls from 0.8 dB at
        # fmax = 10 kHz, docs/discrete.md "Modal truncation")
        assert db(full, direct).max() < 0.1
        np.testing.assert_allclose(full, direct, rtol=0.012)
        # dropping the off-diagonal damping errs by several dB (non-proportional damping)
        diag = modes.receptance(f, position=x, coupling="diagonal")
        assert db(diag, direct).max() > 3.0


def test_residual_correction_helps(small):
    modes = small.modes(fmax=15e3)
    sel = modes.frequencies < 8e3
    trunc = TrackModes(
        small, modes.omega[sel], modes.shapes[:, sel], modes.damping_matrix[np.ix_(sel, sel)]
    )
    f = np.geomspace(50.0, 5000.0, 60)
    direct = small.vertical_receptance(f, position=0.5)
    with_r = db(trunc.receptance(f, position=0.5, residual=True), direct)
    without = db(trunc.receptance(f, position=0.5, residual=False), direct)
    assert np.sqrt(np.mean(with_r**2)) < 0.5 * np.sqrt(np.mean(without**2))


def test_shape_at_uses_the_element_shape_functions(small):
    modes = small.modes(fmax=5e3)
    x = modes.node_x
    rail = modes.rail_shapes()
    # at a node: the nodal displacement; either side of a node: continuous
    np.testing.assert_allclose(modes.shape_at(x[37]), rail[37, 0], rtol=1e-12, atol=1e-15)
    scale = np.abs(rail[:, 0]).max()
    d = modes.shape_at(x[37] - 1e-9) - modes.shape_at(x[37] + 1e-9)
    assert np.abs(d).max() < 1e-6 * scale
    # the position in a bay maps onto the rail coordinate
    assert small.position(0.0) == pytest.approx(small.sleeper_positions[small.central_bay])
    assert small.position(1.0) == pytest.approx(small.sleeper_positions[small.central_bay + 1])


# ------------------------------------------------------------------------- parameters and variation


def test_per_support_conversion():
    t = DiscreteTrack(P.replace(k_pv=500e6), spacing=0.65, n_bays=11, end_bays=2)
    np.testing.assert_allclose(t.pad_stiffness, 500e6 * 0.65)
    np.testing.assert_allclose(t.ballast_stiffness, P.k_bv * 0.65)
    np.testing.assert_allclose(t.sleeper_mass, P.m_s * 0.65)
    assert t.rail_length == pytest.approx(12 * 0.65)
    assert t.pad_stiffness.size == 12


def test_random_variation_is_seeded_and_has_the_asked_spread():
    a = DiscreteTrack(n_bays=401, end_bays=4, pad_cv=0.3, ballast_cv=0.2, spacing_cv=0.05, seed=7)
    b = DiscreteTrack(n_bays=401, end_bays=4, pad_cv=0.3, ballast_cv=0.2, spacing_cv=0.05, seed=7)
    np.testing.assert_array_equal(a.pad_stiffness, b.pad_stiffness)
    np.testing.assert_array_equal(a.bay_lengths, b.bay_lengths)
    # 402 samples: the sample CV is within ~4 standard errors (~0.05 for cv = 0.3) of the asked
    for values, cv in ((a.pad_stiffness, 0.3), (a.ballast_stiffness, 0.2), (a.bay_lengths, 0.05)):
        assert np.std(values) / np.mean(values) == pytest.approx(cv, rel=0.2)
    c = DiscreteTrack(n_bays=401, end_bays=4, pad_cv=0.3, seed=8)
    assert not np.array_equal(a.pad_stiffness, c.pad_stiffness)
    # no variation: exactly periodic
    np.testing.assert_array_equal(DiscreteTrack(n_bays=11, end_bays=2, seed=3).bay_lengths, 0.6)


def test_dispatch_through_vertical_receptance(small):
    f = np.array([100.0, 1000.0])
    np.testing.assert_array_equal(
        wr.vertical_receptance(f, track=small, position=0.5),
        small.vertical_receptance(f, position=0.5),
    )
    # the continuous behaviour is untouched, whichever way the parameters come in
    np.testing.assert_array_equal(wr.vertical_receptance(f, track=P), wr.vertical_receptance(f))
    np.testing.assert_array_equal(
        wr.vertical_receptance(f, position=0.3), wr.vertical_receptance(f)
    )


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(spacing=0.0), "spacing"),
        (dict(spacing=-0.6), "spacing"),
        (dict(spacing=float("nan")), "spacing"),
        (dict(n_bays=2), "n_bays"),
        (dict(n_bays=10.5), "n_bays"),
        (dict(elements_per_bay=3), "elements_per_bay"),
        (dict(elements_per_bay=0), "elements_per_bay"),
        (dict(pad_cv=-0.1), "pad_cv"),
        (dict(ballast_cv=float("nan")), "ballast_cv"),
        (dict(spacing_cv=-1.0), "spacing_cv"),
        (dict(n_bays=11, end_bays=6), "end_bays"),
        (dict(end_loss_factor=-0.1), "end_loss_factor"),
        (dict(params="table 1"), "params"),
        (dict(seed=1.5), "seed"),
    ],
)
def test_bad_track_input(kwargs, name):
    with pytest.raises(wr.InputError, match=f"^{name}: "):
        DiscreteTrack(**kwargs)


def test_negative_or_nan_stiffness_is_refused():
    with pytest.raises(wr.InputError, match=r"^TrackParameters.k_pv: "):
        DiscreteTrack(P.replace(k_pv=-1e6))
    with pytest.raises(wr.InputError, match=r"^TrackParameters.k_bv: "):
        DiscreteTrack(P.replace(k_bv=float("nan")))


@pytest.mark.parametrize("position", [-0.1, 1.1, float("nan"), "mid"])
def test_bad_position(small, position):
    with pytest.raises(wr.InputError, match="^position: "):
        small.vertical_receptance(100.0, position=position)
    with pytest.raises(wr.InputError, match="^position: "):
        wr.vertical_receptance(100.0, track=small, position=position)
    if not isinstance(position, str):
        with pytest.raises(wr.InputError, match="^position: "):
            wr.vertical_receptance(100.0, position=position)


def test_bad_dispatch_and_frequency(small):
    with pytest.raises(wr.InputError, match="^track: "):
        wr.vertical_receptance(100.0, P, track=small)
    with pytest.raises(wr.InputError, match="^track: "):
        wr.vertical_receptance(100.0, track="discrete")
    with pytest.raises(wr.InputError, match="^beam: "):
        wr.vertical_receptance(100.0, track=small, beam="euler-bernoulli")
    with pytest.raises(wr.InputError, match="^f: "):
        small.vertical_receptance([100.0, float("nan")])
    with pytest.raises(wr.InputError, match="^fmax: "):
        small.modes(fmax=-1.0)
    with pytest.raises(wr.InputError, match="^fmax: "):
        small.modes(fmax=1.0)  # below the first mode
    with pytest.raises(wr.InputError, match="^s: "):
        small.modes(fmax=5e3).shape_at(-1.0)


def test_docstring_examples_exist():
    import doctest

    from wheelrail.track import discrete

    # Counted, not run: meta/test_doctests.py runs every public module's examples once.
    finder = doctest.DocTestFinder()
    assert sum(len(t.examples) for t in finder.find(discrete)) > 0


def test_every_point_receptance_takes_one_position():
    # vertical_receptance, viscous_receptance and static_receptance share one check of the load
    # point: an array of positions is an InputError naming position (static_receptance used to
    # fail inside float()).
    t = DiscreteTrack(n_bays=9, end_bays=2, elements_per_bay=4)
    for call in (
        lambda: t.vertical_receptance(100.0, position=[0.0, 0.5]),
        lambda: t.viscous_receptance(100.0, position=[0.0, 0.5]),
        lambda: t.static_receptance(position=[0.0, 0.5]),
    ):
        with pytest.raises(wr.InputError, match="^position: must be a single number"):
            call()
