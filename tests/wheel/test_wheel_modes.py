"""WheelModes and the wheel's contact receptances (python/wheelrail/wheelmodes.py, parameters.py).

The receptances are checked against the modal formula of docs/wheel.md written out here term by
term (the rotation split by hand), the validation against each kind of bad modal data, the CSV
round trip for bit-exactness, and the kernel's rigid limit against the unmodified rigid path.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import wheelrail as wr

FREQS = [1350.0, 1800.0, 2450.0, 3300.0]
MODES = dict(
    frequencies=FREQS,
    damping=[1e-4, 3e-4, 2e-3, 1e-3],
    modal_mass=[70.0, 45.0, 120.0, 30.0],
    vertical=[1.0, 0.12, 0.65, -0.3],
    lateral=[-0.05, 1.0, 0.55, 0.8],
    nodal_diameters=[0, 2, 3, 1],
)


def modal_sum(f, masses, modes):
    """H_jk = -delta_jk / (M_j w^2) + sum_n phi_j phi_k / (m_n (w_n^2 - w^2 + 2 i zeta_n w_n w)),
    one mode at a time in plain Python complex arithmetic. ``modes``: (f_n, zeta, m_n, phi_v,
    phi_l) tuples."""
    out = []
    for fk in f:
        w = 2 * math.pi * fk
        h = [-1 / (masses[0] * w * w) + 0j, 0j, -1 / (masses[1] * w * w) + 0j]
        for fn, z, m, pv, pl in modes:
            wn = 2 * math.pi * fn
            d = m * complex(wn * wn - w * w, 2 * z * wn * w)
            h[0] += pv * pv / d
            h[1] += pv * pl / d
            h[2] += pl * pl / d
        out.append(h)
    return np.array(out).T


def rows(m=MODES):
    return list(zip(m["frequencies"], m["damping"], m["modal_mass"], m["vertical"], m["lateral"]))


F = np.geomspace(20.0, 8000.0, 400)


def test_receptances_equal_the_modal_sum():
    wheel = wr.Wheel(modes=wr.WheelModes(**MODES))
    got = np.array(wr.wheel_receptances(F, wheel))
    ref = modal_sum(F, (wheel.vertical_mass, wheel.lateral_mass), rows())
    # Same terms summed in another order: ~1e-15 relative; near an anti-resonance the sum
    # cancels, so the error is taken relative to the largest term's size at that frequency.
    scale = np.max(np.abs(ref), axis=0)
    assert np.max(np.abs(got - ref) / scale) <= 1e-12


@pytest.mark.parametrize("speed", [0.0, 38.9, 80.0])
def test_receptances_with_rotation_equal_the_split_by_hand(speed):
    wheel = wr.Wheel(modes=wr.WheelModes(**MODES), rotation=True)
    radius = wheel.modes.radius
    split = []
    for (fn, z, m, pv, pl), n in zip(rows(), MODES["nodal_diameters"]):
        if n == 0:
            split.append((fn, z, m, pv, pl))
        else:
            df = n * speed / radius / (2 * math.pi)  # Hz: n Omega / (2 pi), Omega = V / R
            # the poles -z wn +/- i wn shift by n Omega in their imaginary part only: the
            # decay rate z fn is kept, so the split modes' ratios are z fn / (fn -/+ df)
            split += [
                (fn - df, z * fn / (fn - df), 2 * m, pv, pl),
                (fn + df, z * fn / (fn + df), 2 * m, pv, pl),
            ]
    got = np.array(wr.wheel_receptances(F, wheel, speed=speed))
    ref = modal_sum(F, (wheel.vertical_mass, wheel.lateral_mass), split)
    scale = np.max(np.abs(ref), axis=0)
    assert np.max(np.abs(got - ref) / scale) <= 1e-12
    if speed > 0:
        # the split is real: at a split mode's own frequency the two differ
        still = np.array(wr.wheel_receptances(F, wr.Wheel(modes=wheel.modes), speed=speed))
        assert np.max(np.abs(still - got) / scale) > 1e-2


def test_rigid_wheel_has_no_cross_receptance():
    h_vv, h_vl, h_ll = wr.wheel_receptances(F)
    assert np.all(h_vl == 0)
    np.testing.assert_allclose(h_vv, -1 / (595.0 * (2 * np.pi * F) ** 2), rtol=1e-15)


@pytest.mark.parametrize(
    "field, value, words",
    [
        ("frequencies", [1350.0, 0.0, 2450.0, 3300.0], "must be positive"),
        ("frequencies", [1350.0, -5.0, 2450.0, 3300.0], "must be positive"),
        ("modal_mass", [70.0, 45.0, 0.0, 30.0], "must be positive"),
        ("modal_mass", [70.0, -45.0, 120.0, 30.0], "must be positive"),
        ("damping", [1e-4, -3e-4, 2e-3, 1e-3], "must not be negative"),
        ("damping", [1e-4, float("nan"), 2e-3, 1e-3], "must be finite"),
        ("vertical", [1.0, float("nan"), 0.65, -0.3], "must be finite"),
        ("lateral", [1.0, 0.5, float("inf"), -0.3], "must be finite"),
        ("modal_mass", [70.0, 45.0, 120.0], "has 3 entries but frequencies has 4"),
        ("lateral", [1.0, 0.5], "has 2 entries but frequencies has 4"),
        ("nodal_diameters", [0, 2, 3], "has 3 entries"),
        ("nodal_diameters", [0, 2, -1, 1], "must not be negative"),
    ],
)
def test_bad_modal_data_is_refused_naming_the_field(field, value, words):
    bad = dict(MODES, **{field: value})
    with pytest.raises(wr.InputError) as err:
        wr.WheelModes(**bad)
    assert str(err.value).startswith(f"{field}: ")
    assert words in str(err.value)


def test_wheel_refuses_other_types():
    with pytest.raises(wr.InputError, match=r"^wheel\.modes: "):
        wr.Wheel(modes=MODES)
    with pytest.raises(wr.InputError, match=r"^wheel\.rotation: "):
        wr.Wheel(rotation="yes")
    with pytest.raises(wr.InputError, match=r"^wheel\.rotation: .* modes is None"):
        wr.Wheel(rotation=True)  # nothing to split: refused rather than ignored


def test_csv_round_trip_is_bit_exact(tmp_path):
    rng = np.random.default_rng(7)
    n = 25
    modes = wr.WheelModes(
        frequencies=rng.uniform(300, 9000, n),
        damping=rng.uniform(0, 0.01, n),
        modal_mass=rng.uniform(1, 300, n),
        vertical=rng.normal(size=n),
        lateral=rng.normal(size=n) * 1e-7,
        nodal_diameters=rng.integers(0, 8, n),
        radius=0.4573,
    )
    path = tmp_path / "modes.csv"
    modes.to_csv(path)
    back = wr.WheelModes.from_csv(path)
    for name in ("frequencies", "damping", "modal_mass", "vertical", "lateral"):
        assert np.array_equal(getattr(back, name), getattr(modes, name)), name
        # bit for bit, not merely equal
        assert getattr(back, name).tobytes() == getattr(modes, name).tobytes(), name
    assert np.array_equal(back.nodal_diameters, modes.nodal_diameters)
    assert back.radius == modes.radius
    header = [line for line in path.read_text().splitlines() if not line.startswith("#")][0]
    assert header == ",".join(wr.wheel.modes.CSV_COLUMNS)


def test_zero_coupling_modes_give_the_rigid_wheels_results():
    # Modes with phi = 0 at the contact are never driven and move nothing: simulate() must give
    # the rigid wheel's forces bit for bit (the rigid wheel runs the unmodified arithmetic, the
    # flexible path adds exact zeros).
    dt = 2e-6
    t = np.arange(20_000) * dt
    r = 2e-6 * np.sin(2 * np.pi * 900 * t) * np.minimum(t / 2e-3, 1.0)
    zero = wr.WheelModes(**dict(MODES, vertical=[0.0] * 4, lateral=[0.0] * 4))
    for offset in (0.0, 0.03):
        a = wr.simulate(r, dt, offset=offset)
        b = wr.simulate(r, dt, offset=offset, wheel=wr.Wheel(modes=zero))
        for name in ("vertical_force", "lateral_force", "lateral_force_wheel", "rail_vertical"):
            assert np.array_equal(getattr(a, name), getattr(b, name)), name
        assert np.array_equal(a.wheel_contact_vertical, a.wheel_vertical)
        assert np.array_equal(a.wheel_contact_lateral, a.wheel_lateral)


def test_stable_time_step_sees_the_modes():
    # A 300 kHz mode (eigenvalue ~ i w, RK4's imaginary-axis limit 2 sqrt(2) / w = 1.5 us) must
    # set the limit below the rigid wheel's 8.6 us; a stiff mode that simulate() cannot step
    # is refused by name of dt, the message naming the mode.
    stiff = wr.WheelModes(
        frequencies=[3e5], damping=[0.0], modal_mass=[1e6], vertical=[1.0], lateral=[0.0],
        nodal_diameters=[0],
    )  # fmt: skip
    wheel = wr.Wheel(modes=stiff)
    limit = wr.stable_time_step(wheel=wheel)
    assert limit == pytest.approx(2 * math.sqrt(2) / (2 * math.pi * 3e5), rel=1e-3)
    with pytest.raises(wr.InputError, match=r"^dt: .*\(the wheel mode at 300000 Hz\)") as info:
        wr.simulate(np.zeros(10), 2e-6, wheel=wheel)
    assert info.value.parameter == "dt"


def test_docstring_examples_exist():
    import doctest

    from wheelrail.wheel import modes as wheelmodes
    from wheelrail.wheel import parameters

    # Counted, not run: meta/test_doctests.py runs every public module's examples once.
    for module in (wheelmodes, parameters):
        attempted = sum(len(t.examples) for t in doctest.DocTestFinder().find(module))
        assert attempted > 0, module.__name__


def test_ensemble_runs_the_flexible_wheel_exactly_as_simulate():
    # A realisation of the ensemble is simulate() on its roughness with the same model: the kept
    # contact-point series and the statistics of the flexible wheel must match bit for bit.
    wheel = wr.Wheel(modes=wr.WheelModes(**MODES), rotation=True)
    ens = wr.ensemble(
        2, seed=4, duration=0.01, settle=0.002, offset=0.0, wheel=wheel, workers=1,
        keep=("wheel_contact_vertical", "wheel_contact_lateral", "lateral_force"),
    )  # fmt: skip
    for i in range(2):
        res = wr.simulate(ens.roughness(i), ens.dt, offset=0.0, wheel=wheel)
        for name in ("wheel_contact_vertical", "wheel_contact_lateral", "lateral_force"):
            assert np.array_equal(ens.kept[name][i], getattr(res, name)), name
    # the mixed modes give a lateral force at zero offset
    assert np.all(ens.rms_lateral_force > 0.0)
