"""The Python API of the time-domain simulation (issue 2): shapes, units, defaults, bad input,
determinism, the lateral switch, and a cross-check against an independent plain-numpy RK4 of the
same equations."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

import wheelrail as wr
from wheelrail import Contact, InputError, SimulationError, TrackModel, Wheel, simulate

DT = 2e-6


def broadband(n, dt=DT, amp=3e-6, seed=0):
    """A smooth multi-sine roughness, 75 Hz - 5 kHz, faded in over 2 ms."""
    t = np.arange(n) * dt
    rng = np.random.default_rng(seed)
    f = 50.0 + 25.0 * np.arange(1, 200)
    ph = rng.uniform(-np.pi, np.pi, f.size)
    r = (amp / np.sqrt(np.arange(1, 200)) * np.sin(2 * np.pi * f * t[:, None] + ph)).sum(axis=1)
    return r * np.minimum(t / 2e-3, 1.0)


# --------------------------------------------------------------------------------------------
# An independent implementation: dense companion matrices (eq. 3) for the five blocks, the contact
# laws written from eq. (7)-(13) with fractional powers, and a textbook RK4 loop in numpy.


def reference_simulation(r, dt, *, load=100e3, offset=0.010, speed=wr.paper.SPEED, lateral=True):
    c = wr.paper.CONTACT
    w = wr.paper.WHEEL
    tab = wr.paper.TABLE2
    half_h = c["h"] / 2
    blocks = []  # (A, b) per block; inputs V: f_v, LL: f_l, LT: f_t, TL: f_l, TT: f_t
    for key in ("vertical", "lateral", "cross", "cross", "torsional"):
        a = np.array(tab[key]["a"])
        b = np.array(tab[key]["b"])
        n = a.size
        A = np.zeros((n, n))
        A[:, 0] = -a
        A[np.arange(n - 1), np.arange(1, n)] = 1.0
        blocks.append((A, b))
    sizes = [A.shape[0] for A, _ in blocks]
    offs = np.cumsum([0, *sizes])
    nt = offs[-1]

    def rail(x):
        out = [x[offs[k]] for k in range(5)]
        xrc, yrc, th = out[0], out[1] + out[2], out[3] + out[4]
        return xrc + offset * th, yrc + half_h * th, th  # eq. (9)

    def forces(x, rr):
        xr, yr, th = rail(x)
        xw, vxw, yw, vyw, ym, vm = x[nt:]
        d = xw - xr - rr
        if d <= 0:  # eq. (7b), (8c)
            return 0.0, 0.0, 0.0, xr, yr, th
        fv = c["C_H"] * d**1.5  # eq. (7a)
        kt = 1.8 * c["C_H"] ** (2 / 3) * fv ** (1 / 3)  # eq. (11)
        cc = c["E"] ** (1 / 3) * fv ** (2 / 3) / speed  # eq. (13)
        fl = kt * (ym - yr) if lateral else 0.0  # eq. (8a)
        flw = cc * (vyw - vm) if lateral else 0.0  # eq. (8b)
        return fv, fl, flw, xr, yr, th

    def deriv(x, rr):
        fv, fl, flw, *_ = forces(x, rr)
        ft = fv * offset + fl * half_h  # eq. (10)
        u = [fv, fl, ft, fl, ft]
        dx = np.empty_like(x)
        for k, (A, b) in enumerate(blocks):
            s = slice(offs[k], offs[k + 1])
            dx[s] = A @ x[s] + b * u[k]
        xw, vxw, yw, vyw, ym, vm = x[nt:]
        dx[nt:] = [vxw, (load - fv) / w["M_wx"], vyw, -flw / w["M_wy"], vm, (flw - fl) / c["m"]]
        return dx

    # Static equilibrium: each block's steady state under its static input.
    x = np.zeros(nt + 6)
    u0 = [load, 0.0, load * offset, 0.0, load * offset]
    for k, (A, b) in enumerate(blocks):
        x[offs[k] : offs[k + 1]] = np.linalg.solve(A, -b * u0[k])
    xr, yr, _ = rail(x)
    x[nt:] = [xr + (load / c["C_H"]) ** (2 / 3), 0.0, yr, 0.0, yr, 0.0]
    out = np.empty((r.size, 3))
    for i in range(r.size):
        fv, fl, flw, *_ = forces(x, r[i])
        out[i] = fv, fl, flw
        if i == r.size - 1:
            break
        rh = 0.5 * (r[i] + r[i + 1])
        k1 = deriv(x, r[i])
        k2 = deriv(x + dt / 2 * k1, rh)
        k3 = deriv(x + dt / 2 * k2, rh)
        k4 = deriv(x + dt * k3, r[i + 1])
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return out


@pytest.mark.parametrize("realisation", ["modal", "companion"])
@pytest.mark.parametrize("offset", [0.010, 0.030])
def test_agrees_with_an_independent_numpy_rk4(realisation, offset):
    r = broadband(400)
    ref = reference_simulation(r, DT, offset=offset)
    # The reference integrates the paper's linear creep law: friction=None.
    res = simulate(
        r, DT, offset=offset, track=TrackModel.paper(realisation), contact=Contact(friction=None)
    )
    # Same equations and RK4; the differences are rounding: the companion states span 1e-10 ...
    # 1e45 and the static state is solved differently (np.linalg.solve vs closed form), which
    # costs ~1e-10 of f_v. 1e-8 relative to each force's range still catches any wrong term
    # (a wrong sign or factor shows at the 1e-2 level within these 400 steps).
    for j, name in enumerate(("vertical_force", "lateral_force", "lateral_force_wheel")):
        got = getattr(res, name)
        scale = np.max(np.abs(ref[:, j]))
        assert scale > 0
        np.testing.assert_allclose(got, ref[:, j], rtol=0, atol=1e-8 * scale, err_msg=name)


def test_shapes_units_and_defaults():
    n = 3000
    r = broadband(n)
    res = simulate(r, DT)
    assert res.load == 100e3 and res.offset == 0.010 and res.speed == pytest.approx(140 / 3.6)
    assert res.lateral is True and isinstance(res.track, TrackModel)
    for name in SERIES_FLOAT:
        arr = getattr(res, name)
        assert arr.dtype == np.float64 and arr.shape == (n,), name
    assert res.in_contact.dtype == np.bool_ and res.in_contact.shape == (n,)
    np.testing.assert_array_equal(res.time, np.arange(n) * DT)
    np.testing.assert_array_equal(res.roughness, r)
    # t = 0 is the static equilibrium under W (eq. 5-7, 9): f_v = W, f_l = 0, the Hertz approach
    # (W/C_H)^(2/3) and the rail's static deflection H_v(0) W + delta^2 H_tt(0) W (tight: closed
    # forms evaluated twice).
    tm = TrackModel.paper()
    assert res.vertical_force[0] == pytest.approx(100e3, rel=1e-12)
    assert abs(res.lateral_force[0]) < 1e-6
    d0 = (100e3 / 93.7e9) ** (2 / 3)
    assert res.wheel_vertical[0] - res.rail_vertical[0] == pytest.approx(d0, rel=1e-12)
    xr0 = tm.vertical.dc_gain * 100e3 + 0.01**2 * tm.torsional.dc_gain * 100e3
    assert res.rail_vertical[0] == pytest.approx(xr0, rel=1e-12)
    # theta is positive for positive offset (clockwise, Figure 6), and the rail head moves to +y.
    assert res.rail_rotation[0] > 0 and res.rail_lateral[0] > 0


SERIES_FLOAT = [s for s in wr.SimulationResult.SERIES if s != "in_contact"]


def test_kernel_series_are_contiguous_rows_of_one_block():
    # The documented layout: the kernel's eleven float series are disjoint, C-contiguous,
    # writeable rows of one block, so that copying one series detaches it from the others.
    res = simulate(broadband(500), DT)
    kernel = [getattr(res, k) for k in SERIES_FLOAT if k not in ("time", "roughness")]
    assert len(kernel) == 11
    base = kernel[0].base
    assert base is not None and base.size == 11 * 500  # numpy collapses the view chain
    for k, arr in enumerate(kernel):
        assert arr.base is base and arr.flags.c_contiguous and arr.flags.writeable
        np.testing.assert_array_equal(arr, base.reshape(11, 500)[k])
    assert not np.shares_memory(kernel[0], kernel[1])
    alone = res.vertical_force.copy()
    assert alone.base is None and np.array_equal(alone, res.vertical_force)


def test_deterministic_bit_for_bit():
    r = broadband(5000)
    a = simulate(r, DT, offset=0.02)
    b = simulate(r, DT, offset=0.02)
    for name in wr.SimulationResult.SERIES:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


def test_lateral_switch_zeroes_the_lateral_interaction():
    r = wr.generate(wr.CORRUGATED_140, DT, 0.05, seed=3, fade_in=0.005)
    paper = Contact(friction=None)  # the paper's Figure 12 finding, with the paper's creep law
    on = simulate(r, DT, offset=0.03, contact=paper)
    off = simulate(r, DT, offset=0.03, lateral=False, contact=paper)
    assert np.all(off.lateral_force == 0) and np.all(off.lateral_force_wheel == 0)
    assert np.all(off.wheel_lateral == off.wheel_lateral[0])
    # Section 5, Figure 12: without the lateral force the rail moves much more laterally, while
    # "the vertical force decreases slightly and the vertical displacements ... increase slightly".
    # Measured for this roughness: lateral rail displacement x1.6 rms, vertical force -0.5 dB.
    s = slice(5000, None)  # after the 10 ms fade-in and start-up
    assert np.std(off.rail_lateral[s]) > 1.3 * np.std(on.rail_lateral[s])
    level = 20 * np.log10(np.std(off.vertical_force[s]) / np.std(on.vertical_force[s]))
    assert -2.0 < level < 0.0, level
    assert np.std(off.rail_vertical[s]) > np.std(on.rail_vertical[s])


def test_negative_and_zero_offset():
    r = broadband(3000)
    pos = simulate(r, DT, offset=0.02)
    neg = simulate(r, DT, offset=-0.02)
    # Mirror image: vertical identical, lateral reversed (exact sign flips; 1e-12 for summation).
    np.testing.assert_allclose(neg.vertical_force, pos.vertical_force, rtol=1e-12)
    np.testing.assert_allclose(neg.lateral_force, -pos.lateral_force, atol=1e-12 * 1e5)
    zero = simulate(r, DT, offset=0.0)
    assert np.all(zero.lateral_force == 0) and np.all(zero.rail_rotation == 0)


def test_small_mass_matters_little():
    # Eq. (8): m is "a small mass added to avoid mathematical difficulties". Compare the paper's
    # 1 kg (our default) with 0.1 kg (which needs a 10x smaller step: its mode c/m is 10x faster).
    dt_fine = 2e-7
    r_fine = broadband(50_001, dt=dt_fine)
    r = r_fine[::10]
    a = simulate(r, DT)
    b = simulate(r_fine, dt_fine, contact=Contact(small_mass=0.1))
    fa, fb = a.vertical_force[::1], b.vertical_force[::10]
    la, lb = a.lateral_force, b.lateral_force[::10]
    # Measured: f_v differs by ~0.1 % of its dynamic rms, f_l by ~1-2 %: bounds at 1 % and 5 %
    # (documented in docs/model.md).
    assert np.std(fa - fb) < 0.01 * np.std(fa - 100e3)
    assert np.std(la - lb) < 0.05 * np.std(la)


@pytest.mark.slow
def test_gil_is_released_during_the_run():
    r = broadband(400_000)  # ~0.8 s of simulated time, ~60-100 ms of kernel time
    done = threading.Event()
    ticks = 0

    def work():
        simulate(r, DT)
        done.set()

    th = threading.Thread(target=work)
    th.start()
    time.sleep(0.001)
    while not done.is_set():
        ticks += 1
    th.join()
    # With the GIL held for the whole call this loop could not run at all while the kernel steps.
    assert ticks > 1000


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"roughness": np.array([0.0, np.nan, 0.0])}, "roughness"),
        ({"roughness": np.array([0.0, np.inf])}, "roughness"),
        ({"roughness": np.array([])}, "roughness"),
        ({"roughness": np.array([0.0])}, "roughness"),
        ({"roughness": np.zeros((10, 2))}, "roughness"),
        ({"roughness": np.zeros(10, dtype=complex)}, "roughness"),
        ({"roughness": ["a", "b"]}, "roughness"),
        ({"dt": 0.0}, "dt"),
        ({"dt": -1e-6}, "dt"),
        ({"dt": np.nan}, "dt"),
        ({"dt": "2e-6"}, "dt"),
        ({"load": 0.0}, "load"),
        ({"load": -5.0}, "load"),
        ({"speed": 0.0}, "speed"),
        ({"speed": np.inf}, "speed"),
        ({"offset": np.nan}, "offset"),
        ({"lateral": "yes"}, "lateral"),
        ({"wheel": Wheel(vertical_mass=0.0)}, "wheel.vertical_mass"),
        ({"wheel": Wheel(lateral_mass=-1.0)}, "wheel.lateral_mass"),
        ({"wheel": "heavy"}, "wheel"),
        ({"contact": Contact(hertz_constant=0.0)}, "contact.hertz_constant"),
        ({"contact": Contact(small_mass=0.0)}, "contact.small_mass"),
        ({"contact": Contact(head_height=np.nan)}, "contact.head_height"),
        ({"contact": Contact(creep_law="kalker")}, "contact.creep_law"),
        ({"contact": Contact(poisson_ratio=0.6)}, "contact.poisson_ratio"),
        ({"track": "table2"}, "track"),
        ({"dt": 2e-5}, "dt"),  # beyond the RK4 stability limit (8.6e-6 s)
    ],
)
def test_bad_input_names_the_parameter(kwargs, name):
    args = {"roughness": np.zeros(100), "dt": DT}
    args.update(kwargs)
    r, dt = args.pop("roughness"), args.pop("dt")
    with pytest.raises(InputError) as exc:
        simulate(r, dt, **args)
    assert str(exc.value).startswith(name), str(exc.value)
    assert isinstance(exc.value, ValueError)


def test_unstable_transfer_function_is_refused_naming_the_pole():
    # s^2 - s + 1 has poles 0.5 +- 0.866j: the kernel must never see it.
    bad = wr.TransferFunction([1.0], [1.0, -1.0, 1.0])
    paper = TrackModel.paper()
    with pytest.raises(InputError, match=r"cross.*pole.*0\.5"):
        TrackModel(paper.vertical, paper.lateral, bad, paper.torsional)


def test_divergence_mid_run_raises_simulation_error():
    # dt = 7e-6 is stable at the static load (limit 8.6e-6 s), but a sharp 40 um asperity raises
    # f_v past ~135 kN, where the creep damper (c ~ f_v^(2/3)) is too stiff for that step.
    dt = 7e-6
    t = np.arange(4000) * dt
    r = -40e-6 * np.exp(-(((t - 0.01) / 1e-4) ** 2))
    with pytest.raises(SimulationError, match=r"diverged at t = .*small-mass mode") as exc:
        simulate(r, dt)
    assert isinstance(exc.value, RuntimeError)


def test_stable_time_step_matches_the_small_mass_mode():
    limit = wr.stable_time_step()
    # lambda ~ -(c + sqrt(c^2 - 4 m k_T)) / (2 m) with c = 3.29e5 N s/m, k_T = 1.72e9 N/m at
    # 100 kN: -3.24e5 1/s; RK4's real-axis limit is 2.785 / |lambda| = 8.6e-6 s.
    assert limit == pytest.approx(2.7853 / 3.24017e5, rel=1e-3)
    assert wr.stable_time_step(contact=Contact(small_mass=0.1)) < 0.2 * limit


def test_result_summary_and_npz(tmp_path):
    # 2000 samples (4 ms) are shorter than the default settling time: statistics over all.
    res = simulate(broadband(2000), DT, settle=0.0)
    text = res.summary()
    assert "vertical force" in text and "loss of contact" in text
    short = simulate(broadband(2000), DT)
    assert "statistics: none" in short.summary()
    with pytest.raises(InputError, match="^settle: ") as exc:
        _ = short.contact_loss_fraction
    assert exc.value.parameter == "settle"
    res.to_npz(tmp_path / "run.npz")
    with np.load(tmp_path / "run.npz") as z:
        np.testing.assert_array_equal(z["vertical_force"], res.vertical_force)
        assert float(z["dt"]) == DT


@pytest.mark.parametrize(
    ("b", "a", "message"),
    [
        ([np.nan], [1.0, 1.0], r"vertical\.b: must be finite, got nan"),
        ([1.0], [1.0, np.inf], r"vertical\.a: must be finite, got inf"),
        ([1.0, 2.0], [1.0, 1.0], r"vertical\.b: the numerator order"),
        ([1.0], [0.0, 1.0], r"vertical\.a: the leading denominator coefficient"),
        ([1.0j], [1.0, 1.0], r"vertical\.b: coefficients must be real"),
        ([1.0], [1.0, 0.0], r"^track\.vertical: pole not in the left half-plane"),
    ],
)
def test_malformed_transfer_functions_are_refused(b, a, message):
    paper = TrackModel.paper()
    with pytest.raises(InputError, match=message):
        TrackModel(wr.TransferFunction(b, a, name="vertical"), *paper.transfer_functions()[1:])


# --------------------------------------------------------------------------------------------
# outputs= and every=: fewer series, fewer samples, the same statistics


@pytest.fixture(scope="module")
def paper_run():
    """The paper case (0.11 s, seed 1), every output kept."""
    r = wr.generate(wr.CORRUGATED_140, DT, 0.11, seed=1, fade_in=0.005)
    return r, simulate(r, DT)


@pytest.mark.parametrize("every", [1, 7, 10, 50])
def test_decimated_outputs_are_the_full_run_sliced(paper_run, every):
    r, full = paper_run
    part = simulate(r, DT, outputs=("vertical_force", "lateral_force"), every=every)
    # The same step loop over the same roughness: the kept samples are the full run's, bit for
    # bit, and so are time, roughness and in_contact.
    for name in ("time", "roughness", "vertical_force", "lateral_force", "in_contact"):
        np.testing.assert_array_equal(getattr(part, name), getattr(full, name)[::every], name)
    for name in wr.simulation.OUTPUTS:
        if name not in ("vertical_force", "lateral_force", "in_contact"):
            assert getattr(part, name) is None, name
    # The statistics see every step whatever is kept.
    assert part.statistics == full.statistics
    assert part.every == every


def test_statistics_are_those_of_the_settled_record(paper_run):
    r, full = paper_run
    s0 = int(round(wr.paper.SETTLE / DT))
    fv, fl, c = full.vertical_force[s0:], full.lateral_force[s0:], full.in_contact[s0:]
    assert full.settle == wr.paper.SETTLE
    assert full.statistics["samples"] == fv.size
    assert full.peak_vertical_force == fv.max()
    assert full.min_vertical_force == fv.min()
    assert full.peak_lateral_force == np.abs(fl).max()
    assert full.contact_loss_fraction == np.count_nonzero(~c) / c.size
    assert full.contact_loss_events == np.count_nonzero(c[:-1] & ~c[1:])
    # Streaming sums against numpy's pairwise ones over 50,001 samples (see test_ensemble).
    np.testing.assert_allclose(full.mean_vertical_force, fv.mean(), rtol=1e-13)
    np.testing.assert_allclose(full.rms_vertical_force, fv.std(), rtol=1e-12)
    np.testing.assert_allclose(full.rms_lateral_force, np.sqrt(np.mean(fl**2)), rtol=1e-13)
    drift = full.wheel_lateral[-1] - full.wheel_lateral[s0]
    assert full.wheel_lateral_drift == drift
    whole = simulate(r, DT, settle=0.0, outputs=("vertical_force",), every=1000)
    c = full.in_contact
    assert whole.contact_loss_fraction == np.count_nonzero(~c) / c.size


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"outputs": ("vertical_force", "force")}, "outputs"),
        ({"outputs": 3}, "outputs"),
        ({"every": 0}, "every"),
        ({"every": 2.5}, "every"),
        ({"every": True}, "every"),
        ({"settle": -1.0}, "settle"),
        ({"settle": float("nan")}, "settle"),
    ],
)
def test_bad_recording_options_are_named(kwargs, name):
    with pytest.raises(InputError, match=f"^{name}: ") as exc:
        simulate(broadband(100), DT, **kwargs)
    assert exc.value.parameter == name


def test_cli_keeps_the_named_outputs_every_kth(tmp_path, capsys):
    from wheelrail import cli

    out = tmp_path / "run.npz"
    args = ["simulate", "--duration", "0.012", "--dt", "4e-6", "--out", str(out)]
    assert cli.main([*args, "--outputs", "vertical_force,lateral_force", "--every", "10"]) == 0
    full = tmp_path / "full.npz"
    assert cli.main(["simulate", "--duration", "0.012", "--dt", "4e-6", "--out", str(full)]) == 0
    with np.load(out) as z, np.load(full) as f:
        assert "rail_lateral" not in z and "rail_lateral" in f
        for name in ("time", "vertical_force", "lateral_force", "in_contact"):
            np.testing.assert_array_equal(z[name], f[name][::10], name)
        assert int(z["every"]) == 10
    # argparse refuses it (exit status 2) with a message naming the option
    with pytest.raises(SystemExit) as exit_:
        cli.main([*args, "--every", "0"])
    assert exit_.value.code == 2
    assert "--every: expected a positive integer, got 0" in capsys.readouterr().err
    assert cli.main([*args, "--outputs", "vertical_force,no_such_series"]) == 2
    assert "--outputs" in capsys.readouterr().err
