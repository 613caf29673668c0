"""The Examples in the docstrings are tests: run every public module's doctests (of the installed
package, as CI runs the suite against the wheel).  A module without examples, a public function
without an example, or an example that does not produce its printed output fails."""

from __future__ import annotations

import doctest
import importlib
import inspect
import pkgutil

import numpy as np
import pytest

import wheelrail

#: Every public module of the package (the compiled _core and __main__ aside).
MODULES = sorted(m.name for m in pkgutil.iter_modules(wheelrail.__path__) if m.name[0] != "_")

#: Public functions without an example of their own, and why.
NO_EXAMPLE = {
    # writes ten PNGs from a full Reproduction (seconds of work): `wheelrail reproduce` and
    # tests/test_cli.py run it
    "figures.write_figures",
    # draws eight axes with matplotlib; tests/test_receptance.py draws them
    "receptance.plot_receptances",
    # a fully checked Table 2 transfer function: tests/test_receptance.py compares it with the
    # track model's
    "receptance.table2_response",
    # compute the whole 920 mm wheel (11 harmonics, ~10 s) and write the shipped CSV / the
    # docs' figures: tests/test_wheelfe.py regenerates harmonics and compares with the CSV
    "wheelfe.write_wheel_920_csv",
    "wheelfe.write_figures",
    # draw an FE run's modes and shapes: tests/test_wheelfe.py::test_figures_draw draws them
    "wheel_figures.modes_figure",
    "wheel_figures.shapes_figure",
    # draws a WheelComparison (eight simulations): tests/test_flexible.py draws it
    "wheel_figures.comparison_figure",
}


def test_every_module_is_listed():
    # the list is built from the package, so a new module joins by itself; this checks the
    # discovery found the modules it must
    assert {"simulation", "validation", "cli", "reproduce", "linear", "roughness"} <= set(MODULES)


@pytest.mark.parametrize("name", MODULES)
def test_doctests(name, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)  # an example that writes files writes them here
    monkeypatch.setenv("MPLBACKEND", "Agg")
    module = importlib.import_module(f"wheelrail.{name}")
    finder = doctest.DocTestFinder()
    tests = [t for t in finder.find(module, f"wheelrail.{name}") if t.examples]
    assert tests, f"wheelrail.{name} has no examples"
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
    with np.printoptions(legacy=False):
        for test in tests:
            runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.attempted > 0
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed"


@pytest.mark.parametrize("name", MODULES)
def test_public_functions_have_examples(name):
    module = importlib.import_module(f"wheelrail.{name}")
    missing = []
    for attr in getattr(module, "__all__", ()):
        obj = getattr(module, attr)
        if inspect.isfunction(obj) and obj.__module__ == module.__name__:
            if ">>>" not in (obj.__doc__ or "") and f"{name}.{attr}" not in NO_EXAMPLE:
                missing.append(attr)
    assert not missing, f"wheelrail.{name}: no Examples in {missing}"


def test_a_wrong_example_fails():
    # the runner above is not a formality: a wrong expected output is a failure
    def wrong():
        """
        >>> 1 + 1
        3
        """

    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
    for test in doctest.DocTestFinder().find(wrong, "wrong", globs={}):
        runner.run(test, out=lambda text: None)
    assert runner.summarize(verbose=False).failed == 1
