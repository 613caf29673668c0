"""The rational fits behind :func:`wheelrail.track.fitting.fit_receptance` (Wu & Thompson 2002,
section 3, eq. 1): the linearised least-squares problem, the Sanathanan-Koerner iteration and
damped Gauss-Newton of invfreqs, relaxed vector fitting, and the pole stabilisation they share."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _validation as validation
from .model import FREQUENCY_SCALE, TransferFunction


@dataclass
class Problem:
    """The fit in scaled variables: s_hat = s / omega_0, H_hat = H / h0, weights normalised."""

    s: np.ndarray  # j omega / omega_0
    H: np.ndarray  # H / h0
    w: np.ndarray  # weights on H_hat, max 1
    h0: float
    m: int
    n: int
    omega_min: float  # smallest scaled angular frequency
    dc: float | None = None  # H_hat(0) = b_hat[-1] / a_hat[-1] when the static point is fixed

    @classmethod
    def build(cls, f, H, m, n, w, dc_gain=None) -> Problem:
        keep = w > 0.0
        h0 = float(np.median(np.abs(H[keep])))
        s = 2j * np.pi * f[keep] / FREQUENCY_SCALE
        ww = w[keep] * h0
        return cls(
            s=s,
            H=H[keep] / h0,
            w=ww / ww.max(),
            h0=h0,
            m=m,
            n=n,
            omega_min=float(np.abs(s[0])),
            dc=None if dc_gain is None else float(dc_gain) / h0,
        )

    def powers(self, k: int) -> np.ndarray:
        """Columns s^k, s^(k-1), ..., 1 (N x (k+1))."""
        return self.s[:, None] ** np.arange(k, -1, -1)

    def to_transfer_function(self, b_hat, a_hat, name="", fit=None) -> TransferFunction:
        """b_k = h0 omega_0^k b_hat_k (padded index k = 1..n), a_k = omega_0^k a_hat_k."""
        n = self.n
        bp = np.concatenate((np.zeros(n - b_hat.size), b_hat))
        b = self.h0 * bp * FREQUENCY_SCALE ** np.arange(1, n + 1)
        a = a_hat * FREQUENCY_SCALE ** np.arange(n + 1)
        return TransferFunction(b[n - self.m - 1 :], a, name=name, fit=fit)


# A fitted pole p counts as stable when Re(p) < -_MARGIN * max(|p|, omega_min) (omega_min the lowest
# fitted angular frequency).  Reflection leaves a pole on the imaginary axis where it is, so a pole
# of the data that is undamped to within this margin (a loss factor below ~2e-6, or a rigid-body
# pole at s = 0) cannot be made stable and is refused.
_MARGIN = 1e-6

# Iteration limits and tolerances (scaled variables).
_SK_ITERATIONS = 20

_GN_ITERATIONS = 50

_VF_ITERATIONS = 30

_SK_POLE_RTOL = 1e-9

_VF_POLE_RTOL = 1e-9

_COST_RTOL = 1e-10

_TINY = 1e-300

_FAR = 10.0  # vector fitting: poles beyond 10 omega_max are spare (see _tame_spare_poles)

_GN_FLOOR = 0.1  # Gauss-Newton keeps Re(p) <= -0.1 omega_min (see _gauss_newton)


def _lstsq(M: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Least squares with every column scaled to unit 2-norm (the conditioning of eq. 1 fits)."""
    norms = np.linalg.norm(M, axis=0)
    norms[norms == 0.0] = 1.0
    x = np.linalg.lstsq(M / norms, rhs, rcond=None)[0]
    return x / norms


def _ri(z: np.ndarray) -> np.ndarray:
    """Stack real and imaginary parts of complex rows (a complex equation is two real ones)."""
    return np.concatenate((z.real, z.imag))


def is_stable(p: np.ndarray, omega_min: float) -> bool:
    return bool(np.all(p.real < -_MARGIN * np.maximum(np.abs(p), omega_min)))


def _reflect(p: np.ndarray) -> np.ndarray:
    """Mirror right-half-plane poles into the left half-plane (p -> -conj(p))."""
    return np.where(p.real > 0.0, -p.real + 1j * p.imag, p)


def _stabilise(a_hat: np.ndarray) -> tuple[np.ndarray, bool]:
    """Monic A with its right-half-plane roots reflected; whether anything changed."""
    p = np.roots(a_hat)
    if np.all(p.real <= 0.0):
        return a_hat, False
    return np.real(np.poly(_reflect(p))), True


def refuse(p: np.ndarray, pr: Problem, name: str, method: str):
    """Raise InputError naming the least stable (scaled) pole."""
    q = p[np.argmax(p.real / np.maximum(np.abs(p), pr.omega_min))] * FREQUENCY_SCALE
    raise validation.error(
        f"{name or 'fit_receptance'}",
        f"the {method} fit at orders ({pr.m}, {pr.n}) has a pole at "
        f"{q.real:.6g}{q.imag:+.6g}j rad/s ({abs(q) / (2 * np.pi):.4g} Hz) that cannot be moved "
        "into the left half-plane (reflection leaves a pole on the imaginary axis where it is); "
        "the data look undamped or unstable there: add damping, change the band or the orders",
    )


def _numerator_fixed_a(pr: Problem, a_hat: np.ndarray) -> np.ndarray:
    """The weighted least-squares numerator for a fixed denominator (linear in b_hat); with the
    static point fixed, b_hat[-1] = dc a_hat[-1] and the other m coefficients are fitted."""
    A = np.polyval(a_hat, pr.s)
    M = (pr.w / A)[:, None] * pr.powers(pr.m)
    if pr.dc is None:
        return _lstsq(_ri(M), _ri(pr.w * pr.H))
    b0 = pr.dc * a_hat[-1]
    if pr.m == 0:
        return np.array([b0])
    rest = _lstsq(_ri(M[:, :-1]), _ri(pr.w * pr.H - M[:, -1] * b0))
    return np.concatenate((rest, [b0]))


def _cost(pr: Problem, b_hat, a_hat) -> float:
    r = pr.w * (np.polyval(b_hat, pr.s) / np.polyval(a_hat, pr.s) - pr.H)
    return float(np.vdot(r, r).real)


def _sk_step(pr: Problem, a_prev: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One linearised step: min || w/|A_prev| (B - H A) || with A monic (Levi when A_prev = 1)."""
    m, n = pr.m, pr.n
    # floor |A_prev| so that a root on a sample point cannot produce an infinite row weight
    g = pr.w / np.maximum(np.abs(np.polyval(a_prev, pr.s)), _TINY)
    Sb = pr.powers(m)
    Sa = pr.powers(n)
    if pr.dc is not None:
        # B(0) = dc A(0): the constant numerator term is dc a_n, so a_n's column gains dc
        Sa = Sa.astype(complex)
        Sa[:, -1] = 1.0 - pr.dc / pr.H
        Sb = Sb[:, :-1]
    M = np.hstack((Sb, -pr.H[:, None] * Sa[:, 1:])) * g[:, None]
    rhs = g * pr.H * Sa[:, 0]
    x = _lstsq(_ri(M), _ri(rhs))
    k = Sb.shape[1]
    a_hat = np.concatenate(([1.0], x[k:]))
    b_hat = x[:k] if pr.dc is None else np.concatenate((x[:k], [pr.dc * a_hat[-1]]))
    return b_hat, a_hat


def invfreqs(pr: Problem, max_iterations: int | None) -> tuple[np.ndarray, np.ndarray, int]:
    iterations = 0
    b_hat, a_hat = _sk_step(pr, np.ones(1))  # Levi
    a_hat, changed = _stabilise(a_hat)
    if changed:
        b_hat = _numerator_fixed_a(pr, a_hat)
    p_prev = np.sort_complex(np.roots(a_hat))
    best = (_cost(pr, b_hat, a_hat), b_hat, a_hat)
    for _ in range(_SK_ITERATIONS):
        b_new, a_new = _sk_step(pr, a_hat)
        if not (np.all(np.isfinite(b_new)) and np.all(np.isfinite(a_new))):
            break
        a_new, changed = _stabilise(a_new)
        if changed:
            b_new = _numerator_fixed_a(pr, a_new)
        iterations += 1
        p = np.sort_complex(np.roots(a_new))
        b_hat, a_hat = b_new, a_new
        cost = _cost(pr, b_hat, a_hat)
        if cost < best[0]:
            best = (cost, b_hat, a_hat)
        if np.max(np.abs(p - p_prev) / np.maximum(np.abs(p), pr.omega_min)) < _SK_POLE_RTOL:
            break  # SK is only the start of the Gauss-Newton descent: no need to go further
        p_prev = p
    # SK minimises an equation error and need not settle; start from its best iterate by output
    # error, and polish with Levenberg-Marquardt on r = w (B/A - H), rejecting steps that leave
    # the left half-plane.
    _, b_hat, a_hat = best
    b_hat, a_hat, k = _gauss_newton(pr, b_hat, a_hat, max_iterations)
    return b_hat, a_hat, iterations + k


def _gauss_newton(pr: Problem, b_hat, a_hat, max_iterations):
    m, n = pr.m, pr.n
    limit = _GN_ITERATIONS if max_iterations is None else max_iterations
    Sb = pr.powers(m)
    Sa = pr.powers(n)[:, 1:]
    cost = _cost(pr, b_hat, a_hat)
    p = np.roots(a_hat)
    if not is_stable(p, pr.omega_min):
        return b_hat, a_hat, 0
    # Where the data favour a right-half-plane pole, the output-error descent drives a reflected
    # pole towards the imaginary axis (typically a real pole to s ~ 0: an integrator with a
    # time constant of hours).  Keep every pole's real part below -_GN_FLOOR omega_min, or below
    # the SK start's if that is closer to the axis already (a genuinely light mode).
    bound = max(float(np.max(p.real)), -_GN_FLOOR * pr.omega_min)
    lam = 1e-3
    k = 0
    while k < limit:
        k += 1
        A = np.polyval(a_hat, pr.s)
        B = np.polyval(b_hat, pr.s)
        r = pr.w * (B / A - pr.H)
        J = np.hstack(((pr.w / A)[:, None] * Sb, (-pr.w * B / A**2)[:, None] * Sa))
        if pr.dc is not None:
            # b_hat[-1] = dc a_hat[-1]: its column folds into a_n's and is then fixed
            J[:, -1] += pr.dc * J[:, m]
            J[:, m] = 0.0
        Jr = _ri(J)
        norms = np.linalg.norm(Jr, axis=0)
        norms[norms == 0.0] = 1.0
        Js = Jr / norms
        # One SVD per step; each damping trial is then min |Js dx + r|^2 + lam |dx|^2 for free.
        U, sig, Vt = np.linalg.svd(Js, full_matrices=False)
        g = U.T @ -_ri(r)
        improved = False
        for _ in range(12):
            dx = (Vt.T @ (sig * g / (sig**2 + lam))) / norms
            b_try = b_hat + dx[: m + 1]
            a_try = np.concatenate(([1.0], a_hat[1:] + dx[m + 1 :]))
            if pr.dc is not None:
                b_try[-1] = pr.dc * a_try[-1]
            c_try = _cost(pr, b_try, a_try)
            p_try = np.roots(a_try)
            if c_try < cost and np.max(p_try.real) <= bound and is_stable(p_try, pr.omega_min):
                improved = True
                break
            lam *= 4.0
        if not improved:
            break
        rel = (cost - c_try) / max(cost, np.finfo(float).tiny)
        b_hat, a_hat, cost = b_try, a_try, c_try
        lam = max(lam / 3.0, 1e-12)
        if rel < _COST_RTOL or cost == 0.0:
            break
    return b_hat, a_hat, k


def _split_poles(p: np.ndarray, omega_min: float) -> tuple[np.ndarray, np.ndarray]:
    """Real poles and the upper members of complex-conjugate pairs of a real polynomial's roots."""
    tol = 1e-10 * np.maximum(np.abs(p), omega_min)
    real = np.sort(p[np.abs(p.imag) <= tol].real)
    upper = p[p.imag > tol]
    return real, upper[np.argsort(upper.imag)]


def _vf_basis(s, real, upper):
    """Real-form partial-fraction basis: 1/(s-a) for a real pole; for a pair a, conj(a):
    1/(s-a) + 1/(s-conj a) and j/(s-a) - j/(s-conj a)."""
    cols = [1.0 / (s - q) for q in real]
    for q in upper:
        u, v = 1.0 / (s - q), 1.0 / (s - np.conj(q))
        cols += [u + v, 1j * (u - v)]
    return np.stack(cols, axis=1) if cols else np.zeros((s.size, 0), complex)


def _vf_relocate(pr: Problem, real, upper):
    """One relaxed pole relocation (Gustavsen 2006): zeros of sigma(s) become the new poles.

    Unknowns: the residues c of (sigma H)(s), and c~, d~ of sigma(s) = sum c~_i phi_i(s) + d~,
    from w (sigma H - sigma H_data) = 0 plus the relaxation Re sum_k sigma(s_k) = N.  The c are
    eliminated by QR first (as in vectfit3): near-coincident poles make their partial-fraction
    columns nearly collinear (cond ~ 1e14 here), and eliminating them exactly keeps that
    ill-conditioning out of the sigma problem, which alone decides the new poles.
    """
    s, H, w = pr.s, pr.H, pr.w
    N, n = s.size, real.size + 2 * upper.size
    Phi = _vf_basis(s, real, upper)
    full = _ri(np.hstack((w[:, None] * Phi, -(w * H)[:, None] * Phi, -(w * H)[:, None])))
    norms = np.linalg.norm(full, axis=0)
    norms[norms == 0.0] = 1.0
    R = np.asarray(np.linalg.qr(full / norms, mode="r"))
    R22 = R[n : 2 * n + 1, n:]  # the sigma block after eliminating c (rhs 0)
    scale = np.linalg.norm(w * H) / N  # relaxation row weighted like the data rows
    relax = scale * np.concatenate((np.sum(Phi, axis=0).real, [N])) / norms[n:]
    rhs = np.zeros(R22.shape[0] + 1)
    rhs[-1] = scale * N
    x = _lstsq(np.vstack((R22, relax)), rhs) / norms[n:]
    c_t, d_t = x[:n], x[n]
    if abs(d_t) < 1e-8:  # the relaxed problem gave a near-zero d~: fix it, as Gustavsen advises
        d_t = 1e-8 * (1.0 if d_t >= 0 else -1.0)
        c_t = _lstsq(R22[:, :n], -R22[:, n] * (d_t * norms[2 * n])) / norms[n : 2 * n]
    # zeros of sigma = eig(Lambda - b c~^T / d~), real form
    Lam = np.zeros((n, n))
    bvec = np.zeros(n)
    i = 0
    for q in real:
        Lam[i, i], bvec[i] = q, 1.0
        i += 1
    for q in upper:
        Lam[i : i + 2, i : i + 2] = [[q.real, q.imag], [-q.imag, q.real]]
        bvec[i] = 2.0
        i += 2
    z = np.linalg.eigvals(Lam - np.outer(bvec, c_t) / d_t)
    return _split_poles(_reflect(z), pr.omega_min)


def _initial_poles(pr: Problem):
    """Lightly damped pairs log-spaced over the band (and one real pole if n is odd)."""
    wmin, wmax = pr.omega_min, float(np.abs(pr.s[-1]))
    k = pr.n // 2
    if k == 1:
        beta = np.array([np.sqrt(wmin * wmax)])
    else:
        beta = np.geomspace(wmin, wmax, k)
    upper = -beta / 100.0 + 1j * beta
    real = np.array([-np.sqrt(wmin * wmax)]) if pr.n % 2 else np.zeros(0)
    return real, upper


def vector_fitting(pr: Problem, max_iterations):
    limit = _VF_ITERATIONS if max_iterations is None else max_iterations
    real, upper = _initial_poles(pr)
    k = 0
    while k < limit:
        k += 1
        real_new, upper_new = _vf_relocate(pr, real, upper)
        if real_new.size + 2 * upper_new.size != pr.n:  # numerical pair split; keep previous
            break
        old = np.concatenate((real, upper))
        new = np.concatenate((real_new, upper_new))
        real, upper = real_new, upper_new
        if old.size == new.size and np.all(
            np.abs(new - old) <= _VF_POLE_RTOL * np.maximum(np.abs(new), pr.omega_min)
        ):
            break
    p = np.concatenate((real, upper, np.conj(upper)))
    a_hat = np.real(np.poly(p))
    b_hat = _numerator_fixed_a(pr, a_hat)
    b_hat, a_hat = _tame_spare_poles(pr, p, b_hat, a_hat)
    return b_hat, a_hat, k


def _tame_spare_poles(pr: Problem, p, b_hat, a_hat):
    """Move poles far above the band to the band edge if the fit does not get worse.

    When the order exceeds what the data support, VF's spare poles are undetermined and can land
    at 1e11 Hz and beyond, where they do nothing in band but make the time-domain model
    impossibly stiff.  Replace every pole with |p| > _FAR omega_max by distinct real poles at
    -omega_max (1, 1.25, ...), refit the numerator, and keep the result unless the weighted cost
    rises by more than 0.1 % (or above rounding level, 1e-24 of the data's norm squared).
    """
    wmax = float(np.abs(pr.s[-1]))
    far = np.abs(p) > _FAR * wmax
    if not np.any(far):
        return b_hat, a_hat
    moved = np.concatenate((p[~far], -wmax * (1.0 + 0.25 * np.arange(np.count_nonzero(far)))))
    a_try = np.real(np.poly(moved))
    b_try = _numerator_fixed_a(pr, a_try)
    data = np.vdot(pr.w * pr.H, pr.w * pr.H).real
    if _cost(pr, b_try, a_try) <= 1.001 * _cost(pr, b_hat, a_hat) + 1e-24 * data:
        return b_try, a_try
    return b_hat, a_hat
