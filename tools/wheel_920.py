"""Regenerate the shipped 920 mm wheel's modes (``python/wheelrail/data/wheel_920_modes.csv``)
and the figures of ``docs/wheel.md`` (needs the ``fe`` and ``plot`` extras).

Run from the repository: ``python tools/wheel_920.py [--csv PATH] [--figures DIR]``.
"""

from __future__ import annotations

import argparse
import os

from wheelrail.plot import wheel as plot_wheel
from wheelrail.wheel.section_920 import _wheel_920, wheel_920_modes


def write_wheel_920_csv(path: str | os.PathLike[str] | None = None) -> str:
    """Compute :func:`wheel_920_modes` and write it (default: the package's
    ``data/wheel_920_modes.csv``, the file :func:`wheelrail.wheel_920` loads); returns the path."""
    if path is None:
        path = os.path.join(
            os.path.dirname(__file__), "..", "python", "wheelrail", "data", "wheel_920_modes.csv"
        )
    wheel_920_modes().to_csv(path)
    return os.fspath(path)


def write_figures(out_dir: str | os.PathLike[str]) -> list[str]:
    """Draw the figures of ``docs/wheel.md`` for :data:`WHEEL_920` into ``out_dir`` (PNG; needs
    matplotlib): the section and its modes, mode shapes, and the contact receptances beside the
    rigid wheel's."""
    out = os.fspath(out_dir)
    fe = _wheel_920()
    return [
        plot_wheel.modes_figure(out, fe, "WHEEL_920"),
        plot_wheel.shapes_figure(out, fe),
        plot_wheel.receptance_figure(out, fe.modes),
    ]


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--csv", help="where to write the modes (default: the package's data file)")
    parser.add_argument("--figures", help="a folder for the figures of docs/wheel.md")
    args = parser.parse_args()
    print(write_wheel_920_csv(args.csv))
    if args.figures:
        print("\n".join(write_figures(args.figures)))
