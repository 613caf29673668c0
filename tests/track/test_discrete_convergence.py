"""Mesh convergence of the rail on discrete sleepers against an exact solution of the same track.

The reference here does not use the package's finite elements.  Each piece of rail between
two nodes is a Timoshenko beam whose exact dynamic stiffness matrix is built from the general
solution of the Timoshenko equations in the two wave numbers of its dispersion relation (the
spectral element of Doyle, *Wave Propagation in Structures*, 2nd ed., Springer 1997, the
chapter on beams; equivalently the closed-form matrix of Howson & Williams, J. Sound Vib. 26,
1973): with ``w = C exp(k x)``, ``theta = r(k) C exp(k x)``,

    kGA (w'' - theta') + rho A omega^2 w = 0,
    EI theta'' + kGA (w' - theta) + rho I omega^2 theta = 0,

the wave numbers solve ``kGA EI s^2 + omega^2 (kGA rho I + rho A EI) s
+ rho A omega^2 (rho I omega^2 - kGA) = 0`` in ``s = k^2``, ``r(k) = (kGA k^2 + rho A omega^2)
/ (kGA k)``, and the nodal forces are ``(-Q(0), -M(0), Q(l), M(l))`` with ``Q = kGA (w' -
theta)``, ``M = EI theta'``: ``D = P U^-1`` from the end displacements ``U`` and forces ``P``
of the four waves.  Hysteretic loss ``eta`` makes ``EI`` and ``kGA`` both complex by
``(1 + i eta)`` (the FE scales each element's whole stiffness by it), which leaves the solution
exact.  Each support is the exact frequency-dependent spring of the pad in series with the
sleeper mass on the ballast.  The track is the package's: ``n_bays`` bays, half a bay of free
rail beyond each end sleeper, and the graded end-zone loss evaluated, like the package's, at
the centre of each piece (pieces of ``L / END_PIECES`` in the end zones; the effect of that
sampling on the central bay is checked to be negligible below).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from wheelrail.track.discrete import DEFAULT_ELEMENTS_PER_BAY, DiscreteTrack

#: 150 log-spaced frequencies over the band the requirement covers.
F = np.geomspace(100.0, 5000.0, 150)

#: Pieces per bay in the graded end zones of the reference (the loss varies there).
END_PIECES = 16


def _piece_stiffness(
    length: np.ndarray, omega: float, g: np.ndarray, EI: float, kGA: float, rhoA: float, rhoI: float
) -> np.ndarray:
    """Exact dynamic stiffness of Timoshenko beam pieces of lengths ``length`` whose ``EI`` and
    ``kGA`` are both times ``g = 1 + i eta`` (one per piece): shape ``(n, 4, 4)``, DOFs
    ``(w1, theta1, w2, theta2)`` (module docstring)."""
    length = np.asarray(length, dtype=float)
    ei, kga = EI * g, kGA * g
    # kGA EI s^2 + b s + c = 0 in s = k^2, both roots without cancellation
    a = kga * ei
    b = omega**2 * (kga * rhoI + rhoA * ei) + 0j
    c = rhoA * omega**2 * (rhoI * omega**2 - kga)
    sq = np.sqrt(b * b - 4.0 * a * c)
    sq = np.where(np.abs(b + sq) >= np.abs(b - sq), sq, -sq)
    q = -0.5 * (b + sq)
    k = np.sqrt(np.stack([q / a, c / q], axis=-1))  # (n, 2)
    k = np.where(k.real < 0, -k, k)  # Re k >= 0: exp(-k x) decays away from x = 0
    # four waves exp(kap (x - x0)): exp(-k x) from the left end, exp(k (x - l)) from the right
    kap = np.concatenate([-k, k], axis=-1)  # (n, 4)
    x0 = np.concatenate([np.zeros((length.size, 2)), np.repeat(length[:, None], 2, 1)], -1)
    r = (kga[:, None] * kap**2 + rhoA * omega**2) / (kga[:, None] * kap)  # theta / w per wave
    rows_u, rows_p = [], []
    for x in (np.zeros(length.size), length):
        e = np.exp(kap * (x[:, None] - x0))
        rows_u += [e, r * e]
        # shear force Q = kGA (w' - theta) and moment M = EI theta'
        rows_p += [kga[:, None] * (kap - r) * e, ei[:, None] * r * kap * e]
    u = np.stack(rows_u, axis=1)  # (n, 4 end displacements, 4 waves)
    p = np.stack(rows_p, axis=1) * np.array([-1.0, -1.0, 1.0, 1.0])[None, :, None]
    # D = P U^-1, i.e. D^T = solve(U^T, P^T)
    return np.swapaxes(np.linalg.solve(np.swapaxes(u, 1, 2), np.swapaxes(p, 1, 2)), 1, 2)


def exact_receptance(
    track: DiscreteTrack, f: np.ndarray, position: float, end_pieces: int = END_PIECES
) -> np.ndarray:
    """Point receptance of ``track`` (periodic, no random variation) at ``position`` of its
    central bay from exact Timoshenko pieces between the sleepers (module docstring)."""
    p, L, n_bays = track.params, track.spacing, track.n_bays
    EI, kGA, rhoA, rhoI = p.E * p.I, p.kappa * p.G * p.A, p.rho * p.A, p.rho * p.I
    total = (n_bays + 1) * L
    zone = track.end_bays * L + 0.5 * L
    # nodes: the rail ends, the sleepers, the load point, and L / end_pieces in the end zones
    sleepers = 0.5 * L + L * np.arange(n_bays + 1)
    load = sleepers[n_bays // 2] + position * L
    fine = np.linspace(0.0, zone, int(round(zone / L * end_pieces)) + 1)
    nodes = np.unique(
        np.round(np.concatenate([sleepers, [load, 0.0, total], fine, total - fine]), 12)
    )
    le = np.diff(nodes)
    centre = 0.5 * (nodes[:-1] + nodes[1:])
    # the package's graded end-zone loss: a quadratic ramp, sampled at each piece's centre
    depth = np.maximum(zone - np.minimum(centre, total - centre), 0.0) / zone
    eta = p.eta_r + (track.end_loss_factor * depth**2 if track.end_bays > 0 else 0.0)
    i_sl = np.searchsorted(nodes, np.round(sleepers, 12))
    i_ld = int(np.searchsorted(nodes, round(load, 12)))
    n = 2 * nodes.size
    kp = track.pad_stiffness[0] * (1 + 1j * p.eta_p)
    kb = track.ballast_stiffness[0] * (1 + 1j * p.eta_b)
    ms = track.sleeper_mass[0]
    # banded storage of the block-tridiagonal matrix (3 sub- and super-diagonals)
    a_, b_ = np.meshgrid(np.arange(4), np.arange(4), indexing="ij")
    band_row = (3 + a_ - b_).ravel()
    dof = 2 * np.arange(le.size)[:, None] + np.arange(4)[None, :]
    band_col = dof[:, b_.ravel()]  # (pieces, 16)
    rhs = np.zeros(n, dtype=complex)
    rhs[2 * i_ld] = 1.0
    out = np.empty(f.size, dtype=complex)
    for j, fj in enumerate(np.asarray(f, dtype=float)):
        om = 2 * np.pi * fj
        d = _piece_stiffness(le, om, 1 + 1j * eta, EI, kGA, rhoA, rhoI).reshape(le.size, 16)
        ab = np.zeros((7, n), dtype=complex)
        np.add.at(ab, (np.broadcast_to(band_row, d.shape), band_col), d)
        # pad in series with the sleeper mass on the ballast, at the rail's sleeper nodes
        ab[3, 2 * i_sl] += kp * (kb - ms * om**2) / (kp + kb - ms * om**2)
        out[j] = scipy.linalg.solve_banded((3, 3), ab, rhs)[2 * i_ld]
    return out


def db(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return 20 * np.log10(np.abs(a) / np.abs(b))


def db_error(a: np.ndarray, ref: np.ndarray) -> tuple[float, float]:
    """Max and rms of the dB difference over the frequencies."""
    e = db(a, ref)
    return float(np.max(np.abs(e))), float(np.sqrt(np.mean(e * e)))


@pytest.fixture(scope="module")
def default_track_receptances() -> dict[tuple[str, float], np.ndarray]:
    """Receptance of the default track above a sleeper and at mid-span: exact, default mesh,
    the default mesh refined twice over."""
    out = {}
    for x in (0.0, 0.5):
        out["exact", x] = exact_receptance(DiscreteTrack(), F, x)
        out["default", x] = DiscreteTrack().vertical_receptance(F, position=x)
        fine = DiscreteTrack(elements_per_bay=2 * DEFAULT_ELEMENTS_PER_BAY)
        out["refined", x] = fine.vertical_receptance(F, position=x)
    return out


def test_piece_stiffness_is_the_element_stiffness_at_low_frequency():
    # The FE element's stiffness is exact statically (Friedman & Kosmatka 1993), so the exact
    # dynamic stiffness tends to it as omega -> 0 (here 1 rad/s): a check of the wave
    # numbers, the rotation ratio r(k) and the sign conventions of Q and M.
    from wheelrail.track._timoshenko import element_stiffness
    from wheelrail.track.receptance import TrackParameters

    p = TrackParameters()
    EI, kGA = p.E * p.I, p.kappa * p.G * p.A
    for length in (0.0375, 0.3, 0.6):
        d = _piece_stiffness(
            np.array([length]), 1.0, np.array([1.0 + 0j]), EI, kGA, p.rho * p.A, p.rho * p.I
        )[0]
        k = element_stiffness(length, EI, kGA)
        # (the inertia at 1 rad/s is < 1e-7 of the stiffness, rounding ~1e-9)
        assert np.max(np.abs(d - k)) < 1e-6 * np.max(np.abs(k))


def test_reference_end_zone_sampling_is_negligible():
    # The graded end-zone loss is sampled at piece centres (as the FE samples it at element
    # centres); 4x finer sampling moves the central-bay receptance by ~1e-5 dB (measured):
    # what reaches the central bay through ten graded bays is not sensitive to it.
    t = DiscreteTrack(n_bays=41)
    a = exact_receptance(t, F[::3], 0.5)
    b = exact_receptance(t, F[::3], 0.5, end_pieces=4 * END_PIECES)
    assert db_error(a, b)[0] < 1e-3


def test_reference_is_the_limit_of_the_finite_elements():
    # The package's FE at a very fine mesh agrees with the exact solution: 0.15 dB max and
    # 0.014 dB rms with 96 elements per bay (measured; the max at the sharp third
    # pinned-pinned feature near 4.6 kHz, whose frequency error is second order in the
    # element length), and the error falls by (96/48)^2 = 4 from 48 to 96 elements (measured
    # 4.07): the element converges at second order, to this reference.  A 41-bay track (the
    # reference models any track) keeps the fine solves cheap.
    errs = {}
    for x in (0.0, 0.5):
        t = DiscreteTrack(n_bays=41)
        ref = exact_receptance(t, F, x)
        for n_e in (48, 96):
            a = t.replace(elements_per_bay=n_e).vertical_receptance(F, position=x)
            errs[n_e, x] = db_error(a, ref)
        mx, rms = errs[96, x]
        assert mx < 0.2 and rms < 0.02, (x, errs[96, x])
        ratio = errs[48, x][0] / errs[96, x][0]
        assert 3.0 < ratio < 5.0, (x, ratio)


@pytest.mark.parametrize("x", [0.0, 0.5])
def test_default_mesh_is_converged_to_5_khz(default_track_receptances, x):
    r = default_track_receptances
    # Refining the default mesh twice over moves the receptance by < 1 dB anywhere in
    # 100 Hz - 5 kHz (the requirement; the largest change is at the sharp third pinned-pinned
    # feature near 4.6 kHz, whose frequency the element converges to at second order) ...
    mx, rms = db_error(r["default", x], r["refined", x])
    assert mx < 1.0, (x, mx, rms)
    # (measured 0.32 dB) ... and the default mesh is within 1 dB of the exact solution of the
    # same track (measured 0.42 dB max, 0.039 dB rms: the error is only at the sharp peaks).
    mx, rms = db_error(r["default", x], r["exact", x])
    assert mx < 1.0, (x, mx, rms)
    assert rms < 0.1, (x, mx, rms)


@pytest.mark.parametrize("x", [0.0, 0.5])
def test_moving_wheel_track_is_converged_to_2_7_khz(x):
    # for_moving_wheel keeps 12 elements per bay for its cost (docs/discrete.md, "Mesh
    # convergence"): within 1 dB of the exact solution of its own 41-bay track below 2.7 kHz
    # (measured 0.38 dB; the second pinned-pinned feature at 2.8 kHz is the first beyond),
    # not to 5 kHz (3.5-3.9 dB at the third, 4.6 kHz).
    t = DiscreteTrack.for_moving_wheel()
    f = F[F < 2700.0]
    mx, rms = db_error(t.vertical_receptance(f, position=x), exact_receptance(t, f, x))
    assert mx < 1.0, (x, mx, rms)
