"""Issue 6 acceptance: the time-domain kernel against the linear frequency-domain model.

A small multi-sine roughness (0.1 um per line, 16 lines from 100 Hz to 3.98 kHz) is run through
``wheelrail.simulate()``; the transfer function measured at each line must agree with
``wheelrail.analysis.linear`` within 0.05 dB and 0.5 degrees, for offsets of 10 and 30 mm.

Measurement design (docs/linear.md, "Checking the kernel"):

* Lines are odd multiples of 20 Hz and the analysed window is 50 ms, so every line has a whole
  number of periods in it and falls on a DFT bin; the bins next to a line hold no line.
* The run is repeated with -r and the half-difference is analysed: every even-order product of
  the non-linear contact (intermodulation, the creep-driven lateral drift of the wheel, the
  static deflection) cancels, leaving the linear response plus third-order terms, ~(r/e_0)^2 ~
  1e-4 relative (e_0 = 104 um is the static Hertz compression).
* The roughness is switched on with a 30 ms raised-cosine ramp and the first 60 ms are discarded.
  The slowest coupled poles are not the track's (188 rad/s decay) but the wheel on the track's
  lateral stiffness (22 Hz, 32 rad/s) and vertical stiffness (53 Hz, 80 rad/s); a Hann window
  over the analysed 50 ms keeps what is left of them out of the line bins (Hann leaks only into
  the adjacent bins for a whole-period line, and its sidelobes fall as 1/k^3 for the rest).
* Error budget, each checked below without the kernel: RK4 with the linearly interpolated
  half-step roughness (what the kernel does) has a discrete-time transfer function within
  0.002 dB and 0.012 deg of the continuous one at dt = 2 us (the interpolation, ~(omega dt)^2/12,
  dominates; the RK4 truncation is O((omega dt)^4)); the transient and window residue of the
  design above, measured on an exactly discretised linear simulation, is below 0.002 dB and
  0.02 deg.  The tolerance of the issue is therefore ~20x the expected discrepancy: a failure
  means the two models differ, not that the measurement is noisy.
"""

from __future__ import annotations

import numpy as np
import pytest

import wheelrail
from wheelrail.analysis.linear import RESPONSES, state_space, transfer_functions

import multisine as ms

DESIGN = ms.MultiSine(amplitude=1e-7)  # 0.1 um per line; 30 ms ramp, 60 ms settle, 50 ms window
DT, LINES, WINDOW = DESIGN.dt, DESIGN.lines, DESIGN.window
DB_TOL = 0.05
DEG_TOL = 0.5
OFFSETS = (0.010, 0.030)


def multisine():
    """The time axis and the roughness r[i] at t = i dt."""
    r = DESIGN.roughness()
    return np.arange(r.size) * DT, r


def measure(outputs, r):
    return DESIGN.measure(outputs, r)


def errors(measured, offset, track=None):
    """Worst |level difference| (dB) and |phase difference| (deg) per response."""
    return ms.errors(measured, transfer_functions(LINES, offset=offset, track=track), RESPONSES)


report = ms.report


def rk4_frequency_response(sys, f, dt):
    """Discrete-time transfer function of one RK4 step on dz/dt = A z + B r, with the half-step
    roughness interpolated linearly, (r_i + r_(i+1))/2, and outputs C z_i + D r_i."""
    a, b = np.asarray(sys.a), np.asarray(sys.b)
    n = b.size
    eye = np.eye(n)
    zero = np.zeros(n)
    # each stage k = Kz z + K0 r_i + Kh r_(i+1/2) + K1 r_(i+1)
    k1 = (a, b, zero, zero)

    def stage(prev, frac, at_half):
        kz = a @ (eye + frac * dt * prev[0])
        k0, kh, k1_ = (a @ (frac * dt * p) for p in prev[1:])
        if at_half:
            kh = kh + b
        else:
            k1_ = k1_ + b
        return kz, k0, kh, k1_

    k2 = stage(k1, 0.5, True)
    k3 = stage(k2, 0.5, True)
    k4 = stage(k3, 1.0, False)
    p, q0, qh, q1 = (dt / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]) for j in range(4))
    p = p + eye
    out = []
    for fk in np.atleast_1d(f):
        z = np.exp(2j * np.pi * fk * dt)
        x = np.linalg.solve(z * eye - p, q0 + qh * (1 + z) / 2 + q1 * z)
        out.append(sys.c @ x + sys.d)
    return np.array(out).T


@pytest.mark.parametrize("offset", OFFSETS)
def test_rk4_discretisation_error_is_well_inside_tolerance(offset):
    # What the kernel can at best achieve at DT: the exact discrete-time response of its scheme
    # applied to the linearised model (RK4 commutes with a change of state variables, so the
    # kernel's modal realisation gives the same discrete response as this one).
    sys = state_space(offset=offset)
    h = rk4_frequency_response(sys, LINES, DT)
    errs = errors(dict(zip(sys.outputs, h)), offset)
    for name, (db, deg) in errs.items():
        assert db < DB_TOL / 10 and deg < DEG_TOL / 10, f"{name}: {report(errs)}"


def simulate_linear(offset, r, dt=DT):
    """The linearised model run in the time domain: the exact discretisation for a roughness
    linear between samples (first-order hold), so its only errors are the design's own."""
    return ms.simulate_exact(state_space(offset=offset), r, dt)


@pytest.mark.parametrize("offset", OFFSETS)
def test_measurement_design_recovers_linear_model(offset):
    # Start-up transient, window leakage and the DFT estimator, checked on a linear simulation:
    # the residue must be a small fraction of the tolerance (it includes the first-order-hold
    # input error, the same ~(omega dt)^2/12 as the kernel's interpolation).
    _, r = multisine()
    errs = errors(measure(simulate_linear(offset, r), r), offset)
    for name, (db, deg) in errs.items():
        assert db < DB_TOL / 10 and deg < DEG_TOL / 10, f"{name}: {report(errs)}"


def test_multisine_is_a_small_perturbation():
    _, r = multisine()
    e0 = (100e3 / wheelrail.Contact().hertz_constant) ** (2 / 3)  # static compression, 104 um
    assert np.max(np.abs(r)) < 0.03 * e0
    # the lines sit on their own bins and no second-order product lands on a line
    bins = LINES * WINDOW
    np.testing.assert_array_equal(bins % 2, 1)


def measured_kernel(r, **kwargs):
    """Transfer functions measured from simulate() runs with +r and -r (their half-difference)."""
    if not hasattr(wheelrail, "simulate"):
        pytest.skip("wheelrail.simulate() (the time-domain kernel) has not landed yet")
    runs = [wheelrail.simulate(sign * r, DT, **kwargs) for sign in (1.0, -1.0)]
    for sign, run in zip((1.0, -1.0), runs):
        assert np.all(run.in_contact), "the multi-sine must not lose contact"
        np.testing.assert_array_equal(run.roughness, sign * r)
        np.testing.assert_allclose(run.time, np.arange(r.size) * DT, rtol=1e-12)
    odd = {
        name: 0.5 * (np.asarray(getattr(runs[0], name)) - np.asarray(getattr(runs[1], name)))
        for name in RESPONSES
    }
    return measure(odd, r), runs


@pytest.mark.parametrize("offset", OFFSETS)
def test_kernel_matches_linear_model(offset):
    _, r = multisine()
    measured, _ = measured_kernel(r, offset=offset)
    errs = errors(measured, offset)
    print(f"offset {offset * 1e3:.0f} mm: {report(errs)}")
    # measured at 5e4b211: <= 0.0018 dB and 0.0036 deg (10 mm), 0.0122 deg (30 mm), the RK4
    # budget of test_rk4_discretisation_error_is_well_inside_tolerance to the digits shown
    failed = {k: v for k, v in errs.items() if not (v[0] < DB_TOL and v[1] < DEG_TOL)}
    assert not failed, f"offset {offset * 1e3:.0f} mm: {report(errs)}"


def test_kernel_matches_linear_model_without_lateral_interaction():
    # The paper's Figure 12 case (delta = 30 mm, f_l = f'_l = 0): the lateral forces and the
    # wheel's lateral motion are identically zero; the rest must match as above (measured:
    # <= 0.0018 dB, 0.019 deg).
    _, r = multisine()
    measured, runs = measured_kernel(r, offset=0.030, lateral=False)
    for run in runs:
        for name in ("lateral_force", "lateral_force_wheel"):
            assert np.all(np.asarray(getattr(run, name)) == 0.0), name
        # no force: the wheel stays where it started (its static position is the kernel's choice)
        assert np.ptp(run.wheel_lateral) == 0.0
    lin = transfer_functions(LINES, offset=0.030, lateral=False)
    coupled = ("vertical_force", "wheel_vertical", "rail_vertical", "rail_lateral", "rail_rotation")
    for name in coupled:
        ratio = measured[name] / getattr(lin, name)
        db = np.max(np.abs(20 * np.log10(np.abs(ratio))))
        deg = np.max(np.abs(np.angle(ratio, deg=True)))
        assert db < DB_TOL and deg < DEG_TOL, f"{name}: {db:.4f} dB, {deg:.4f} deg"
