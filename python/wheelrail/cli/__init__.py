"""The ``wheelrail`` command line: ``simulate``, ``reproduce``, ``ensemble``, ``impact`` and
``sweep``, sharing one set of model options (:func:`add_model_options`)."""

from __future__ import annotations

from ._commands import main
from ._options import add_model_options, model_from_args
from ._parser import build_parser

__all__ = ["add_model_options", "build_parser", "main", "model_from_args"]
