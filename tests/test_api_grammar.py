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
