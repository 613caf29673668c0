"""One API grammar: one name per quantity, one track argument, one receptance return type, one
meaning of ``window``, one unit for speeds on the command line, the errors' classes, the typed
kernel boundary.  Each deprecated spelling warns once and gives the same result as the new one."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import wheelrail as wr
from wheelrail import InputError, SimulationError
from wheelrail import _validation as validation


@pytest.fixture(autouse=True)
def _fresh_deprecations():
    """Each test sees every deprecation afresh (they warn once per process)."""
    saved = set(validation._warned)
    validation._warned.clear()
    yield
    validation._warned.clear()
    validation._warned.update(saved)


def _warns_once(category, call, match):
    """``call()`` twice: the first warns (``category``, matching ``match``), the second is silent;
    returns the first result."""
    with pytest.warns(category, match=match):
        first = call()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        call()
    return first


# ------------------------------------------------------------------------------------- window
def test_third_octave_default_window_warns_once_and_is_rectangular():
    x = np.random.default_rng(1).standard_normal(4000)
    old = _warns_once(FutureWarning, lambda: wr.third_octave(x, 1e-4), "window='rectangular'")
    new = wr.third_octave(x, 1e-4, window="rectangular")
    np.testing.assert_array_equal(old.levels, new.levels)
    np.testing.assert_array_equal(old.centres, new.centres)


def test_third_octave_bad_argument_is_named_before_the_window_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError, match="fmin"):
            wr.third_octave(np.ones(1000), 1e-4, fmin=5000.0)


# ------------------------------------------------------------------------- compare_wheels
def test_compare_wheels_identical_runs_raise_simulation_error(monkeypatch):
    from wheelrail.studies import wheel_comparison

    def same(**_):
        return np.zeros(3), {}

    monkeypatch.setattr(wheel_comparison, "run_cases", same)
    with pytest.raises(SimulationError, match="bit-identical"):
        wheel_comparison.compare_wheels(duration=0.01)
    assert issubclass(SimulationError, RuntimeError)


# ------------------------------------------------------------------------- CLI speed units
def _simulate_output(capsys, speed):
    from wheelrail.cli import main

    code = main(["simulate", "--duration", "0.002", "--dt", "4e-6", "--speed", speed])
    assert code == 0
    return capsys.readouterr().out


def test_cli_speed_takes_a_unit_suffix(capsys):
    bare = _simulate_output(capsys, "38.9")
    assert _simulate_output(capsys, "38.9m/s") == bare
    assert _simulate_output(capsys, "38.9 m/s") == bare
    kmh = _simulate_output(capsys, "140km/h")
    assert kmh == _simulate_output(capsys, repr(140 / 3.6))
    assert "V = 140 km/h" in kmh


def test_cli_speed_bad_unit_is_an_argument_error(capsys):
    from wheelrail.cli import main

    with pytest.raises(SystemExit) as exc:
        main(["simulate", "--speed", "140mph"])
    assert exc.value.code == 2
    assert "--speed" in capsys.readouterr().err


def test_parse_speeds_units_and_the_bare_km_h_warning():
    from wheelrail.cli._options import parse_speeds

    bare = _warns_once(FutureWarning, lambda: parse_speeds("10:200:10"), "km/h")
    np.testing.assert_array_equal(bare, parse_speeds("10:200:10km/h"))
    np.testing.assert_array_equal(parse_speeds("50km/h,120km/h"), parse_speeds("50,120km/h"))
    np.testing.assert_array_equal(parse_speeds("5,10m/s"), [5.0, 10.0])
    np.testing.assert_array_equal(parse_speeds("5:15:5m/s"), [5.0, 10.0, 15.0])
    with pytest.raises(InputError, match="^speeds: .*one unit"):
        parse_speeds("50km/h,12m/s")
    with pytest.raises(InputError, match="^speeds: .*one unit"):
        parse_speeds("50km/h,120")


def test_cli_impact_bare_speeds_warn_once(capsys, tmp_path):
    from wheelrail.cli import main

    argv = ["impact", "--flat", "0.05", "--dt", "4e-6", "--no-figures", "--out"]
    with pytest.warns(FutureWarning, match="km/h"):
        assert main([*argv, str(tmp_path / "a"), "--speeds", "60"]) == 0
    bare = (tmp_path / "a" / "impact_study.csv").read_text()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert main([*argv, str(tmp_path / "b"), "--speeds", "60km/h"]) == 0
    assert (tmp_path / "b" / "impact_study.csv").read_text() == bare
    capsys.readouterr()


def test_sweep_speed_axis_units():
    from wheelrail.cli._options import parse_speed_list

    assert parse_speed_list("speed", "100:140:20km/h") == ("100:140:20", "km/h")
    assert parse_speed_list("speed", "30,40") == ("30,40", None)
    with pytest.raises(InputError, match="^speed: "):
        parse_speed_list("speed", "30m/s,40km/h")


# ------------------------------------------------------------------ one name per quantity
PLATE = [(0.1, 0.0), (0.45, 0.0), (0.45, 0.02), (0.1, 0.02)]
PLATE_RUN = dict(contact=(0.45, 0.01), clamped_radius=0.1, harmonics=[2], fmax=1000.0)


@pytest.mark.parametrize(
    ("old", "new"),
    [
        ({"E": 2.0e11}, {"youngs_modulus": 2.0e11}),
        ({"nu": 0.28}, {"poisson_ratio": 0.28}),
        ({"rho": 7800.0}, {"density": 7800.0}),
    ],
)
def test_fe_short_material_names_warn_once_and_agree(old, new):
    pytest.importorskip("skfem")
    from wheelrail.wheel import fe

    name = next(iter(old))
    got = _warns_once(
        DeprecationWarning,
        lambda: fe.modes(PLATE, mesh_size=0.02, **PLATE_RUN, **old),
        f"{name}= is deprecated, use {next(iter(new))}=",
    )
    want = fe.modes(PLATE, mesh_size=0.02, **PLATE_RUN, **new)
    # ARPACK starts from a random vector: equal to rounding, not bit for bit, run to run
    np.testing.assert_allclose(got.frequencies, want.frequencies, rtol=1e-12)
    np.testing.assert_allclose(got.modal_mass, want.modal_mass, rtol=1e-9)
    validation._warned.clear()
    with pytest.warns(DeprecationWarning):
        a = fe.analyse(PLATE, mesh_size=0.02, **PLATE_RUN, **old)
    np.testing.assert_allclose(a.modes.frequencies, want.frequencies, rtol=1e-12)


def test_fe_both_material_spellings_is_an_input_error():
    pytest.importorskip("skfem")
    from wheelrail.wheel import fe

    with pytest.raises(InputError, match="^E: .*give one"):
        fe.modes(PLATE, mesh_size=0.02, **PLATE_RUN, youngs_modulus=2e11, E=2e11)
    with pytest.warns(DeprecationWarning), pytest.raises(InputError, match="^nu: "):
        fe.modes(PLATE, mesh_size=0.02, **PLATE_RUN, nu=0.5)


def test_wheel_radius_is_a_wheel_field():
    assert wr.Wheel().radius == wr.Contact().wheel_radius == 0.46
    with pytest.raises(InputError, match="^wheel.radius: "):
        wr.Wheel(radius=-1.0)
    with pytest.raises(InputError, match="^wheel.radius: .*modes"):
        wr.Wheel(modes=wr.wheel_920(), radius=0.5)


def test_wheel_radius_and_contact_wheel_radius_agree_or_fail():
    hertz = wr.Contact(creep_law="hertz")
    r = 2e-6 * np.sin(2 * np.pi * 900 * np.arange(3000) * 2e-6)
    by_wheel = wr.simulate(r, 2e-6, wheel=wr.Wheel(radius=0.4), contact=hertz)
    by_contact = wr.simulate(r, 2e-6, contact=hertz.replace(wheel_radius=0.4))
    np.testing.assert_array_equal(by_wheel.lateral_force, by_contact.lateral_force)
    assert by_wheel.contact.wheel_radius == 0.4
    paper = wr.simulate(r, 2e-6, contact=hertz)
    assert not np.array_equal(paper.lateral_force, by_wheel.lateral_force)
    same = wr.simulate(r, 2e-6, wheel=wr.Wheel(radius=0.4), contact=hertz.replace(wheel_radius=0.4))
    np.testing.assert_array_equal(same.lateral_force, by_wheel.lateral_force)
    with pytest.raises(InputError, match="^wheel.radius: .*contact.wheel_radius"):
        wr.simulate(r, 2e-6, wheel=wr.Wheel(radius=0.4), contact=hertz.replace(wheel_radius=0.5))


def test_impact_study_takes_the_wheel_radius_from_the_wheel():
    dip = wr.excitation.defects.dip(1e-4, 0.05)
    study = wr.impact_study(dip, [20.0], dt=4e-6, wheel=wr.Wheel(radius=0.4))
    want = wr.impact_study(dip, [20.0], dt=4e-6, wheel_radius=0.4, wheel=wr.Wheel(radius=0.4))
    np.testing.assert_array_equal(study.input.z, want.input.z)
    other = wr.impact_study(dip, [20.0], dt=4e-6)
    assert not np.array_equal(study.input.z, other.input.z)
    with pytest.raises(InputError, match="^wheel_radius: .*wheel.radius"):
        wr.impact_study(dip, [20.0], dt=4e-6, wheel_radius=0.3, wheel=wr.Wheel(radius=0.4))


# ------------------------------------------------------------------- track= any track model
def test_discrete_track_refusals_have_one_wording(moving_track):
    from wheelrail.analysis.linear import state_space
    from wheelrail.studies.reproduction import reproduce

    reasons = []
    for call in (
        lambda: state_space(track=moving_track),
        lambda: reproduce("unused", track=moving_track, figures=False),
    ):
        with pytest.raises(InputError) as e:
            call()
        assert e.value.parameter == "track"
        reasons.append(e.value.reason)
    common = "needs a wheelrail.TrackModel (rational transfer functions of the rail at the contact)"
    for reason in reasons:
        assert common in reason and "wheelrail.stable_time_step()" in reason
        assert reason.endswith("got DiscreteTrack")
    assert reasons[0].startswith("state_space()") and reasons[1].startswith("reproduce()")


def test_stable_time_step_on_a_discrete_track_is_the_moving_kernels_check(moving_track):
    from wheelrail.simulation._kernel import rail_modes_limit

    # a heavy small mass: the contact's limit rises above the rail modes' one
    heavy = wr.Contact(small_mass=20.0)
    continuous = wr.stable_time_step(contact=heavy)
    limit = wr.stable_time_step(track=moving_track, contact=heavy)
    assert limit == rail_modes_limit(moving_track) < continuous
    wr.simulate(np.zeros(50), limit, track=moving_track, contact=heavy)  # accepted
    with pytest.raises(InputError, match="^dt: .*discrete track"):
        wr.simulate(np.zeros(50), limit * 1.001, track=moving_track, contact=heavy)
    # the paper's contact: its own limit is the smaller one, as on the continuous track
    assert wr.stable_time_step(track=moving_track) == wr.stable_time_step()


def _start_for_landing(track, x, travel):
    """The start (fraction of the central bay) from which a contact reaches fraction ``x`` of a
    later bay after ``travel`` m."""
    sleepers = np.asarray(track.sleeper_positions)
    b = track.central_bay
    for k in range(b, sleepers.size - 1):
        start = sleepers[k] + x * (sleepers[k + 1] - sleepers[k]) - travel
        if sleepers[b] <= start <= sleepers[b + 1]:
            return (start - sleepers[b]) / (sleepers[b + 1] - sleepers[b]), sleepers - sleepers[b]
    raise AssertionError("no bay")


def test_impact_study_on_a_discrete_track_is_simulate_there(moving_track):
    from wheelrail.studies.impacts import _series

    dip = wr.excitation.defects.dip(2e-4, 0.05)
    study = wr.impact_study(dip, [20.0, 30.0], dt=4e-6, track=moving_track, position=0.5, workers=1)
    assert study.position == 0.5
    continuous = wr.impact_study(dip, [20.0, 30.0], dt=4e-6, workers=1)
    assert not np.array_equal(study.peak_vertical_force, continuous.peak_vertical_force)
    for i, v in enumerate(study.speeds):
        h = float(study.time_steps[i])
        r = _series(study.input, v, h, study.lead, study.tail)
        start, sleepers = _start_for_landing(moving_track, 0.5, v * study.lead)
        res = wr.simulate(r, h, speed=v, track=moving_track, position=start)
        assert float(res.vertical_force.max()) == study.peak_vertical_force[i]
        assert float(res.vertical_force.min()) == study.min_vertical_force[i]
        assert float(np.abs(res.lateral_force).max()) == study.peak_lateral_force[i]
        np.testing.assert_array_equal(study.simulate(v).vertical_force, res.vertical_force)
        # the defect lands mid-span: the contact is there at t = lead
        at = res.contact_position[0] + v * study.lead  # lead is not a whole number of steps
        bay = np.searchsorted(sleepers, at) - 1
        assert abs((at - sleepers[bay]) / (sleepers[bay + 1] - sleepers[bay]) - 0.5) < 1e-9
    with pytest.raises(InputError, match="^position: .*DiscreteTrack only"):
        wr.impact_study(dip, [20.0], position=0.5)
    with pytest.raises(InputError, match="^position: "):
        wr.impact_study(dip, [20.0], track=moving_track, position=1.5)


# --------------------------------------------------------------- one receptance return type
def test_several_receptances_are_named_tuples(tmp_path):
    f = np.array([100.0, 1000.0])
    wheel = wr.Wheel(modes=wr.wheel_920())
    h = wr.wheel_receptances(f, wheel)
    assert isinstance(h, wr.WheelReceptances) and h._fields == ("h_vv", "h_vl", "h_ll")
    h_vv, h_vl, h_ll = h  # unpacks as the bare tuple did
    assert h_vv is h.h_vv and h_vl is h.h_vl and h_ll is h.h_ll
    m = wheel.modes.receptances(f)
    assert isinstance(m, wr.WheelReceptances)
    assert isinstance(wr.lateral_receptances(f), wr.LateralReceptances)

    from wheelrail.track.receptance_csv import read_receptance_csv, write_receptance_csv

    lat = wr.lateral_receptances(f)
    path = tmp_path / "r.csv"
    write_receptance_csv(path, f, wr.vertical_receptance(f), *lat)
    table = read_receptance_csv(path)
    assert isinstance(table, wr.ReceptanceTable)
    f2, alpha_v, *_ = table
    np.testing.assert_array_equal(f2, table.f)
    np.testing.assert_array_equal(alpha_v, table.alpha_v)


# ------------------------------------------------------------------- typed kernel boundary
def test_kernel_args_keys_are_what_the_kernel_reads():

    from wheelrail import _core
    from wheelrail.simulation._kernel import KernelArgs, KernelContact, kernel_args

    args, _ = kernel_args(100e3, 0.01, 38.9, True, None, None, None)
    assert set(args) == set(KernelArgs.__annotations__)  # (keys only: 3.9 cannot evaluate X | Y)
    assert set(args["contact"]) == set(KernelContact.__annotations__)
    _core.stability_limit(model=args)  # accepted as it is
    for key in KernelArgs.__required_keys__ - {"wheel_modes"}:  # wheel_modes None: rigid
        with pytest.raises(InputError, match=f"^{key}: missing"):
            _core.stability_limit(model={k: v for k, v in args.items() if k != key})
    for key in KernelContact.__required_keys__:
        contact = {k: v for k, v in args["contact"].items() if k != key}
        with pytest.raises(InputError, match=key):
            _core.stability_limit(model={**args, "contact": contact})
    # a flexible wheel's modes are read too
    flexible, _ = kernel_args(100e3, 0.01, 38.9, True, None, wr.Wheel(modes=wr.wheel_920()), None)
    assert flexible["wheel_modes"] is not None
    assert _core.stability_limit(model=flexible)[0] > 0.0


# --------------------------------------------------------------- result-method vocabulary
@pytest.fixture(scope="module")
def small_study():
    return wr.impact_study(wr.excitation.defects.dip(2e-4, 0.05), [20.0], dt=4e-6, workers=1)


def test_impact_study_simulate_and_the_deprecated_run(small_study):
    new = small_study.simulate(20.0)
    old = _warns_once(DeprecationWarning, lambda: small_study.run(20.0), "simulate")
    np.testing.assert_array_equal(old.vertical_force, new.vertical_force)
    assert float(new.vertical_force.max()) == small_study.peak_vertical_force[0]


def test_impact_study_to_npz(small_study, tmp_path):
    small_study.to_npz(tmp_path / "study.npz")
    with np.load(tmp_path / "study.npz") as data:
        np.testing.assert_array_equal(
            data["peak_vertical_force_N"], small_study.peak_vertical_force
        )
        assert float(data["load"]) == small_study.load


def test_plot_histories_span_and_the_deprecated_window(small_study):
    pytest.importorskip("matplotlib")
    import matplotlib.pyplot as plt

    new = small_study.plot_histories([20.0], span=(0.001, 0.01))
    with pytest.warns(DeprecationWarning, match="span="):
        old = small_study.plot_histories([20.0], window=(0.001, 0.01))
    a, b = new.axes[0].lines[0].get_xydata(), old.axes[0].lines[0].get_xydata()
    np.testing.assert_array_equal(a, b)
    with pytest.raises(InputError, match="^window: "):
        small_study.plot_histories([20.0], span=(0.001, 0.01), window=(0.001, 0.01))
    plt.close("all")


def test_to_pandas_on_every_result():
    pytest.importorskip("pandas")
    from wheelrail.analysis.linear import transfer_functions

    res = wr.simulate(np.zeros(21), 4e-6, settle=0.0)
    df = res.to_pandas()
    np.testing.assert_array_equal(df.index.to_numpy(), res.time)
    np.testing.assert_array_equal(df["vertical_force"].to_numpy(), res.vertical_force)
    lin = transfer_functions([100.0, 1000.0])
    np.testing.assert_array_equal(lin.to_pandas()["rail_vertical"].to_numpy(), lin.rail_vertical)
    assert "k_H" in lin.summary()
    with pytest.raises(InputError, match="^frequency: "):
        transfer_functions([[100.0, 1000.0]]).to_pandas()


# ------------------------------------------------- the ensemble's and the sweep's vocabulary
@pytest.fixture(scope="module")
def small_sweep():
    # (nonzero offsets: at 0 the rail's lateral response is zero and its band levels -inf dB)
    return wr.sweep({"offset": [0.005, 0.01]}, 3, seed=2, duration=0.02, settle=0.005)


def test_ensemble_and_sweep_share_percentiles_and_band_percentiles(small_sweep):
    ens = small_sweep.at(offset=0.01)
    for q in ((5, 50, 95), 50):
        np.testing.assert_array_equal(
            small_sweep.percentiles("peak_vertical_force", q)[..., 1],
            ens.percentiles("peak_vertical_force", q),
        )
        np.testing.assert_array_equal(
            np.asarray(small_sweep.band_percentiles("rail_lateral", q))[..., 1, :],
            ens.band_percentiles("rail_lateral", q),
        )
    with pytest.raises(wr.InputError, match="^statistic: "):
        ens.percentiles("nothing")
    with pytest.raises(wr.InputError, match="^output: "):
        small_sweep.band_percentiles("wheel_vertical")


def test_ensemble_tables_take_bands_explicitly(small_sweep, tmp_path, monkeypatch):
    pytest.importorskip("pandas")
    ens = small_sweep.at(offset=0.005)
    monkeypatch.setattr(validation, "_warned", set())
    with pytest.warns(FutureWarning, match="pass bands=True"):
        old = ens.to_pandas()
    assert old.equals(ens.to_pandas(bands=True))  # today's table, once warned
    assert "vertical_force_1000Hz" not in ens.to_pandas(bands=False)
    with pytest.warns(FutureWarning, match="to_csv"):
        ens.to_csv(tmp_path / "a.csv")
    ens.to_csv(tmp_path / "b.csv", bands=True)
    assert (tmp_path / "a.csv").read_text() == (tmp_path / "b.csv").read_text()


def test_sweep_plot_is_plot_percentiles(small_sweep, monkeypatch):
    pytest.importorskip("matplotlib")
    import matplotlib.pyplot as plt

    monkeypatch.setattr(validation, "_warned", set())
    with pytest.warns(DeprecationWarning, match="plot_percentiles"):
        old = small_sweep.plot(["peak_vertical_force"])
    new = small_sweep.plot_percentiles(["peak_vertical_force"])
    assert len(old.axes) == len(new.axes) == 1
    plt.close("all")
    assert small_sweep.summary().startswith("sweep over offset (2 points, m), 3 realisations")
