"""The figures of a Monte Carlo ensemble (:class:`wheelrail.EnsembleResult`)."""

from __future__ import annotations

import numpy as np

from .. import _validation as validation
from ._matplotlib import pyplot

__all__ = ["band_percentiles_figure"]


def band_percentiles_figure(result, outputs=None, q=(5, 50, 95), *, ax=None):
    """The percentile bands of an ensemble's band levels (Figure 11's presentation).

    One axes per output (default: all four): the range between the lowest and highest
    percentile of ``q`` shaded, each percentile a line. The levels are those of the
    ensemble's ``window`` (Hann by default, as Figure 11; the title says which).

    Parameters
    ----------
    result : EnsembleResult
        The ensemble.
    outputs : sequence of str, optional
        Outputs with band levels (keys of ``result.band_levels``; default all).
    q : sequence of float
        Percentiles, %.
    ax : matplotlib axes or array of them, optional
        One per output; default a new figure.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import wheelrail as wr
    >>> from wheelrail.plot.ensemble import band_percentiles_figure
    >>> ens = wr.ensemble(4, seed=1, duration=0.02, settle=0.005)
    >>> fig = band_percentiles_figure(ens, ["vertical_force"])
    >>> len(fig.axes)
    1
    """
    plt = pyplot()
    outputs = list(result.band_levels) if outputs is None else list(outputs)
    q = np.atleast_1d(np.asarray(q, dtype=float))
    if ax is None:
        fig, axes = plt.subplots(
            len(outputs), 1, figsize=(7, 2.6 * len(outputs)), sharex=True, squeeze=False
        )
        axes = axes[:, 0]
    else:
        axes = np.atleast_1d(ax)
        fig = axes[0].figure
        if axes.size != len(outputs):
            raise validation.error("ax", f"expected {len(outputs)} axes, got {axes.size}")
    for a, output in zip(axes, outputs):
        p = np.atleast_2d(result.band_percentiles(output, q))
        f = result.band_centres
        a.fill_between(f, p[0], p[-1], alpha=0.25, step="mid", label=f"{q[0]:g}-{q[-1]:g} %")
        for row, qq in zip(p, q):
            a.plot(f, row, drawstyle="steps-mid", lw=1.0, label=f"{qq:g} %")
        # the ensemble's references: 1 N for the forces, 1 um for the rail's displacements
        unit = "dB re 1 N" if output.endswith("_force") else "dB re 1 um"
        a.set_ylabel(f"{output}\n{unit}")
        a.set_xscale("log")
        a.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize="small")
    window = "Hann window" if result.window == "hann" else "rectangular window"
    axes[0].set_title(
        f"{int(np.count_nonzero(result.ok))} realisations, one-third-octave band levels "
        f"({window}, t >= {result.settle:g} s)"
    )
    axes[-1].set_xlabel("band centre frequency, Hz")
    return fig
