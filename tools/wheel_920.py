"""Regenerate the shipped 920 mm wheel's modes (``python/wheelrail/data/wheel_920_modes.csv``)
and the figures of ``docs/wheel.md`` (needs the ``fe`` and ``plot`` extras).

Run from the repository: ``python tools/wheel_920.py [--csv PATH] [--figures DIR]``.
"""

from __future__ import annotations

import argparse
import os

from wheelrail.plot.wheel import wheel_920_figures
from wheelrail.wheel.section_920 import write_wheel_920_csv

if __name__ == "__main__":
    here = os.path.dirname(os.path.abspath(__file__))
    default = os.path.join(here, "..", "python", "wheelrail", "data", "wheel_920_modes.csv")
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--csv", default=default, help="where to write the modes")
    parser.add_argument("--figures", help="a folder for the figures of docs/wheel.md")
    args = parser.parse_args()
    print(write_wheel_920_csv(args.csv))
    if args.figures:
        print("\n".join(wheel_920_figures(args.figures)))
