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
