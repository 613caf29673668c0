"""The Examples in the docstrings are tests: run every public module's doctests (of the installed
package, as CI runs the suite against the wheel).  A module without examples, a public function
without an example, or an example that does not produce its printed output fails."""

from __future__ import annotations

import doctest
import importlib
import inspect
import os
import pkgutil

import numpy as np
import pytest

import wheelrail

#: Every module of the package (the compiled _core, __main__, the compat aliases and the
#: subpackages' re-exporting __init__ files aside), by its name under wheelrail.
MODULES = sorted(
    m.name[len("wheelrail.") :]
    for m in pkgutil.walk_packages(wheelrail.__path__, "wheelrail.")
    if not m.ispkg and m.name.rpartition(".")[2] not in ("_core", "__main__", "_compat")
)

#: The public ones: no part of the name private.  Each must carry examples.
PUBLIC = [name for name in MODULES if not any(part.startswith("_") for part in name.split("."))]


def _has_examples(name: str) -> bool:
    path = os.path.join(os.path.dirname(wheelrail.__file__), *name.split(".")) + ".py"
    with open(path, encoding="utf-8") as handle:
        return ">>>" in handle.read()


#: The modules whose examples run: every public one, and the private ones that have examples.
DOCTESTED = [name for name in MODULES if name in PUBLIC or _has_examples(name)]

#: Public functions without an example of their own, and why.
NO_EXAMPLE = {
    # writes ten PNGs from a full Reproduction (seconds of work): `wheelrail reproduce` and
    # tests/cli/test_cli.py run it
    "plot.paper.write_figures",
    # draws eight axes with matplotlib; tests/track/test_receptance.py draws them
    "plot.receptance.plot_receptances",
    # a fully checked Table 2 transfer function: tests/track/test_receptance.py compares it with the
    # track model's
    "track.receptance.table2_response",
    # draw an FE run's modes and shapes: tests/wheel/test_wheelfe.py::test_figures_draw draws them
    "plot.wheel.modes_figure",
    "plot.wheel.shapes_figure",
    # draws a WheelComparison (eight simulations): tests/wheel/test_flexible.py draws it
    "plot.wheel.comparison_figure",
    # compute the whole 920 mm wheel (11 harmonics, ~10 s) and write the shipped CSV / draw the
    # docs' figures (tools/wheel_920.py): tests/wheel/test_wheelfe.py recomputes harmonics 0, 2 and
    # 5 and compares them with the CSV, and draws an FE run's figures
    "wheel.section_920.write_wheel_920_csv",
    "plot.wheel.wheel_920_figures",
}


def test_every_module_is_listed():
    # the list is built from the package, so a new module joins by itself; this checks the
    # discovery found the modules it must
    assert {
        "simulation.run",
        "_validation",
        "cli._commands",
        "studies.reproduction",
        "analysis.linear",
        "excitation.roughness",
    } <= set(MODULES)


@pytest.mark.parametrize("name", DOCTESTED)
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


@pytest.mark.parametrize("name", PUBLIC)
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
