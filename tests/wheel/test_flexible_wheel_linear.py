"""The flexible wheel: the time-domain kernel against the linear frequency-domain model.

A wheel with three modes - mainly vertical, mainly lateral, and one with both radial and axial
motion at the contact - is run through ``wheelrail.simulate()`` under a small multi-sine roughness
(0.02 um per line, 16 lines from 100 Hz to 3.98 kHz); the transfer functions f_v/r and f_l/r
measured at the lines must agree with ``wheelrail.analysis.linear.transfer_functions`` (which sees
the
wheel only through its 2 x 2 contact receptance, :func:`wheelrail.wheel_receptances`) within
0.05 dB and 0.5 deg, at offsets 0, 10 and 30 mm.

The measurement is that of ``tests/analysis/test_linear_vs_kernel.py`` (lines on DFT bins of a 50 ms
window, +r/-r half-difference, 30 ms raised-cosine switch-on, 60 ms discarded, Hann window).
The lines are 5x smaller than there because at delta = 0 the lateral force comes only from the
mixed mode and is small, so the third-order residue of the contact (~(r/e_0)^2 relative, which
the half-difference keeps) must be kept well below it.  The modes' damping (zeta = 0.02, higher
than a real wheel's 1e-4 ... 1e-3) lets their start-up transient decay within the 60 ms discarded
(time constant 1/(zeta w) <= 6 ms); the design's residue is checked below on the exactly
discretised linear model, without the kernel.
"""

from __future__ import annotations

import numpy as np
import pytest

import wheelrail
from wheelrail.analysis.linear import state_space, transfer_functions

import multisine as ms

DESIGN = ms.MultiSine(amplitude=2e-8)  # 0.02 um per line; the rest as tests/multisine.py
DT, LINES = DESIGN.dt, DESIGN.lines
DB_TOL = 0.05
DEG_TOL = 0.5
OFFSETS = (0.0, 0.010, 0.030)
FORCES = ("vertical_force", "lateral_force")


def wheel_modes(coupled: bool = True) -> wheelrail.WheelModes:
    """Mainly vertical (1.3 kHz), mainly lateral (2.1 kHz), mixed (2.9 kHz).  ``coupled=False``
    removes every product phi_v phi_l (the small components and the mixed mode's lateral part)."""
    c = 1.0 if coupled else 0.0
    return wheelrail.WheelModes(
        frequencies=[1300.0, 2100.0, 2900.0],
        damping=[0.02, 0.02, 0.02],
        modal_mass=[80.0, 50.0, 60.0],
        vertical=[1.0, 0.08 * c, 0.7],
        lateral=[0.1 * c, 1.0, 0.6 * c],
        nodal_diameters=[0, 2, 3],
    )


WHEEL = wheelrail.Wheel(modes=wheel_modes())


def multisine():
    return DESIGN.roughness()


def measure(outputs, r):
    return DESIGN.measure(outputs, r)


def errors(measured, offset, wheel=WHEEL):
    return ms.errors(measured, transfer_functions(LINES, offset=offset, wheel=wheel), FORCES)


report = ms.report


def simulate_linear(offset, r, wheel=WHEEL, dt=DT):
    """The linearised model (state_space, with the wheel modes as states) discretised exactly for
    a roughness linear between samples."""
    return ms.simulate_exact(state_space(offset=offset, wheel=wheel), r, dt)


def test_the_two_linear_assemblies_agree_with_modes():
    # state_space (modes as states, contact on the contact point) and transfer_functions (the
    # wheel's 2 x 2 receptance) are assembled independently: equal to rounding (the balanced
    # state-space solve loses ~1e-10 relative on Table 2's coefficients).
    f = np.geomspace(50.0, 5000.0, 40)
    for offset in OFFSETS:
        sys = state_space(offset=offset, wheel=WHEEL)
        tf = transfer_functions(f, offset=offset, wheel=WHEEL)
        h = sys.freqresp(f)
        for k, name in enumerate(sys.outputs):
            np.testing.assert_allclose(h[k], getattr(tf, name), rtol=1e-7, atol=0, err_msg=name)


def test_measurement_design_recovers_linear_model_with_modes():
    # The start-up transient of the modes and the window leakage, checked on a linear
    # simulation: a small fraction of the tolerance.
    r = multisine()
    errs = errors(measure(simulate_linear(0.010, r), r), 0.010)
    for name, (db, deg) in errs.items():
        assert db < DB_TOL / 5 and deg < DEG_TOL / 5, f"{name}: {report(errs)}"


def measured_kernel(r, wheel=WHEEL, **kwargs):
    runs = [wheelrail.simulate(sign * r, DT, wheel=wheel, **kwargs) for sign in (1.0, -1.0)]
    for run in runs:
        assert np.all(run.in_contact), "the multi-sine must not lose contact"
    names = (*FORCES, "wheel_contact_vertical", "wheel_contact_lateral")
    odd = {n: 0.5 * (getattr(runs[0], n) - getattr(runs[1], n)) for n in names}
    return measure(odd, r), runs


@pytest.mark.parametrize("offset", OFFSETS)
def test_kernel_matches_linear_model_with_a_flexible_wheel(offset):
    r = multisine()
    measured, _ = measured_kernel(r, offset=offset)
    errs = errors(measured, offset)
    print(f"offset {offset * 1e3:.0f} mm: {report(errs)}")
    # measured: <= 0.0006 dB and 0.012 deg (f_v), 0.0018 dB and 0.0007 deg (f_l) at 0, 10 and
    # 30 mm, the RK4 and interpolation budget of tests/analysis/test_linear_vs_kernel.py
    failed = {k: v for k, v in errs.items() if not (v[0] < DB_TOL and v[1] < DEG_TOL)}
    assert not failed, f"offset {offset * 1e3:.0f} mm: {report(errs)}"
    # The contact point's motion too (what the Hertz law sees).
    lin = transfer_functions(LINES, offset=offset, wheel=WHEEL)
    ratio = measured["wheel_contact_vertical"] / lin.wheel_contact_vertical
    assert np.max(np.abs(20 * np.log10(np.abs(ratio)))) < DB_TOL


def test_modes_change_the_forces():
    # Not a vacuous comparison: the modes move f_v/r by several dB near their frequencies and
    # give a lateral force at delta = 0, where the rigid wheel has none.
    rigid = transfer_functions(LINES, offset=0.0)
    flex = transfer_functions(LINES, offset=0.0, wheel=WHEEL)
    change = np.abs(20 * np.log10(np.abs(flex.vertical_force / rigid.vertical_force)))
    assert change.max() > 3.0
    assert np.all(rigid.lateral_force == 0.0)
    assert np.all(np.abs(flex.lateral_force) > 1e-4 * np.abs(flex.vertical_force))


def test_at_zero_offset_the_lateral_force_comes_from_the_coupled_modes():
    # delta = 0: the track does not couple f_v into the lateral direction, so only a wheel mode
    # with both phi_v and phi_l can.  Without any such product the lateral modes are driven only
    # by f'_l, which starts at zero and stays there: f_l is exactly zero, as for a rigid wheel.
    r = multisine()
    uncoupled = wheelrail.Wheel(modes=wheel_modes(coupled=False))
    res = wheelrail.simulate(r, DT, offset=0.0, wheel=uncoupled)
    assert np.all(res.lateral_force == 0.0)
    assert np.all(res.lateral_force_wheel == 0.0)
    coupled = wheelrail.simulate(r, DT, offset=0.0, wheel=WHEEL)
    assert np.max(np.abs(coupled.lateral_force)) > 0.05 * np.std(coupled.vertical_force)
    lin = transfer_functions(LINES, offset=0.0, wheel=uncoupled)
    assert np.all(lin.lateral_force == 0.0)
