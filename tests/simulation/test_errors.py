"""Exceptions carry their fields (issue 11): InputError.parameter / .reason and
SimulationError.time / .step / .realisation, set from the kernel's error, not parsed from text."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import wheelrail as wr
from wheelrail import Contact, InputError, SimulationError, simulate
from wheelrail.errors import input_error


def test_kernel_input_errors_carry_parameter_and_reason():
    r = np.zeros(100)
    with pytest.raises(InputError) as exc:
        # 0 is finite, so the Python wrapper passes it and the kernel refuses it.
        simulate(r, 2e-6, contact=Contact(small_mass=0.0))
    e = exc.value
    assert e.parameter == "contact.small_mass"
    assert str(e) == f"{e.parameter}: {e.reason}"
    assert e.reason.startswith("must be positive")


def test_step_too_large_names_dt():
    with pytest.raises(InputError) as exc:
        simulate(np.zeros(100), 2e-5)
    assert exc.value.parameter == "dt"
    assert exc.value.reason.startswith("2.000e-5 s is too large")


def test_divergence_carries_time_and_step():
    # The case of test_simulate's divergence test: stable at the static load, not at the peak.
    dt = 7e-6
    t = np.arange(4000) * dt
    r = -40e-6 * np.exp(-(((t - 0.01) / 1e-4) ** 2))
    with pytest.raises(SimulationError) as exc:
        simulate(r, dt)
    e = exc.value
    assert isinstance(e.step, int) and 0 < e.step < 4000
    assert e.time == pytest.approx(e.step * dt, rel=1e-12)
    assert f"step {e.step})" in str(e)
    assert e.realisation is None


def test_ensemble_failures_carry_the_realisation():
    # FRAGILE of test_ensemble: a 0.4 kg small mass makes some realisations diverge.
    with pytest.warns(RuntimeWarning, match="realisations failed"):
        ens = wr.ensemble(
            6, seed=1, duration=0.02, settle=0.005, progress=False, chunk=2, workers=1,
            contact=Contact(small_mass=0.4),
        )  # fmt: skip
    assert ens.failed
    for f in ens.failed:
        assert isinstance(f.error, SimulationError)
        assert f.error.realisation == f.index  # chunked: the index in the ensemble, not the chunk
        assert (f.error.time, f.error.step) == (f.time, f.step)
        assert str(f.error) == f.message
        # Executors pickle the results: the attributes survive.
        back = pickle.loads(pickle.dumps(f.error))
        assert (back.realisation, back.time, back.step) == (f.index, f.time, f.step)


def test_python_raised_errors_have_the_attributes():
    e = input_error("offset", "must be finite, got nan")
    assert isinstance(e, InputError) and isinstance(e, ValueError)
    assert (str(e), e.parameter, e.reason) == (
        "offset: must be finite, got nan",
        "offset",
        "must be finite, got nan",
    )
    with pytest.raises(InputError) as exc:
        simulate(np.zeros(100), 2e-6, offset=float("nan"))
    assert exc.value.parameter == "offset"
    # Raised without them: None, not AttributeError.
    plain = InputError("something")
    assert plain.parameter is None and plain.reason is None
    assert SimulationError("x").time is None


def test_fit_track_renames_by_attribute():
    f = np.geomspace(50.0, 5000.0, 40)
    alphas = list(wr.TrackModel.paper().freqresp(f))
    alphas[1] = alphas[1].copy()
    alphas[1][3] = np.nan
    with pytest.raises(InputError) as exc:
        wr.fit_track(f, *alphas)
    assert exc.value.parameter == "alpha_ll"
    assert exc.value.reason.startswith("contains NaN or inf at index 3")
