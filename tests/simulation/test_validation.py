"""One validation for every public function (wheelrail._validation): the same bad value is refused
with the same message, "name: what is wrong, got value", by every entry point; the linear model
and the kernel accept and refuse the same parameter sets; values typed in the wrong unit are
caught where they happen, naming the parameter and its unit."""

from __future__ import annotations

import math
import os
import warnings

import numpy as np
import pytest

import wheelrail as wr
from wheelrail import Contact, InputError, TrackModel, Wheel, _core
from wheelrail import _validation as validation
from wheelrail.analysis import linear
from wheelrail.simulation._kernel import _layout

DT = 2e-6
R = np.zeros(200)  # a short, flat roughness: the tests are about the refusal, not the run
F = np.array([100.0, 1000.0])
SHORT = {"seed": 0, "duration": 0.02, "settle": 0.005}

#: Every public entry point that takes the model: name -> call(**model options).
ENTRY_POINTS = {
    "simulate": lambda **kw: wr.simulate(R, DT, **kw),
    "stable_time_step": lambda **kw: wr.stable_time_step(**kw),
    "linear.transfer_functions": lambda **kw: linear.transfer_functions(F, **kw),
    "linear.state_space": lambda **kw: linear.state_space(**kw),
    "ensemble": lambda **kw: _accepting_failures(lambda: wr.ensemble(2, **SHORT, **kw)),
}

#: Bad model options and the one message each must give (whatever the entry point).
BAD_MODEL = [
    ({"load": -1.0}, "load", "load: must be positive, got -1.0"),
    ({"load": "100e3"}, "load", "load: expected a real number, got str '100e3'"),
    ({"load": True}, "load", "load: expected a real number, got True"),
    ({"offset": math.nan}, "offset", "offset: must be finite, got nan"),
    ({"offset": 10}, "offset", "offset: 10 m is outside the rail head (|offset| <= 0.036 m"),
    ({"offset": -0.04}, "offset", "offset: -0.04 m is outside the rail head"),
    ({"speed": 0.0}, "speed", "speed: must be positive, got 0.0"),
    ({"speed": math.inf}, "speed", "speed: must be finite, got inf"),
    ({"speed": 600.0}, "speed", "speed: 600 m/s (2160 km/h) is above the world rail speed"),
    ({"lateral": 1}, "lateral", "lateral: expected True or False, got 1"),
    ({"track": "paper"}, "track", "track: expected a wheelrail.TrackModel, got str"),
    ({"wheel": {"vertical_mass": 595}}, "wheel", "wheel: expected a wheelrail.Wheel, got dict"),
    ({"wheel": Wheel(vertical_mass=0.0)}, "wheel.vertical_mass", "wheel.vertical_mass: must be"),
    ({"wheel": Wheel(lateral_mass=-1.0)}, "wheel.lateral_mass", "wheel.lateral_mass: must be"),
    ({"contact": 1.0}, "contact", "contact: expected a wheelrail.Contact, got float"),
    # the two the linear model used to accept and the kernel refuses
    ({"contact": Contact(head_height=0.0)}, "contact.head_height", "contact.head_height: must"),
    ({"contact": Contact(small_mass=0.0)}, "contact.small_mass", "contact.small_mass: must be"),
    # the kernel checks these whatever the creep law (Contact::validate); so does everything now
    ({"contact": Contact(poisson_ratio=0.5)}, "contact.poisson_ratio", "contact.poisson_ratio: "),
    ({"contact": Contact(wheel_radius=0.0)}, "contact.wheel_radius", "contact.wheel_radius: must"),
    ({"contact": Contact(creep_coefficient=-3.7)}, "contact.creep_coefficient", "contact.creep_"),
    ({"contact": Contact(hertz_constant=math.nan)}, "contact.hertz_constant", "contact.hertz_"),
    ({"contact": Contact(creep_law="coulomb")}, "contact.creep_law", "contact.creep_law: expec"),
    (
        {"contact": Contact(lateral_stiffness_ratio=0.0)},
        "contact.lateral_stiffness_ratio",
        "contact.lateral_stiffness_ratio: must be positive, got 0.0",
    ),
]


@pytest.mark.parametrize(("options", "parameter", "start"), BAD_MODEL)
def test_every_entry_point_refuses_the_same_bad_value_with_the_same_message(
    options, parameter, start
):
    messages = {}
    for name, call in ENTRY_POINTS.items():
        with pytest.raises(InputError) as info:
            call(**options)
        exc = info.value
        messages[name] = str(exc)
        # the structured parts and the grammar "name: what is wrong, got value"
        assert exc.parameter == parameter, (name, str(exc))
        assert str(exc) == f"{exc.parameter}: {exc.reason}"
        assert str(exc).startswith(start), (name, str(exc))
    assert len(set(messages.values())) == 1, messages


def _got(message: str) -> bool:
    return ", got " in message


@pytest.mark.parametrize(
    ("call", "parameter"),
    [
        (lambda: wr.simulate(np.zeros((2, 3)), DT), "roughness"),
        (lambda: wr.simulate(R, "2e-6"), "dt"),
        (lambda: wr.simulate(R, math.nan), "dt"),
        (lambda: wr.generate(wr.CORRUGATED_140, -1.0, 0.1), "dt"),
        (lambda: wr.generate(wr.CORRUGATED_140, 2e-6, 0.1, fade_in=math.nan), "fade_in"),
        (lambda: wr.generate(wr.CORRUGATED_140, 2e-6, 0.1, speed=-1.0), "speed"),
        (lambda: wr.generate("corrugated", 2e-6, 0.1), "spectrum"),
        (lambda: wr.third_octave([1.0, math.nan, 2.0], 1e-3, window="rectangular"), "x"),
        (lambda: wr.third_octave(np.ones(100), 0.0, window="rectangular"), "dt"),
        (lambda: wr.third_octave(np.ones(100), 1e-3, window="hamming"), "window"),
        (lambda: wr.vertical_receptance([100.0, -1.0]), "f"),
        (lambda: wr.vertical_receptance([100.0], beam="bernoulli"), "beam"),
        (lambda: wr.TrackParameters(E=0.0), "TrackParameters.E"),
        (lambda: wr.fit_receptance(F, np.ones(2), 0, 1, method="guess"), "method"),
        (lambda: wr.fit_receptance(F, np.ones(2), -1, 1), "num_order"),
        (lambda: wr.fit_receptance([100.0, math.inf], np.ones(2), 0, 1), "f"),
        (lambda: wr.ensemble(0, seed=0), "n"),
        (lambda: wr.ensemble(2, seed=0, dt=-1.0), "dt"),
        (lambda: wr.ensemble(2, seed=0, progress="yes"), "progress"),
        (lambda: wr.RoughnessSpectrum.from_csv("no/such/file.csv"), "path"),
        (lambda: wr.fit_track_csv("no/such/file.csv"), "path"),
        (lambda: linear.transfer_functions([0.0, 100.0]), "f"),
        (lambda: linear.creep_damping(100e3, 0.0), "speed"),
    ],
)
def test_scalar_and_array_checks_share_the_grammar(call, parameter):
    with pytest.raises(InputError) as info:
        call()
    exc = info.value
    assert exc.parameter == parameter
    assert str(exc).startswith(f"{parameter}: ") and str(exc) == f"{parameter}: {exc.reason}"
    assert isinstance(exc, ValueError)


def test_no_module_raises_input_error_outside_the_validation_module():
    """Every InputError of the Python package is built by wheelrail._validation (one grammar,
    .parameter and .reason set, through errors.input_error): no other module constructs one."""
    root = os.path.dirname(wr.__file__)
    offenders = []
    for folder, _, files in sorted(os.walk(root)):
        for name in sorted(files):
            rel = os.path.relpath(os.path.join(folder, name), root)
            # errors.input_error is the one constructor; _validation builds every error with it
            if not name.endswith(".py") or rel in ("_validation.py", "errors.py"):
                continue
            with open(os.path.join(folder, name), encoding="utf-8") as handle:
                for number, line in enumerate(handle, 1):
                    if "InputError(" in line:
                        offenders.append(f"{rel}:{number}: {line.strip()}")
    assert not offenders, "\n".join(offenders)


# ------------------------------------------------------------------ linear model == kernel
#: Parameter sets at and around the boundaries of the kernel's rules (src/model.rs,
#: src/contact.rs): each is accepted or refused alike by the kernel itself, simulate() and the
#: linear model.
PARAMETER_SETS = [
    {},
    {"offset": 0.0},
    {"offset": -0.03},
    {"load": 1e3},
    {"speed": 30.0},
    {"wheel": Wheel(vertical_mass=20.0)},
    {"contact": Contact(head_height=1e-6)},
    {"contact": Contact(head_height=0.0)},
    {"contact": Contact(head_height=-0.0395)},
    {"contact": Contact(small_mass=0.5)},
    {"contact": Contact(small_mass=0.0)},
    {"contact": Contact(poisson_ratio=-0.99)},
    {"contact": Contact(poisson_ratio=0.49)},
    {"contact": Contact(poisson_ratio=0.5)},
    {"contact": Contact(poisson_ratio=-1.0)},
    {"contact": Contact(wheel_radius=0.0)},
    {"contact": Contact(creep_coefficient=0.0)},
    {"contact": Contact(creep_law="hertz", wheel_radius=0.3)},
    {"contact": Contact(creep_law="hertz", poisson_ratio=0.7)},
    {"contact": Contact(lateral_stiffness_ratio=1e-3)},
    {"contact": Contact(lateral_stiffness_ratio=-1.0)},
    {"contact": Contact(youngs_modulus=0.0)},
    {"wheel": Wheel(lateral_mass=0.0)},
    {"load": 0.0},
    {"speed": -1.0},
]


def _accepting_failures(run):
    """``run()`` with the ensemble's report of failed realisations silenced: an accepted model
    may still diverge (a 1 kN wheel on this roughness does), which is not the verdict here."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "ensemble: .* realisations failed", RuntimeWarning)
        return run()


def _outcome(call):
    """ "accepted", or the name of the refused parameter."""
    try:
        call()
    except InputError as exc:
        return exc.parameter
    return "accepted"


def _kernel(options, *, message=False):
    """The kernel's own verdict: its simulate() (Model::new, the step check) with no Python
    checks; "accepted" or the parameter its message names (the kernel's text before the colon;
    "dt = ..." names dt)."""
    model = {
        "load": 100e3,
        "offset": 0.010,
        "speed": wr.paper.SPEED,
        "lateral": True,
        "track": TrackModel.paper(),
        "wheel": Wheel(),
        "contact": Contact(),
        **options,
    }
    layout = _layout(**model)
    try:
        _core.simulate(R, DT, model=layout, check_step=True)
    except InputError as exc:
        return str(exc) if message else str(exc).split(":", 1)[0].split(" ", 1)[0]
    return "accepted"


@pytest.mark.parametrize("options", PARAMETER_SETS, ids=repr)
def test_linear_model_and_kernel_accept_and_refuse_the_same_parameter_sets(options):
    kernel = _kernel(options)
    verdicts = {
        name: _outcome(lambda call=call: call(**options)) for name, call in ENTRY_POINTS.items()
    }
    # the same verdict and, for a refusal, the same parameter as the kernel itself names
    assert set(verdicts.values()) == {kernel}, (kernel, verdicts)


# ------------------------------------------------------------------------- units slips
def test_offset_typed_in_millimetres_is_named_not_the_time_step():
    # 10 mm typed as 10: the kernel alone would report "dt: 2.000e-6 s is too large"
    assert _kernel({"offset": 10.0}, message=True).startswith("dt: 2.000e-6 s is too large")
    with pytest.raises(InputError, match=r"^offset: 10 m is outside the rail head") as info:
        wr.simulate(R, DT, offset=10)
    assert info.value.parameter == "offset"
    assert "offset is in metres" in str(info.value)


def test_the_offset_limit_is_half_the_equivalent_head_width_of_table_1():
    # Table 1: I_h = 1.26e-6 m^4, A_h = 2.85e-3 m^2; a rectangle of width b and height h has
    # A = b h and I = h b^3 / 12, so b = sqrt(12 I / A) = 0.0728 m (docs/model.md)
    assert validation.OFFSET_LIMIT == pytest.approx(0.5 * 0.07284, rel=1e-3)
    assert validation.OFFSET_LIMIT == pytest.approx(0.5 * wr.TrackParameters().head_width)
    validation.offset(validation.OFFSET_LIMIT)  # the edge of the head is still on it
    with pytest.raises(InputError):
        validation.offset(np.nextafter(validation.OFFSET_LIMIT, 1.0))


@pytest.mark.parametrize("name", list(ENTRY_POINTS))
def test_speed_typed_in_km_per_h_warns_naming_the_parameter_and_unit(name):
    with pytest.warns(UserWarning) as record:
        ENTRY_POINTS[name](speed=140.0)
    (w,) = [w for w in record if "speed" in str(w.message)]
    text = str(w.message)
    assert text.startswith("speed: 140 m/s (504 km/h) is above any railway's operating speed")
    assert "speed is in m/s" in text
    # attributed to the caller's line (this file), not to the package's internals
    assert os.path.basename(w.filename) == os.path.basename(__file__)


def test_speed_bounds():
    assert validation.MAX_SPEED == pytest.approx(159.67, abs=0.01)  # 574.8 km/h
    assert validation.SERVICE_SPEED == pytest.approx(97.22, abs=0.01)  # 350 km/h
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        validation.speed(validation.SERVICE_SPEED)  # 350 km/h: in service, no warning
    with pytest.warns(UserWarning):
        validation.speed(validation.MAX_SPEED)  # the record itself: a warning, not an error
    with pytest.raises(InputError, match=r"^speed: .* world rail speed record.*speed is in m/s"):
        validation.speed(np.nextafter(validation.MAX_SPEED, 1e3))


def test_load_typed_in_kilonewtons_warns():
    with pytest.warns(UserWarning, match=r"^load: 100 N is far below .* load is in newtons"):
        linear.transfer_functions(F, load=100.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        linear.transfer_functions(F, load=validation.MIN_LOAD)


def test_command_line_names_the_option_of_a_units_slip(tmp_path, monkeypatch, capsys):
    # In this process (cli.main is the console script's body; tests/cli/test_cli.py runs the
    # entry point itself in a subprocess).
    from wheelrail.cli import main

    monkeypatch.chdir(tmp_path)
    for args, option, text in [
        (["simulate", "--offset", "10"], "--offset", "outside the rail head"),
        (["ensemble", "--out", "x", "--speed", "600"], "--speed", "world rail speed record"),
        (["ensemble", "--out", "x", "--offset", "nan"], "--offset", "expected a finite number"),
        (["reproduce", "--out", "x", "--small-mass", "0"], "--small-mass", "must be positive"),
    ]:
        try:
            code = main(args)
        except SystemExit as exc:  # argparse's own usage errors
            code = exc.code
        err = capsys.readouterr().err
        assert code == 2, (args, err)
        assert option in err and text in err and "Traceback" not in err


@pytest.mark.parametrize("damping", [1e-2, 1e-6, 1e-9, 0.0, -1e-9, -1e-6])
def test_python_and_kernel_judge_the_same_poles(damping):
    """One pole check: Python's (TrackModel, on the kernel's scale |a_n|^(1/n)) and the kernel's
    own (TransferFunction::new) accept and refuse the same vertical models, down to a damping
    ratio of 1e-9 either side of the imaginary axis."""
    w = 2 * np.pi * 300.0
    b = [1e-9 * w**2]
    a = [1.0, 2.0 * damping * w, w**2]  # poles -zeta w +- i w sqrt(1 - zeta^2)
    paper = TrackModel.paper()
    try:
        TrackModel(wr.TransferFunction(b, a), *paper.transfer_functions()[1:])
        python = "accepted"
    except InputError as exc:
        python = exc.parameter
    model = _layout(100e3, 0.01, wr.paper.SPEED, True, paper, Wheel(), Contact())
    model["track"][0] = ([0.0, b[0]], a[1:])
    try:
        _core.stability_limit(model=model)
        kernel = "accepted"
    except InputError as exc:
        kernel = str(exc).split(":", 1)[0]
    assert python == kernel == ("accepted" if damping > 0 else "track.vertical")
