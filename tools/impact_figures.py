"""Regenerate the figures of ``docs/impacts.md`` (needs the ``plot`` extra).

Run from the repository: ``python tools/impact_figures.py [DIR]`` (default ``docs/figures``).
"""

from __future__ import annotations

import os
import sys

import numpy as np

from wheelrail.cli._options import parse_speeds
from wheelrail.excitation.defects import DEFAULT_WHEEL_RADIUS, wheel_flat
from wheelrail.plot.contact_filter import plot_filters
from wheelrail.plot.impact import history_speeds
from wheelrail.studies import impact_study


def write_doc_figures(directory):
    """The figures of ``docs/impacts.md``, written into ``directory`` (needs matplotlib).

    ``impacts_trajectory.png`` (profiles and trajectories of a new and a rounded flat),
    ``impacts_flat50_peaks.png`` and ``impacts_flat50_histories.png`` (the 50 mm new flat at
    10-200 km/h, W = 100 kN, offset 10 mm), ``impacts_offset.png`` (peak forces against speed for
    offsets 0-30 mm) and ``contact_filter.png``
    (:func:`wheelrail.plot.contact_filter.plot_filters`).
    Returns the 50 mm flat's study.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(directory, exist_ok=True)

    def save(fig, name):
        fig.savefig(os.path.join(directory, name), dpi=110)
        plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), constrained_layout=True)
    for ax, flat in zip(axes, (wheel_flat(0.05), wheel_flat(0.1, shape="rounded"))):
        w = flat.trajectory(DEFAULT_WHEEL_RADIUS)
        keep = np.abs(flat.x) < 0.08
        ax.plot(flat.x[keep] * 1e3, flat.z[keep] * 1e3, label="profile z")
        ax.plot(w.x[keep] * 1e3, w.z[keep] * 1e3, "--", label="trajectory w (R = 0.46 m)")
        ax.invert_yaxis()
        ax.set_xlabel("x, mm")
        ax.set_ylabel("dip, mm (down)")
        ax.set_title(flat.name, fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    save(fig, "impacts_trajectory.png")

    study = impact_study(wheel_flat(0.05), parse_speeds("10:200:10"))
    save(study.plot_peaks(), "impacts_flat50_peaks.png")
    save(study.plot_histories(history_speeds(study)), "impacts_flat50_histories.png")

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), constrained_layout=True)
    for offset in (0.0, 0.01, 0.02, 0.03):
        s = study if offset == 0.01 else impact_study(wheel_flat(0.05), study.speeds, offset=offset)
        label = f"offset {offset * 1e3:g} mm"
        axes[0].plot(s.speeds * 3.6, s.peak_vertical_force / 1e3, "o-", ms=3, label=label)
        axes[1].plot(s.speeds * 3.6, s.peak_lateral_force / 1e3, "o-", ms=3, label=label)
    axes[0].set_ylabel("peak $f_v$, kN")
    axes[1].set_ylabel("peak $|f_l|$, kN")
    for ax in axes:
        ax.set_xlabel("speed, km/h")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("50 mm new flat, W = 100 kN: the offset couples the impact into f_l", fontsize=10)
    save(fig, "impacts_offset.png")

    save(plot_filters(), "contact_filter.png")
    return study


if __name__ == "__main__":
    write_doc_figures(sys.argv[1] if len(sys.argv) > 1 else os.path.join("docs", "figures"))
