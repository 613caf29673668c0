"""The multi-sine measurement shared by the tests that check the time-domain kernel against the
linear frequency-domain model (docs/linear.md, "Checking the kernel").

Design: lines on odd multiples of 1/window, so every line has a whole number of periods in the
analysed window and falls on its own DFT bin with no second-order product on a line; a
raised-cosine switch-on; the first ``settle`` seconds discarded; a periodic Hann window (exactly
three non-zero DFT coefficients for a whole-period line, sidelobes falling as 1/k^3 for the rest).
The kernel is run with +r and -r and the half-difference analysed, which cancels every even-order
product of the contact.  Each test states its own error budget.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

#: 16 lines from 100 Hz to 3.98 kHz, odd multiples of 20 Hz (1 / the 50 ms window).
LINES = 20.0 * np.array([5, 7, 9, 11, 15, 21, 27, 35, 45, 59, 71, 85, 105, 125, 155, 199])


@dataclass(frozen=True)
class MultiSine:
    """A multi-sine roughness and the Hann-windowed DFT that measures transfer functions."""

    amplitude: float  # m per line
    lines: np.ndarray = field(default_factory=LINES.copy)  # Hz
    ramp: float = 0.030  # s, raised-cosine switch-on
    settle: float = 0.060  # s discarded (includes the ramp)
    window: float = 0.050  # s analysed
    dt: float = 2e-6  # s
    seed: int = 20020801  # the line phases (fixed, so the tests are repeatable)

    def roughness(self) -> np.ndarray:
        """r[i] at t = i dt."""
        phases = np.random.default_rng(self.seed).uniform(-np.pi, np.pi, self.lines.size)
        n = int(round((self.settle + self.window) / self.dt)) + 1
        t = np.arange(n) * self.dt
        r = np.zeros(n)
        for f, p in zip(self.lines, phases):
            r += self.amplitude * np.cos(2 * np.pi * f * t + p)
        ramp = t < self.ramp
        r[ramp] *= 0.5 - 0.5 * np.cos(np.pi * t[ramp] / self.ramp)
        return r

    def measure(self, outputs: dict, r: np.ndarray) -> dict:
        """Transfer functions at the lines from series sampled with r: Hann-windowed DFT ratio."""
        n_win = int(round(self.window / self.dt))
        sl = slice(r.size - n_win, r.size)
        hann = np.hanning(n_win + 1)[:-1]  # periodic Hann
        bins = np.rint(self.lines * self.window).astype(int)
        ref = np.fft.rfft(hann * r[sl])[bins]
        return {name: np.fft.rfft(hann * y[sl])[bins] / ref for name, y in outputs.items()}


def errors(measured: dict, reference, names) -> dict:
    """Worst |level difference| (dB) and |phase difference| (deg) of each response in ``names``
    against the attributes of ``reference`` (a linear model's transfer functions)."""
    out = {}
    for name in names:
        ratio = measured[name] / getattr(reference, name)
        out[name] = (
            float(np.max(np.abs(20 * np.log10(np.abs(ratio))))),
            float(np.max(np.abs(np.angle(ratio, deg=True)))),
        )
    return out


def report(errs: dict) -> str:
    return "; ".join(f"{k}: {db:.4f} dB, {deg:.4f} deg" for k, (db, deg) in errs.items())


def simulate_exact(sys, r: np.ndarray, dt: float) -> dict:
    """A linear state-space model (``wheelrail.analysis.linear.state_space``) driven by r,
    discretised
    exactly for a roughness linear between samples (first-order hold, by one matrix exponential
    of the augmented system)."""
    a, b = np.asarray(sys.a), np.asarray(sys.b)
    n = b.size
    aug = np.zeros((n + 2, n + 2))
    aug[:n, :n] = a * dt
    aug[:n, n] = b * dt
    aug[n, n + 1] = 1.0
    e = scipy.linalg.expm(aug)
    phi, g0, g1 = e[:n, :n], e[:n, n] - e[:n, n + 1], e[:n, n + 1]
    z = np.zeros((r.size, n))
    for i in range(r.size - 1):
        z[i + 1] = phi @ z[i] + g0 * r[i] + g1 * r[i + 1]
    y = z @ sys.c.T + r[:, None] * sys.d
    return dict(zip(sys.outputs, y.T))
