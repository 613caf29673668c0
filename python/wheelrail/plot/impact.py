"""The figures of an impact study (:meth:`wheelrail.ImpactStudy.plot_peaks` and
:meth:`~wheelrail.ImpactStudy.plot_histories`, written to a folder by :func:`write_figures`).

Examples
--------
>>> from types import SimpleNamespace
>>> import numpy as np
>>> from wheelrail.plot.impact import history_speeds
>>> study = SimpleNamespace(speeds=np.array([10.0, 20.0, 30.0, 40.0]), contact_loss_speed=20.0)
>>> [float(v) for v in history_speeds(study)]
[10.0, 20.0, 40.0]
"""

from __future__ import annotations

import os


def history_speeds(study) -> list[float]:
    """Three speeds for the time histories: the lowest, the contact-loss speed (or the middle
    one) and the highest."""
    v = study.speeds
    loss = study.contact_loss_speed
    middle = loss if loss is not None and loss not in (v[0], v[-1]) else v[v.size // 2]
    return sorted({float(v[0]), float(middle), float(v[-1])})


def write_figures(study, directory) -> None:
    """Write ``impact_peaks.png`` and ``impact_histories.png`` into ``directory``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = study.plot_peaks()
    fig.savefig(os.path.join(directory, "impact_peaks.png"), dpi=120)
    plt.close(fig)
    fig = study.plot_histories(history_speeds(study))
    fig.savefig(os.path.join(directory, "impact_histories.png"), dpi=120)
    plt.close(fig)
