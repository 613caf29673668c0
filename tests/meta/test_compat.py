"""The package's earlier flat module names still work: ``wheelrail.roughness``,
``from wheelrail.linear import transfer_functions``, ``wheelrail.montecarlo.ensemble``... each
warns once (a DeprecationWarning naming its new home) and gives the very objects of the new
layout; every name the earlier modules and the package exported still imports.

The tables below are the earlier API as it was (the ``__all__`` of each flat module and of the
package), frozen here: they are the contract, not computed from the package.
"""

from __future__ import annotations

import importlib
import sys
import warnings

import pytest

import wheelrail
from wheelrail import _compat

#: The public names of the package's flat modules before the subpackages, each module's
#: ``__all__`` as it was (timoshenko had none): every one must still import.
OLD_MODULES: dict[str, tuple[str, ...]] = {
    "cases": (
        "CASES",
        "Case",
        "DEFAULT_FADE_IN",
        "DEFAULT_SETTLE",
        "WINDOW",
        "settled",
    ),
    "cli": (
        "add_model_options",
        "build_parser",
        "main",
        "model_from_args",
    ),
    "contact_filters": (
        "CNOSSOS_AXLE_LOADS",
        "CNOSSOS_DIAMETERS",
        "cnossos_table",
        "contact_filter",
        "hertz_semi_axes",
        "plot_filters",
    ),
    "defects": (
        "Profile",
        "dip",
        "dipped_joint",
        "step",
        "wheel_flat",
    ),
    "discrete": (
        "DEFAULT_ELEMENTS_PER_BAY",
        "DEFAULT_N_BAYS",
        "DEFAULT_STATE_SPACE_FMAX",
        "DiscreteTrack",
        "MOVING_WHEEL_ELEMENTS_PER_BAY",
        "MOVING_WHEEL_N_BAYS",
        "StateSpaceModes",
        "TrackModes",
        "ViscousDamping",
        "pinned_pinned_frequency",
        "plot_discrete_receptance",
        "plot_viscous_receptance",
        "support_resonances",
    ),
    "discrete_figures": (
        "plot_discrete_paper_case",
        "plot_smooth_rail_ripple",
        "static_deflection",
    ),
    "errors": (
        "InputError",
        "SimulationError",
        "input_error",
    ),
    "figures": (
        "FIGURES",
        "require_matplotlib",
        "wheel_figure",
        "write_figures",
    ),
    "fitting": (
        "CSV_COLUMNS",
        "FIT_METHODS",
        "FitQuality",
        "PAPER_ORDERS",
        "fit_receptance",
        "fit_track",
        "fit_track_csv",
        "read_receptance_csv",
        "write_receptance_csv",
    ),
    "flexible": (
        "COMPARED_SERIES",
        "WheelComparison",
        "compare_wheels",
    ),
    "impacts": (
        "ImpactStudy",
        "impact_study",
        "parse_speeds",
    ),
    "linear": (
        "LinearResponse",
        "LinearStateSpace",
        "creep_damping",
        "hertz_stiffness",
        "state_space",
        "transfer_functions",
    ),
    "montecarlo": (
        "BAND_OUTPUTS",
        "EnsembleResult",
        "FailedRealisation",
        "KEEPABLE",
        "STATISTICS",
        "ensemble",
        "realisation_seed",
    ),
    "moving": (
        "MOVING_FMAX",
        "contact_path",
        "free_length",
        "kernel_modes",
        "local_flexibility",
    ),
    "paper": (
        "CASES",
        "CONTACT",
        "SETTLE",
        "SPEED",
        "TABLE1",
        "TABLE2",
        "WHEEL",
    ),
    "parameters": (
        "CREEP_LAWS",
        "Contact",
        "Wheel",
        "wheel_receptances",
    ),
    "progress": ("Progress",),
    "receptance": (
        "LateralReceptances",
        "TrackParameters",
        "WEB_BENDING_FACTOR",
        "lateral_receptances",
        "plot_receptances",
        "table2_response",
        "vertical_receptance",
    ),
    "receptance_csv": (
        "CSV_COLUMNS",
        "read_receptance_csv",
        "write_receptance_csv",
    ),
    "reproduce": (
        "CASES",
        "Case",
        "DEFAULT_FADE_IN",
        "DEFAULT_SETTLE",
        "FINDINGS",
        "Finding",
        "Progress",
        "Reproduction",
        "SPECTRUM_BANDS",
        "SPECTRUM_SERIES",
        "band_spectra",
        "evaluate_findings",
        "reproduce",
        "run_cases",
        "settled",
        "write_summary",
    ),
    "roughness": (
        "CORRUGATED_140",
        "DEFAULT_SPEED",
        "ISO3095_LIMIT",
        "LineSpectrum",
        "RoughnessSpectrum",
        "from_profile",
        "generate",
        "line_amplitudes",
        "period_samples",
        "random_phases",
        "synthesise",
    ),
    "simulation": (
        "OUTPUTS",
        "STATISTICS",
        "SimulationResult",
        "simulate",
        "stable_time_step",
    ),
    "spectra": (
        "BandLevels",
        "WINDOWS",
        "band_edges",
        "band_number",
        "exact_centre",
        "fft_length",
        "nominal_centre",
        "third_octave",
    ),
    "statespace": (
        "StateSpaceModes",
        "quadratic_modes",
    ),
    "sweeps": (
        "PARAMETERS",
        "STATISTIC_UNITS",
        "SweepFailure",
        "SweepResult",
        "parse_axis",
        "point_seed",
        "sweep",
    ),
    "track": (
        "FREQUENCY_SCALE",
        "PAPER_ORDERS",
        "REALISATIONS",
        "TrackModel",
        "TransferFunction",
    ),
    "validation": (
        "InputError",
        "MAX_SPEED",
        "MIN_LOAD",
        "OFFSET_LIMIT",
        "SERVICE_SPEED",
        "boolean",
        "error",
        "finite_array",
        "instance",
        "integer",
        "load",
        "model",
        "non_negative",
        "offset",
        "one_of",
        "positive",
        "real",
        "speed",
        "stable_poles",
    ),
    "wheel_figures": (
        "comparison_figure",
        "modes_figure",
        "receptance_figure",
        "shapes_figure",
    ),
    "wheelfe": (
        "DEFAULT_DAMPING",
        "WHEEL_920",
        "WheelFE",
        "WheelSection",
        "analyse",
        "modes",
        "wheel_920_modes",
        "write_figures",
        "write_wheel_920_csv",
    ),
    "wheelmodes": (
        "CSV_COLUMNS",
        "WheelModes",
    ),
    "wheels": (
        "WHEEL_920_CSV",
        "wheel_920",
    ),
}

#: The package's ``__all__`` before the subpackages (much of it is today's too: this is the
#: frozen contract, not a copy to keep in step).
OLD_TOP_LEVEL: tuple[str, ...] = (
    "CORRUGATED_140",
    "Contact",
    "DiscreteTrack",
    "EnsembleResult",
    "FailedRealisation",
    "FitQuality",
    "ISO3095_LIMIT",
    "ImpactStudy",
    "InputError",
    "LateralReceptances",
    "Profile",
    "RoughnessSpectrum",
    "SimulationError",
    "SimulationResult",
    "StateSpaceModes",
    "SweepResult",
    "TrackModel",
    "TrackModes",
    "TrackParameters",
    "TransferFunction",
    "ViscousDamping",
    "Wheel",
    "WheelModes",
    "__version__",
    "contact_filter",
    "defects",
    "discrete",
    "ensemble",
    "fit_receptance",
    "fit_track",
    "fit_track_csv",
    "fitting",
    "generate",
    "hertz_semi_axes",
    "impact_study",
    "lateral_receptances",
    "linear",
    "paper",
    "plot_receptances",
    "receptance",
    "reproduce",
    "roughness",
    "simulate",
    "spectra",
    "stable_time_step",
    "statespace",
    "sweep",
    "third_octave",
    "validation",
    "vertical_receptance",
    "wheel_920",
    "wheel_receptances",
)


#: Names whose meaning was corrected where they stand (not moved): each warns on use and gives
#: the value of its new name.
CORRECTED = {("contact_filters", "CNOSSOS_AXLE_LOADS"): "CNOSSOS_WHEEL_LOADS"}


def _fresh(monkeypatch, old: str) -> None:
    """Forget that ``wheelrail.<old>`` was imported or warned about (in this test only)."""
    monkeypatch.setattr(_compat, "_warned", set())
    monkeypatch.delitem(sys.modules, f"wheelrail.{old}", raising=False)
    if old in vars(wheelrail):
        monkeypatch.delattr(wheelrail, old)


def _new_home(old: str, name: str):
    """The object ``name`` of ``old`` in the new layout, looked up independently of the alias."""
    if (old, name) in _compat.RENAMED:
        home, new = _compat.RENAMED[old, name]
        return getattr(importlib.import_module(f"wheelrail.{home}"), new)
    homes = _compat.MOVED.get(old, (old,))
    for home in homes:
        module = importlib.import_module(f"wheelrail.{home}")
        if name in vars(module):
            return vars(module)[name]
    raise AssertionError(f"{name} of wheelrail.{old} is in none of {homes}")


@pytest.mark.parametrize("old", sorted(_compat.MOVED))
def test_an_old_module_warns_once_and_gives_the_new_objects(old, monkeypatch):
    _fresh(monkeypatch, old)
    with pytest.warns(DeprecationWarning, match=rf"wheelrail\.{old} is deprecated") as record:
        __import__(f"wheelrail.{old}")  # as an import statement does
    module = sys.modules[f"wheelrail.{old}"]
    assert len([w for w in record if issubclass(w.category, DeprecationWarning)]) == 1
    home = _compat.MOVED[old][0]
    if not any(part.startswith("_") for part in home.split(".")):
        assert f"wheelrail.{home};" in str(record[0].message)  # names the new home
    assert record[0].filename == __file__  # at the importing line, not inside the package
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # once: importing or touching it again is silent
        assert importlib.import_module(f"wheelrail.{old}") is module
        assert getattr(wheelrail, old) is module
        for name in OLD_MODULES.get(old, ()):
            if (old, name) in CORRECTED:
                continue
            assert getattr(module, name) is _new_home(old, name), name
    for name in OLD_MODULES.get(old, ()):
        if (old, name) in CORRECTED:
            monkeypatch.setattr(wheelrail._validation, "_warned", set())
            with pytest.warns(DeprecationWarning, match=CORRECTED[old, name]):
                value = getattr(module, name)
            assert value is _new_home(old, CORRECTED[old, name])


@pytest.mark.parametrize("old", sorted(_compat.MOVED))
def test_the_package_attribute_of_an_old_module_warns_too(old, monkeypatch):
    _fresh(monkeypatch, old)
    with pytest.warns(DeprecationWarning, match=rf"wheelrail\.{old} is deprecated"):
        module = getattr(wheelrail, old)
    assert module is sys.modules[f"wheelrail.{old}"]


@pytest.mark.parametrize("old", sorted(set(OLD_MODULES) - set(_compat.MOVED)))
def test_the_modules_that_kept_their_name_keep_their_names_silently(old):
    # simulation, track, cli, paper, errors: now packages or unchanged, no warning
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        module = importlib.import_module(f"wheelrail.{old}")
        for name in OLD_MODULES[old]:
            assert hasattr(module, name), f"wheelrail.{old}.{name}"


def test_every_earlier_top_level_name_still_imports():
    new_names = set(wheelrail.__all__)
    for name in OLD_TOP_LEVEL:
        if name in _compat.MOVED:  # a module that moved: warns (tested above), still there
            continue
        assert name in new_names, name
        assert getattr(wheelrail, name) is not None


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'roughnes'"):
        wheelrail.roughnes  # noqa: B018
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("wheelrail.roughnes")


def test_an_alias_refuses_a_name_its_new_homes_do_not_have(monkeypatch):
    _fresh(monkeypatch, "roughness")
    with pytest.warns(DeprecationWarning):
        module = importlib.import_module("wheelrail.roughness")
    with pytest.raises(AttributeError, match="has no attribute 'nothing_here'"):
        module.nothing_here  # noqa: B018
