"""The package's earlier flat module names, kept importable: ``wheelrail.studies.montecarlo``,
``from wheelrail.excitation.roughness import generate`` and the like still work, each old name
warning once
(a :class:`DeprecationWarning` naming its new home) and then looking its attributes up in the
modules that now hold them.

A meta-path finder answers ``import wheelrail.<old>``; :func:`old_module` serves the package
attribute ``wheelrail.<old>``.  Both give the same alias module.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import os
import sys
import types
import warnings
from typing import Any

#: Each earlier module -> the modules that hold its names now (the first is its main home).
MOVED: dict[str, tuple[str, ...]] = {
    "cases": ("simulation.cases",),
    "contact_filters": ("excitation.contact_filters", "plot.contact_filter"),
    "defects": ("excitation.defects",),
    "discrete": ("track.discrete", "track.discrete_modes", "plot.discrete"),
    "discrete_figures": ("plot.discrete",),
    "figures": ("plot.paper", "plot._matplotlib", "plot.wheel"),
    "fitting": ("track.fitting", "track.receptance_csv"),
    "flexible": ("studies.wheel_comparison",),
    "impacts": ("studies.impacts", "plot.impact", "cli._options"),
    "linear": ("analysis.linear",),
    "montecarlo": ("studies.montecarlo", "studies.ensemble_result", "_parallel"),
    "moving": ("track.moving",),
    "parameters": ("wheel.parameters", "contact", "wheel.receptance"),
    "progress": ("_parallel",),
    "receptance": ("track.receptance", "plot.receptance"),
    "receptance_csv": ("track.receptance_csv",),
    "reproduce": ("studies.reproduction", "studies.findings", "simulation.cases"),
    "roughness": ("excitation.roughness", "excitation.synthesis"),
    "spectra": ("analysis.spectra", "_bands"),
    "statespace": ("track.statespace",),
    "sweeps": ("studies.sweeps", "studies.sweep_result", "_parallel"),
    "timoshenko": ("track._timoshenko",),
    "validation": ("_validation", "simulation._checks"),
    "wheel_figures": ("plot.wheel",),
    "wheelfe": ("wheel.fe", "wheel._mesh", "wheel.section_920"),
    "wheelmodes": ("wheel.modes",),
    "wheels": ("wheel.shipped",),
}

#: Names that moved under another name: (old module, old name) -> (new home, new name).
RENAMED: dict[tuple[str, str], tuple[str, str]] = {
    ("wheelfe", "write_figures"): ("plot.wheel", "wheel_920_figures"),
}

_PACKAGE = __name__.rpartition(".")[0]
_warned: set[str] = set()


def _warn(old: str) -> None:
    """Warn once about ``old``, at the first frame outside the package and the import system
    (the user's import or attribute access)."""
    if old in _warned:
        return
    _warned.add(old)
    package = os.path.dirname(os.path.abspath(__file__)) + os.sep
    level = 2  # stacklevel 2: _warn's caller
    frame: types.FrameType | None = sys._getframe(1)
    while frame is not None:
        name = frame.f_code.co_filename
        if name.startswith("<frozen importlib"):
            pass  # (warnings.warn skips the import system's frames itself)
        elif os.path.abspath(name).startswith(package):
            level += 1
        else:
            break
        frame = frame.f_back
    home = MOVED[old][0]
    if any(part.startswith("_") for part in home.split(".")):  # a private module now
        where = f"its public names are {_PACKAGE}'s own"
    else:
        where = f"its names moved to {_PACKAGE}.{home}; import them from there or from {_PACKAGE}"
    warnings.warn(
        f"{_PACKAGE}.{old} is deprecated: {where} (docs/modules.md maps every earlier module)",
        DeprecationWarning,
        stacklevel=level,
    )


class _Alias(types.ModuleType):
    """An earlier module: its attributes are looked up in the modules that hold them now."""

    _homes: tuple[str, ...]

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__"):
            raise AttributeError(name)
        old = self.__name__.rpartition(".")[2]
        if (old, name) in RENAMED:
            home, new = RENAMED[old, name]
            return getattr(importlib.import_module(f"{_PACKAGE}.{home}"), new)
        for home in self._homes:
            module = importlib.import_module(f"{_PACKAGE}.{home}")
            if hasattr(module, name):
                return getattr(module, name)
        raise AttributeError(f"module {self.__name__!r} has no attribute {name!r}")

    def __dir__(self) -> list[str]:
        names: set[str] = set()
        for home in self._homes:
            names.update(dir(importlib.import_module(f"{_PACKAGE}.{home}")))
        return sorted(names)


def _alias(old: str) -> _Alias:
    full = f"{_PACKAGE}.{old}"
    module = sys.modules.get(full)
    if not isinstance(module, _Alias):
        module = _Alias(full, f"Deprecated alias of {_PACKAGE}.{MOVED[old][0]}.")
        module._homes = MOVED[old]
        module.__package__ = _PACKAGE
        sys.modules[full] = module
    return module


class _Finder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """``import wheelrail.<old>``: the alias module, with its warning."""

    def find_spec(self, fullname: str, path: Any = None, target: Any = None):
        package, _, old = fullname.rpartition(".")
        if package != _PACKAGE or old not in MOVED:
            return None
        return importlib.machinery.ModuleSpec(fullname, self)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> types.ModuleType:
        old = spec.name.rpartition(".")[2]
        _warn(old)
        return _alias(old)

    def exec_module(self, module: types.ModuleType) -> None:
        return None


def install() -> None:
    """Put the finder on :data:`sys.meta_path` (once)."""
    if not any(isinstance(f, _Finder) for f in sys.meta_path):
        sys.meta_path.append(_Finder())


def old_module(name: str) -> types.ModuleType:
    """The package attribute ``wheelrail.<name>`` of an earlier module (warns once)."""
    _warn(name)
    return _alias(name)
