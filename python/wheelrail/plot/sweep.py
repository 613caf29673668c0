"""The figure of a parameter sweep (:class:`wheelrail.SweepResult`)."""

from __future__ import annotations

import itertools
import math

import numpy as np

from ._matplotlib import pyplot

__all__ = ["sweep_figure"]


def _label(value):
    return f"{value:g}" if isinstance(value, float) else str(value)


def sweep_figure(result, statistics=None, q=(5, 50, 95)):
    """Each statistic of a sweep against its first axis: the median over realisations as a
    line with the band between the lowest and highest percentile of ``q`` shaded; every
    combination of the other axes a line of its own.

    Parameters
    ----------
    result : SweepResult
        The sweep.
    statistics : sequence of str, optional
        Statistics to draw (default every one but ``ok``).
    q : sequence of float
        Percentiles, %: the lowest and highest bound the shaded band, the middle one the line.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import wheelrail as wr
    >>> from wheelrail.plot.sweep import sweep_figure
    >>> res = wr.sweep({"offset": [0.0, 0.01]}, 2, seed=0, duration=0.02)
    >>> fig = sweep_figure(res, ["peak_vertical_force"])
    >>> len(fig.axes)
    1
    """
    plt = pyplot()

    names = [s for s in (statistics or result.statistics) if s != "ok"]
    q = tuple(float(v) for v in np.atleast_1d(q))
    cols = 2 if len(names) > 1 else 1
    rows = math.ceil(len(names) / cols)
    fig, axs = plt.subplots(rows, cols, figsize=(6.0 * cols, 2.6 * rows), squeeze=False)
    first = result.dims[0]
    labels = result.axes[first]
    numeric = isinstance(labels[0], float)
    x = np.asarray(labels, dtype=float) if numeric else np.arange(len(labels))
    others = [d for d in result.dims[1:]]
    combos = list(itertools.product(*(range(len(result.axes[d])) for d in others)))
    for a, name in zip(axs.flat, names):
        p = result.percentiles(name, q)  # (len(q), *shape)
        p = p.reshape(len(q), len(labels), -1)
        for k, combo in enumerate(combos):
            lab = ", ".join(f"{d}={_label(result.axes[d][j])}" for d, j in zip(others, combo))
            (line,) = a.plot(x, p[len(q) // 2, :, k], marker="o", ms=3, label=lab or None)
            a.fill_between(x, p[0, :, k], p[-1, :, k], color=line.get_color(), alpha=0.2)
        unit = result._units.get(name, "")
        a.set_ylabel(f"{name}\n{unit}" if unit and unit != "1" else name, fontsize="small")
        a.grid(True, alpha=0.3)
        if not numeric:
            a.set_xticks(x)
            a.set_xticklabels([str(v) for v in labels])
    for a in list(axs.flat)[len(names) :]:
        a.set_visible(False)
    for a in axs[-1]:
        unit = result._units[first]
        a.set_xlabel(f"{first}, {unit}" if unit and unit != "1" else first)
    if combos and others:
        axs.flat[0].legend(fontsize="x-small")
    fig.suptitle(
        f"{result.n} realisations per grid point: median, {q[0]:g}-{q[-1]:g} % band",
        fontsize="medium",
    )
    fig.tight_layout()
    return fig
