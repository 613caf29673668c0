"""Causal (viscous) damping of the discrete track and its state-space modes
(wheelrail.track.statespace).

References independent of the modal code: the closed-form eigenvalues of one DOF, the roots of
the characteristic polynomial of two DOFs, the direct sparse frequency-domain solve, the static
solve, and the matrix exponential of the 2n first-order system.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
import scipy.signal
import scipy.sparse.linalg

import wheelrail as wr
from wheelrail.track.discrete import DiscreteTrack, ViscousDamping, support_resonances
from wheelrail.track.receptance import TrackParameters
from wheelrail.track.statespace import StateSpaceModes, quadratic_modes

F = np.geomspace(50.0, 5000.0, 80)


def db(a, b):
    return np.abs(20.0 * np.log10(np.abs(a) / np.abs(b)))


@pytest.fixture(scope="module")
def small(small_discrete_track):
    # 21 bays (4 graded end bays each side), 8 elements per bay: 376 DOFs, dense eig ~0.4 s
    # (tests/conftest.py: one track for the session, its eigen-solves cached on it)
    return small_discrete_track


@pytest.fixture(scope="module")
def small_modes(small):
    return small.state_space_modes(fmax=15e3)


def modal_sum(lam, phi, w, iw):
    """Receptance of the kept modes, both members of each pair written out (eq. Q2)."""
    pair = w == 2.0
    terms = np.where(
        pair,
        phi**2 / (iw - lam) + np.conj(phi) ** 2 / (iw - np.conj(lam)),
        w * phi**2 / (iw - lam),
    )
    return np.sum(terms, axis=-1)


# ------------------------------------------------------------------ one and two DOFs


@pytest.mark.parametrize("method", ["dense"])
def test_one_dof_underdamped(method):
    m, c, k = 2.0, 3.0, 800.0
    lam, phi, w = quadratic_modes([[m]], [[c]], [[k]], omega_max=1e3, method=method)
    wn, zeta = np.sqrt(k / m), c / (2.0 * np.sqrt(k * m))
    expected = -zeta * wn + 1j * wn * np.sqrt(1.0 - zeta**2)
    assert lam.shape == (1,) and w.tolist() == [2.0]
    np.testing.assert_allclose(lam[0], expected, rtol=1e-13)  # roundoff of a 2x2 eig
    # phi^T (2 lam M + C) phi = 1
    np.testing.assert_allclose(phi[0, 0] ** 2 * (2.0 * lam[0] * m + c), 1.0, rtol=1e-13)
    iw = 2j * np.pi * np.array([1.0, 3.2, 30.0])[:, None]
    exact = 1.0 / (k + iw[:, 0] * c + iw[:, 0] ** 2 * m)
    np.testing.assert_allclose(modal_sum(lam, phi[0], w, iw), exact, rtol=1e-12)


def test_one_dof_overdamped_has_two_real_modes_of_opposite_weight():
    # c^2 > 4 m k: lam = (-c +- sqrt(c^2 - 4mk)) / 2m; the slower root has
    # phi^T (2 lam M + C) phi > 0, the faster < 0 (weight -1 keeps its shape real)
    m, c, k = 1.0, 10.0, 9.0
    lam, phi, w = quadratic_modes([[m]], [[c]], [[k]], omega_max=100.0)
    np.testing.assert_allclose(lam, [-1.0, -9.0], rtol=1e-13)
    assert np.all(lam.imag == 0.0) and np.all(phi.imag == 0.0)
    assert w.tolist() == [1.0, -1.0]
    iw = 2j * np.pi * np.array([0.01, 0.3, 5.0])[:, None]
    exact = 1.0 / (k + iw[:, 0] * c + iw[:, 0] ** 2 * m)
    np.testing.assert_allclose(modal_sum(lam, phi[0], w, iw), exact, rtol=1e-12)
    # omega_max drops the fast root
    lam1, _, w1 = quadratic_modes([[m]], [[c]], [[k]], omega_max=5.0)
    np.testing.assert_allclose(lam1, [-1.0], rtol=1e-13)
    assert w1.tolist() == [1.0]


def test_two_dof_non_proportional_eigenvalues_are_the_characteristic_roots():
    # det(lam^2 M + lam C + K) = 0, a quartic in lam, solved by numpy.roots: independent
    M = np.diag([2.0, 1.0])
    K = np.array([[600.0, -200.0], [-200.0, 200.0]])
    C = np.array([[0.5, 0.0], [0.0, 8.0]])  # damper on DOF 2 only: not proportional
    lam, phi, w = quadratic_modes(M, C, K, omega_max=1e3)

    # coefficients of det of [[a0 l^2 + b0 l + c0, b1 l + c1], [b1 l + c1, a2 l^2 + b2 l + c2]]
    p11 = np.array([M[0, 0], C[0, 0], K[0, 0]])
    p22 = np.array([M[1, 1], C[1, 1], K[1, 1]])
    p12 = np.array([M[0, 1], C[0, 1], K[0, 1]])
    roots = np.roots(np.polysub(np.polymul(p11, p22), np.polymul(p12, p12)))
    upper = np.sort_complex(roots[roots.imag > 0])
    np.testing.assert_allclose(np.sort_complex(lam), upper, rtol=1e-10)  # quartic roots
    # the full receptance matrix from the modes against the direct inverse
    for f in (0.5, 2.0, 3.5, 10.0):
        s = 2j * np.pi * f
        h = np.linalg.inv(s * s * M + s * C + K)
        hm = sum(
            np.outer(phi[:, j], phi[:, j]) / (s - lam[j])
            + np.outer(phi[:, j].conj(), phi[:, j].conj()) / (s - lam[j].conj())
            for j in range(lam.size)
        )
        np.testing.assert_allclose(hm, h, rtol=1e-11, atol=1e-14 * np.abs(h).max())


def test_bad_solver_input():
    with pytest.raises(wr.InputError, match="^omega_max: "):
        quadratic_modes([[1.0]], [[0.1]], [[1.0]], omega_max=-1.0)
    with pytest.raises(wr.InputError, match="^method: "):
        quadratic_modes([[1.0]], [[0.1]], [[1.0]], omega_max=1.0, method="qz")


# ------------------------------------------------------------------ the damping matrix


def test_support_resonances_are_the_two_mass_frequencies():
    # the eigenvalues of the two-mass system (rail mass on pad over sleeper mass on ballast)
    p = TrackParameters()
    m = np.diag([p.rho * p.A, p.m_s])
    k = np.array([[p.k_pv, -p.k_pv], [-p.k_pv, p.k_pv + p.k_bv]])
    w2 = scipy.linalg.eigh(k, m, eigvals_only=True)
    np.testing.assert_allclose(support_resonances(p), np.sqrt(w2) / (2 * np.pi), rtol=1e-12)
    # section 2: "about 80 Hz (track on ballast) and 550 Hz (rail on pads)"
    assert 75 < support_resonances(p)[0] < 85 and 530 < support_resonances(p)[1] < 570


def test_damping_matrix_is_the_hysteretic_loss_at_the_reference_frequencies(small):
    # C w_ref = K_i element by element: with every reference at one frequency f0,
    # 2 pi f0 C = K_i exactly, so the viscous and hysteretic receptances agree at f0
    f0 = 700.0
    t = small.replace(damping=ViscousDamping(pad=f0, ballast=f0, rail=f0, end=f0))
    _, k_i = t.stiffness_matrices()
    c = t.damping_matrix()
    np.testing.assert_allclose(
        (2 * np.pi * f0 * c - k_i).toarray(), 0.0, atol=1e-9 * abs(k_i).max()
    )
    for x in (0.0, 0.5):
        np.testing.assert_allclose(
            t.viscous_receptance(f0, position=x), t.vertical_receptance(f0, position=x), rtol=1e-10
        )


def test_viscous_damping_leaves_the_statics_unchanged(small):
    # at 1e-5 Hz the viscous receptance is the undamped static one (w C ~ eta_b f / f_ballast K
    # ~ 1.3e-7 K, below the 1e-6 tolerance), whereas the hysteretic one keeps its loss
    # (|1 + i eta| up to 1.4 for the ballast)
    for x in (0.0, 0.25, 0.5):
        static = small.static_receptance(position=x)
        a = small.viscous_receptance(1e-5, position=x)
        np.testing.assert_allclose(a, static, rtol=1e-6)
        assert abs(small.vertical_receptance(1e-5, position=x)) < 0.9 * static
    # and the stiffness variation across the bay is the undamped one (3.9 % softer at mid-span)
    ratio = small.viscous_receptance(1e-5, position=0.5) / small.viscous_receptance(
        1e-5, position=0.0
    )
    np.testing.assert_allclose(
        ratio.real, small.static_receptance(position=0.5) / small.static_receptance(), rtol=1e-6
    )


def test_viscous_end_zones_still_absorb():
    # the track-length convergence of tests/track/test_discrete.py, for the viscous model: 21 and 41
    # bays against 81 (4 elements, 6 graded end bays).  Measured 0.46 -> 0.15 dB rms (the
    # hysteretic track: 0.40 -> 0.14), so the same bounds as the hysteretic test hold
    kw = dict(elements_per_bay=4, end_bays=6)
    f = np.geomspace(50.0, 5000.0, 60)
    ref = DiscreteTrack(n_bays=81, **kw).viscous_receptance(f, position=0.0)
    rms = []
    for nb in (21, 41):
        a = DiscreteTrack(n_bays=nb, **kw).viscous_receptance(f, position=0.0)
        rms.append(np.sqrt(np.mean(db(a, ref) ** 2)))
    assert rms[1] < rms[0] / 2.0
    assert rms[1] < 0.25


# ------------------------------------------------------------------ the track's modes


def test_modal_sum_equals_the_direct_viscous_solve(small, small_modes):
    # fmax = 15 kHz on 21 bays: measured max 0.03 dB without and 0.002 dB with the residual;
    # the bounds leave 3x room
    for x in (0.0, 0.25, 0.5):
        direct = small.viscous_receptance(F, position=x)
        bare = small_modes.receptance(F, position=x, residual=False)
        full = small_modes.receptance(F, position=x, residual=True)
        assert db(bare, direct).max() < 0.1
        assert db(full, direct).max() < 0.006
        assert np.max(np.abs(full - direct) / np.abs(direct)) < 2e-3


def test_all_modes_are_the_exact_receptance():
    # with every eigenvalue kept the modal sum is the direct solve to roundoff, no residual
    t = DiscreteTrack(n_bays=5, elements_per_bay=4, end_bays=1)
    ss = t.state_space_modes(fmax=1e12)
    n = t.mass_matrix().shape[0]
    n_pair = int(np.sum(ss.weight == 2.0))
    assert 2 * n_pair + int(np.sum(ss.weight != 2.0)) == 2 * n  # every eigenvalue once
    # the static residual vanishes away from the end zones; inside them the nearly critically
    # damped element modes of the high end-zone loss are ill-conditioned (measured 7e-4 of the
    # static receptance at the rail ends, 3e-8 at the inner edge of the end zone, 1e-12 in the
    # central bay)
    inner = (ss.node_x > t.sleeper_positions[1]) & (ss.node_x < t.sleeper_positions[-2])
    r = ss.static_residual(ss.node_x[inner])
    assert np.max(np.abs(r)) < 1e-7 * t.static_receptance()
    for x in (0.0, 0.25, 0.5):  # nodes
        np.testing.assert_allclose(
            ss.receptance(F, position=x, residual=False),
            t.viscous_receptance(F, position=x),
            rtol=1e-7,  # the 2n-eig of a matrix with a 1e6 spread of |lam|
        )
    # between nodes both add the loaded element's own clamped flexibility g (1 % here), the
    # modal model in its static residual (which is then g alone: every mode is kept)
    s = float(t.position(0.3))
    g = float(ss.interior_flexibility(s))
    assert g > 0.005 * t.static_receptance(position=0.3)
    np.testing.assert_allclose(ss.static_residual(s), g, rtol=1e-6)
    np.testing.assert_allclose(
        ss.receptance(F, position=0.3, residual=True),
        t.viscous_receptance(F, position=0.3),
        rtol=1e-7,
    )


def test_static_residual_makes_the_static_receptance_exact(small, small_modes):
    s = small.position(np.array([0.0, 0.1, 0.25, 0.5, 0.9]))
    exact = np.array([small.static_receptance(position=x) for x in (0.0, 0.1, 0.25, 0.5, 0.9)])
    total = small_modes.modal_static(s) + small_modes.static_residual(s)
    np.testing.assert_allclose(total, exact, rtol=1e-10)
    # the residual is a small correction, of one sign (flexibility left out)
    r = small_modes.static_residual(s)
    assert np.all(r > 0.0) and np.all(r < 0.05 * exact)
    # and the blocks are symmetric
    np.testing.assert_allclose(
        small_modes.residual_blocks, np.swapaxes(small_modes.residual_blocks, 1, 2), atol=1e-20
    )
    # receptance(residual=True) tends to it at low frequency
    np.testing.assert_allclose(small_modes.receptance(1e-5, position=0.5), exact[3], rtol=1e-6)


def test_conjugate_pairs_and_layout(small, small_modes):
    ss = small_modes
    assert isinstance(ss, StateSpaceModes) and ss.n_modes == ss.lam.size
    pair = ss.weight == 2.0
    assert np.all(ss.lam[pair].imag > 0.0) and np.all(ss.lam[~pair].imag == 0.0)
    assert np.all(ss.lam.real < 0.0)  # every mode decays
    assert np.all(np.abs(ss.lam) <= 2 * np.pi * 15e3) and ss.max_abs_lam <= 2 * np.pi * 15e3
    assert set(np.unique(ss.weight)) <= {2.0, 1.0, -1.0}
    n_nodes = ss.node_x.size
    assert ss.rail_shapes.shape == (n_nodes, 2, ss.n_modes)
    assert ss.rail_shapes.dtype == np.complex128 and ss.lam.dtype == np.complex128
    assert ss.element_length.shape == ss.element_phi.shape == (n_nodes - 1,)
    assert ss.residual_blocks.shape == (n_nodes - 1, 4, 4)
    np.testing.assert_allclose(np.diff(ss.node_x), ss.element_length, rtol=1e-12)
    # the normalisation phi^T (2 lam M + C) phi = 1 (or the weight's sign for a real lam)
    m, c = small.mass_matrix(), small.damping_matrix()
    for j in (0, 1, ss.n_modes // 2, ss.n_modes - 1):
        v = ss.shapes[:, j]
        d = v @ (2 * ss.lam[j] * (m @ v) + c @ v)
        np.testing.assert_allclose(d, 1.0 if pair[j] else ss.weight[j], rtol=1e-9)
    # shape_at at a node is the nodal deflection
    k = 37
    np.testing.assert_allclose(ss.shape_at(ss.node_x[k]), ss.rail_shapes[k, 0], rtol=1e-12)
    # cached
    assert small.state_space_modes(fmax=15e3) is ss


def test_arnoldi_agrees_with_dense(small, small_modes):
    # shift-invert ARPACK finds the same underdamped modes (the real end-zone modes cluster and
    # ARPACK may miss some of them, which the residual then carries): the receptances agree
    ss = small.state_space_modes(fmax=15e3, method="arnoldi")
    for x in (0.0, 0.5):
        direct = small.viscous_receptance(F, position=x)
        assert db(ss.receptance(F, position=x), direct).max() < 0.01
    # the clearly underdamped modes below 10 kHz are the same (near-critical end-zone pairs,
    # Im lam < 1e-3 |lam|, are ill-conditioned and left out of the comparison)

    def clear(lam):
        lam = lam[(lam.imag > 1e-3 * np.abs(lam)) & (np.abs(lam) < 2 * np.pi * 10e3)]
        return lam[np.argsort(lam.imag)]

    # (two eigensolvers of a non-normal problem: measured 8e-7 relative, so 1e-5)
    np.testing.assert_allclose(clear(ss.lam), clear(small_modes.lam), rtol=1e-5)


def test_impulse_response_against_the_first_order_system():
    # the time-domain form (Q3): the rail displacement at s after a unit impulse at s is
    # sum_j w_j Re(phi_j(s)^2 exp(lam_j t)).  Reference: the 2n first-order system
    # x' = A x + B F, u = C x, impulse response by scipy.signal (matrix exponential)
    t = DiscreteTrack(n_bays=3, elements_per_bay=2, end_bays=1)
    ss = t.state_space_modes(fmax=1e12)
    m = t.mass_matrix().toarray()
    k, _ = t.stiffness_matrices()
    k = k.toarray()
    c = t.damping_matrix().toarray()
    n = m.shape[0]
    s = float(t.position(0.3))
    dofs, nv = t._load_vector(s)
    b = np.zeros(n)
    b[dofs] = nv
    minv = np.linalg.inv(m)
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ k, -minv @ c]])
    bb = np.concatenate([np.zeros(n), minv @ b])[:, None]
    cc = np.concatenate([b, np.zeros(n)])[None, :]
    times = np.linspace(0.0, 0.02, 401)
    _, y = scipy.signal.impulse((a, bb, cc, np.zeros((1, 1))), T=times)
    phi = ss.shape_at(s)
    h = np.sum(ss.weight * np.real(phi**2 * np.exp(np.outer(times, ss.lam))), axis=1)
    np.testing.assert_allclose(h, y, atol=1e-7 * np.max(np.abs(y)))  # expm roundoff
    # the response starts at zero (displacement after a force impulse), as a causal one must
    assert abs(h[0]) < 1e-9 * np.max(np.abs(h))


def test_bad_input(small):
    with pytest.raises(wr.InputError, match="^damping: "):
        DiscreteTrack(n_bays=5, end_bays=1, damping=(1.0, 2.0))
    for name in ("pad", "ballast", "rail", "end"):
        with pytest.raises(wr.InputError, match=f"^{name}: "):
            ViscousDamping(**{name: -1.0})
        with pytest.raises(wr.InputError, match=f"^{name}: "):
            ViscousDamping(**{name: float("nan")})
    with pytest.raises(wr.InputError, match="^fmax: "):
        small.state_space_modes(fmax=0.0)
    with pytest.raises(wr.InputError, match="^fmax: "):
        small.state_space_modes(fmax=1.0)  # no mode that slow
    with pytest.raises(wr.InputError, match="^method: "):
        small.state_space_modes(method="lapack")
    with pytest.raises(wr.InputError, match="^s: "):
        small.state_space_modes(fmax=15e3).static_residual(-1.0)
    with pytest.raises(wr.InputError, match="^position: "):
        small.viscous_receptance(100.0, position=1.5)
    with pytest.raises(wr.InputError, match="^f: "):
        small.viscous_receptance(-1.0)


def test_viscous_is_close_to_hysteretic_and_the_tuned_references_help(small):
    # the causal model against the hysteretic one over 50 Hz - 5 kHz at the sleeper and
    # mid-span.  The default track measures 1.0-1.1 dB rms with the default references and
    # 1.2 dB with the pad at its resonance / the rail at the pinned-pinned frequency
    # (docs/discrete.md); this 21-bay track measures 1.13 and 1.22 dB
    def rms(t):
        e = np.concatenate(
            [
                db(t.viscous_receptance(F, position=x), t.vertical_receptance(F, position=x))
                for x in (0.0, 0.5)
            ]
        )
        return np.sqrt(np.mean(e**2))

    tuned = rms(small)
    physical = rms(small.replace(damping=ViscousDamping(pad=549.6, rail=1060.3)))
    assert tuned < 1.4
    assert tuned < physical


def test_default_fmax_for_the_moving_wheel(small, small_modes):
    # the default fmax (7 kHz) with the residual, on the 21-bay test track (the 41-bay
    # for_moving_wheel track measures 0.57 dB max over 200 frequencies, docs/discrete.md; this
    # one 0.35 dB on 80); |lam| dt at dt = 2 us is far inside the RK4 stability bound (2.8)
    ss = small.state_space_modes()
    assert ss.omega_max == 2 * np.pi * wr.track.discrete.DEFAULT_STATE_SPACE_FMAX
    assert ss.n_modes < small_modes.n_modes
    assert ss.max_abs_lam * 2e-6 < 0.09
    for x in (0.0, 0.5):
        direct = small.viscous_receptance(F, position=x)
        assert db(ss.receptance(F, position=x), direct).max() < 1.0
    t = DiscreteTrack.for_moving_wheel(spacing=0.65)
    assert (t.n_bays, t.elements_per_bay, t.spacing) == (41, 12, 0.65)


def test_a_slowly_moving_load_sees_the_static_deflection_across_the_bay(small):
    # (Q3) with the contact moving: a constant 100 kN load moved at 1 m/s over one bay (the
    # sleeper-passing frequency 1.7 Hz, far below every mode) from the static modal state,
    # stepped exactly for a piecewise-constant load (z <- e^{lam dt} z + (e^{lam dt} - 1)/lam
    # phi(s) F).  The rail deflection under the load, modes plus static residual, must follow
    # the static deflection of the direct static solve at each position (quasi-static; the
    # lag is ~V phi' / lam^2: measured 5.5e-5 relative, bound 1e-3), so its ripple is the
    # static stiffness variation across the bay (3.907 % against 3.899 %, bound 2 %).  Without
    # the loaded element's own flexibility in the residual the deflection dipped 0.3 % below
    # its sleeper value within the first element (the ripple was 4.2 %)
    ss = small.state_space_modes()
    load, speed, dt = 100e3, 1.0, 2e-4
    s0 = float(small.position(0.0))
    length = small.spacing
    n_steps = int(round(length / speed / dt))
    exp = np.exp(ss.lam * dt)
    gain = (exp - 1.0) / ss.lam
    z = -ss.shape_at(s0) * load / ss.lam  # static: 0 = lam z + phi F
    u = np.empty(n_steps + 1)
    s_all = s0 + speed * dt * np.arange(n_steps + 1)
    u[0] = np.sum(ss.weight * np.real(ss.shape_at(s0) * z)) + ss.static_residual(s0) * load
    for i in range(n_steps):
        phi_mid = ss.shape_at(0.5 * (s_all[i] + s_all[i + 1]))
        z = exp * z + gain * phi_mid * load
        s = s_all[i + 1]
        u[i + 1] = np.sum(ss.weight * np.real(ss.shape_at(s) * z)) + ss.static_residual(s) * load
    x = (s_all[::25] - s0) / length
    static = load * np.array([small.static_receptance(position=min(v, 1.0)) for v in x])
    np.testing.assert_allclose(u[::25], static, rtol=1e-3)
    ripple = u.max() / u.min() - 1.0
    expected = small.static_receptance(position=0.5) / small.static_receptance() - 1.0
    np.testing.assert_allclose(ripple, expected, rtol=0.02)


def test_the_static_deflection_is_exact_between_the_nodes():
    # F&K's shape functions solve the static equations, so the nodal solution plus the loaded
    # element's clamped flexibility is exact (Tong 1969): mid-element of an 8-element bay is a
    # node of a 16-element bay, where the finite-element solution is exact, so the two agree
    # to roundoff; the interpolated nodal solution alone is 0.85 % too stiff there
    coarse = DiscreteTrack(n_bays=21, elements_per_bay=8, end_bays=4)
    fine = DiscreteTrack(n_bays=21, elements_per_bay=16, end_bays=4)
    for x in (1 / 16, 3 / 16, 7 / 16):
        np.testing.assert_allclose(
            coarse.static_receptance(position=x), fine.static_receptance(position=x), rtol=1e-9
        )
        dofs, n = coarse._load_vector(float(coarse.position(x)))
        k, _ = coarse.stiffness_matrices()
        rhs = np.zeros(k.shape[0])
        rhs[dofs] = n
        nodal = n @ scipy.sparse.linalg.spsolve(k.tocsc(), rhs)[dofs]
        assert nodal < 0.995 * fine.static_receptance(position=x)
    # the moving load's deflection therefore has no dip at the element-passing frequency:
    # the static receptance is smooth through an element (second differences over a bay)
    xs = np.linspace(0.0, 0.5, 41)
    a = np.array([coarse.static_receptance(position=x) for x in xs])
    assert np.all(np.diff(a[1:]) > 0.0)  # rises from the sleeper to mid-span without a dip


def test_the_mirror_split_gives_the_full_problem(small):
    # a periodic track is symmetric about its centre: the dense eigenproblem splits into its
    # symmetric and antisymmetric halves (a quarter of the work).  Same eigenvalues and the
    # same receptance as the unsplit 2n problem, and a random track is not split
    from wheelrail.track.statespace import _commutes

    k, _ = small.stiffness_matrices()
    m, c = small.mass_matrix(), small.damping_matrix()
    full = quadratic_modes(m, c, k, omega_max=2 * np.pi * 8e3, method="dense")
    split = quadratic_modes(
        m, c, k, omega_max=2 * np.pi * 8e3, method="dense", reflection=small._reflection()
    )
    assert full[0].size == split[0].size

    def clear(lam):
        lam = lam[lam.imag > 1e-3 * np.abs(lam)]
        return lam[np.argsort(lam.imag)]

    np.testing.assert_allclose(clear(split[0]), clear(full[0]), rtol=1e-9)  # two eig solves
    s = float(small.position(0.3))
    dofs, n = small._load_vector(s)
    iw = 2j * np.pi * F[:, None]
    sums = [modal_sum(lam, n @ phi[dofs], w, iw) for lam, phi, w in (full, split)]
    np.testing.assert_allclose(sums[1], sums[0], rtol=1e-8)
    perm, sign = small._reflection()
    assert all(_commutes(a, perm, sign) for a in (m, c, k))
    rough = small.replace(pad_cv=0.1, seed=3)
    assert rough._reflection() is None
