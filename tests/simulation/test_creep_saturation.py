"""The friction-bounded creep law (Contact.friction, the Shen-Hedrick-Elkins saturation): the
tangential forces never exceed mu f_v, the law is the paper's in the linear limit, and the
parameter is validated, cached, swept and read from the command line; reproduce runs the paper's
law and reports what the saturation changes."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

import wheelrail as wr
from wheelrail import Contact, InputError, impact_study, simulate
from wheelrail.analysis.spectra import third_octave
from wheelrail.contact import FRICTION
from wheelrail.excitation.defects import wheel_flat
from wheelrail.excitation.roughness import CORRUGATED_140, RoughnessSpectrum
from wheelrail.simulation.cases import CASES
from wheelrail.studies.reproduction import reproduce, run_cases

DT = 2e-6


def test_the_default_is_a_bounded_law():
    assert Contact().friction == FRICTION == 0.3
    assert Contact(friction=None).friction is None


@pytest.mark.parametrize("offset", [0.010, 0.030])
def test_impacts_never_exceed_the_friction_bound(offset):
    """A 50 mm flat at 100 kN, 10-200 km/h, the default contact: at every sample with
    f_v > 1 kN, |f_l| (the force on the rail) and |f'_l| (on the wheel) <= mu f_v + 1 %."""
    mu = Contact().friction
    study = impact_study(
        wheel_flat(0.05), [v / 3.6 for v in (10, 50, 100, 150, 200)], load=100e3,
        offset=offset,
    )  # fmt: skip
    saturated = False
    for v in study.speeds:
        r = study.simulate(v)
        fv = r.vertical_force
        loaded = fv > 1e3
        for name in ("lateral_force", "lateral_force_wheel"):
            ratio = np.abs(getattr(r, name)[loaded]) / (mu * fv[loaded])
            assert ratio.max() <= 1.01, (v, name, ratio.max())
            saturated |= ratio.max() > 0.99
    assert saturated, "the check needs an impact that saturates"


def test_the_paper_law_does_exceed_it():
    """The case the bound is for: the paper's linear law puts several times mu f_v on the rail."""
    study = impact_study(
        wheel_flat(0.05), [100 / 3.6], load=100e3, offset=0.03, contact=Contact(friction=None)
    )
    r = study.simulate(study.speeds[0])
    loaded = r.vertical_force > 1e3
    assert np.max(np.abs(r.lateral_force[loaded]) / (0.3 * r.vertical_force[loaded])) > 5


def _quiet(spectrum: RoughnessSpectrum, db: float) -> RoughnessSpectrum:
    return RoughnessSpectrum(
        spectrum.bands, spectrum.levels + db, speed=spectrum.speed, name="quiet"
    )


def test_the_linear_limit_is_the_papers_law():
    """CORRUGATED_140 at -50 dB: the creepage stays small, and the saturating law agrees with the
    paper's within 0.01 dB in every band 50 Hz - 5 kHz of f_v, f_l and y_r, in all four cases.

    The law departs from the linear one at first order, F = F_lin (1 - u/3 + ...), so the
    difference scales with the roughness amplitude: measured at most 0.0076 dB here (y_r at
    400 Hz, delta = 30 mm), 0.024 dB at -40 dB, 0.0024 dB at -60 dB."""
    quiet = _quiet(CORRUGATED_140, -50.0)
    runs = {
        mu: run_cases(dt=DT, duration=0.11, spectrum=quiet, contact=Contact(friction=mu))[1]
        for mu in (None, 0.3)
    }
    part = slice(int(round(0.01 / DT)), None)
    for case in CASES:
        for name, ref in (("vertical_force", 1.0), ("lateral_force", 1.0), ("rail_lateral", 1e-6)):
            lv = {}
            for mu, results in runs.items():
                x = getattr(results[case.key], name)[part]
                centres, lv[mu] = third_octave(
                    x, DT, reference=ref, fmin=50, fmax=5000, window="hann"
                )
            assert centres[0] == 50 and centres[-1] == 5000
            if not case.lateral and name == "lateral_force":
                continue  # zero in both
            diff = np.max(np.abs(lv[0.3] - lv[None]))
            assert diff < 0.01, (case.key, name, diff)


def test_friction_is_validated_by_name():
    r = np.zeros(100)
    for bad in (0.0, -0.1, 2.5, float("nan"), float("inf"), True, "0.3"):
        with pytest.raises(InputError, match="contact.friction"):
            simulate(r, DT, contact=Contact(friction=bad))
    for ok in (None, 0.05, 2.0):
        simulate(r, DT, contact=Contact(friction=ok))


def test_the_kernel_does_not_confuse_models_differing_in_friction():
    """The binding caches its last model by a key of every parameter: friction is in it."""
    r = wr.generate(CORRUGATED_140, DT, 0.03, seed=2, fade_in=0.005)
    runs = [simulate(r, DT, offset=0.03, contact=Contact(friction=mu)) for mu in (None, 0.05)]
    again = simulate(r, DT, offset=0.03, contact=Contact(friction=None))
    assert not np.array_equal(runs[0].lateral_force, runs[1].lateral_force)
    np.testing.assert_array_equal(again.lateral_force, runs[0].lateral_force)
    bound = 0.05 * runs[1].vertical_force
    assert np.all(np.abs(runs[1].lateral_force) <= bound * (1 + 1e-12))


def test_friction_is_a_sweep_axis_and_a_command_line_option():
    from wheelrail.studies.sweeps import PARAMETERS, parse_axis, sweep

    assert PARAMETERS["contact.friction"] == "1"
    assert parse_axis("contact.friction", "none,0.3") == [None, 0.3]
    assert parse_axis("contact.friction", "0.2:0.4:0.1") == [0.2, 0.3, 0.4]
    res = sweep({"contact.friction": [None, 0.3]}, 1, seed=1, duration=0.02, settle=0.005)
    assert len(list(res.points())) == 2
    with pytest.raises(InputError, match="contact.friction"):
        sweep({"contact.friction": [0.0]}, 1, seed=1, duration=0.02, settle=0.005)

    from wheelrail import cli

    parser = cli.build_parser()
    assert parser.parse_args(["simulate", "--out", "x"]).friction == 0.3
    assert parser.parse_args(["simulate", "--out", "x", "--friction", "none"]).friction is None
    assert parser.parse_args(["simulate", "--out", "x", "--friction", "0.2"]).friction == 0.2
    assert parser.parse_args(["reproduce", "--out", "x"]).friction is None


def test_reproduce_runs_the_papers_law_and_reports_the_saturation(tmp_path):
    repro = reproduce(tmp_path, dt=4e-6, duration=0.03, figures=False)
    assert repro.parameters["friction"] is None
    assert repro.parameters["saturation_friction"] == 0.3
    with open(os.path.join(tmp_path, "summary.md"), encoding="utf-8") as f:
        text = f.read()
    assert "**Friction saturation.**" in text and "mu = 0.3" in text
    with open(os.path.join(tmp_path, "summary.json"), encoding="utf-8") as f:
        data = json.load(f)
    effect = data["friction_saturation"]["d30_w100"]
    assert set(effect) == {"linear", "saturated"}
    # The paper's law, as before: reproduce's cases equal simulate() with friction=None.
    case = CASES[1]
    r = repro.results[case.key]
    ref = simulate(
        repro.roughness, 4e-6, load=case.load, offset=case.offset, lateral=case.lateral,
        contact=Contact(friction=None),
    )  # fmt: skip
    np.testing.assert_array_equal(r.lateral_force, ref.lateral_force)
