"""The ``wheelrail`` command line: ``reproduce``, ``simulate``, ``ensemble``, ``impact``, ``sweep``.

``wheelrail reproduce --out DIR`` runs the paper's section 5 cases and writes figures, results and
the findings table (:mod:`wheelrail.reproduce`); ``wheelrail simulate`` runs one case; ``wheelrail
ensemble`` runs a Monte Carlo ensemble (:func:`wheelrail.ensemble`); ``wheelrail impact`` runs one
defect at many speeds (:func:`wheelrail.impact_study`); ``wheelrail sweep`` runs ensembles over a
grid of model parameters (:func:`wheelrail.sweep`). They share one set of model options, built
by :func:`add_model_options` and read back by :func:`model_from_args` (the same names, defaults and
checks everywhere; ``reproduce`` takes the speed, wheel, contact and track options, its offsets,
loads and lateral switch being the paper's cases; ``impact`` takes everything but the speed, which
it sweeps). Bad arguments end with a message naming the parameter and exit code 2, never a
traceback; a numerical failure (:class:`wheelrail.SimulationError`) exits with 1. Commands show
progress on stderr (``--quiet`` silences it); the library functions they call are silent.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from dataclasses import fields
from typing import Any

import numpy as np

from . import validation
from ._core import InputError, SimulationError, __version__
from .paper import SETTLE, SPEED
from .parameters import CREEP_LAWS, Contact, Wheel
from .track import REALISATIONS
from .wheelmodes import WheelModes

__all__ = ["main", "build_parser", "add_model_options", "model_from_args"]

#: Help for each Wheel / Contact field on the command line (option = field with "-" for "_").
_WHEEL_HELP = {
    "vertical_mass": "M_wx, unsprung wheel mass in the vertical direction, kg, eq. (5)",
    "lateral_mass": "M_wy, effective lateral wheel mass, kg, eq. (6)",
}
_CONTACT_HELP = {
    "hertz_constant": "C_H, Hertz constant, N/m^1.5, eq. (7)",
    "youngs_modulus": "E of wheel and rail, Pa, eq. (12)-(13)",
    "poisson_ratio": "nu, for --creep-law hertz, eq. (12)",
    "head_height": "h, rail head height, m, eq. (9)-(10)",
    "small_mass": "m, the small mass between contact spring and creep damper, kg, eq. (8d)",
    "lateral_stiffness_ratio": "k_T / k_H, lateral contact spring over vertical, eq. (11)",
    "creep_law": "creep damper law: simplified = eq. (13), hertz = eq. (12)",
    "creep_coefficient": "C22, Kalker's lateral creepage coefficient, for --creep-law hertz",
    "wheel_radius": "r_w, wheel radius for the hertz creep law, m",
}


def _seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer, got {value}")
    return value


def _count(text: str) -> int:
    """A positive integer."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


def _number(text: str) -> float:
    """A finite float (argparse's float accepts 'nan' and 'inf')."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def _pair(text: str) -> tuple[float, float]:
    """Two finite numbers, ``A,B``."""
    parts = text.split(",")
    if len(parts) != 2:
        raise argparse.ArgumentTypeError(f"expected two numbers A,B, got {text!r}")
    a, b = (_number(p) for p in parts)
    return a, b


def _on_off(text: str) -> bool:
    t = text.strip().lower()
    if t in ("on", "true", "yes", "1"):
        return True
    if t in ("off", "false", "no", "0"):
        return False
    raise argparse.ArgumentTypeError(f"expected on or off, got {text!r}")


def _add_wheel_mode_options(p) -> None:
    """``--wheel-modes FILE`` and ``--wheel-rotation`` (the flexible wheel, docs/wheel.md)."""
    p.add_argument(
        "--wheel-modes", metavar="FILE", default=None,
        help="wheel modes at the contact point, CSV (WheelModes.from_csv layout; default: the "
        "paper's rigid wheel)",
    )  # fmt: skip
    p.add_argument(
        "--wheel-rotation", action="store_true",
        help="split the modes with nodal diameters for the rolling wheel (WheelModes.rotating)",
    )  # fmt: skip


def _add_common_run_options(p: argparse.ArgumentParser, *, duration: float, seed: int) -> None:
    p.add_argument(
        "--seed", type=_seed, default=seed, help="roughness seed (default: %(default)s)"
    )  # fmt: skip
    p.add_argument("--dt", type=_number, default=2e-6, help="time step, s (default: %(default)g)")
    p.add_argument(
        "--duration", type=_number, default=duration,
        help="simulated time per run, s (default: %(default)g)",
    )  # fmt: skip
    p.add_argument(
        "--spectrum", metavar="FILE", default=None,
        help="one-third-octave roughness spectrum CSV (RoughnessSpectrum.from_csv layout; "
        "default: the shipped CORRUGATED_140, representative, not the paper's data)",
    )  # fmt: skip


class _Axis(argparse.Action):
    """Keep an option's text as a grid axis, in the order the axes were given (``--grid
    NAME=VALUES`` and, for ``sweep``, ``--load``, ``--offset``, ``--speed``, ``--lateral``)."""

    def __call__(self, parser, namespace, values, option_string=None):
        if self.dest == "grid":
            name, sep, text = str(values).partition("=")
            if not sep or not name.strip():
                raise argparse.ArgumentError(self, f"expected NAME=VALUES, got {values!r}")
            name = name.strip()
        else:
            name, text = self.dest, str(values)
            setattr(namespace, self.dest, text)
        axes = list(getattr(namespace, "axes", None) or [])
        axes.append((name, text))
        namespace.axes = axes


def add_model_options(
    p: argparse.ArgumentParser,
    *,
    case: bool = True,
    speed: bool = True,
    axes: bool = False,
    sleepers: bool = False,
) -> None:
    """Add the model options shared by every command to ``p``.

    ``case=True`` adds the operating point (``--load``, ``--offset``, ``--lateral on|off`` and
    its shorthand ``--no-lateral``); every command gets ``--speed``, one option per
    :class:`~wheelrail.Wheel` and :class:`~wheelrail.Contact` field (``--vertical-mass``,
    ``--small-mass``, ...) and the track (``--track FILE``, ``--realisation``).  Numbers must be
    finite (``nan`` and ``inf`` are refused by the parser); the model's own checks are
    :mod:`wheelrail.validation`'s, as for the library.  ``axes=True`` (``wheelrail sweep``) makes
    ``--load``, ``--offset``, ``--speed`` and ``--lateral`` take a grid axis (``START:STOP:STEP``
    or a comma list, :func:`wheelrail.sweeps.parse_axis`), collected in order in ``args.axes``.
    ``sleepers=True`` (the commands that take a :class:`~wheelrail.DiscreteTrack`) adds
    ``--sleepers N_BAYS``, ``--end-bays`` and ``--position``.

    Examples
    --------
    >>> import argparse
    >>> p = argparse.ArgumentParser()
    >>> add_model_options(p)
    >>> model = model_from_args(p.parse_args(["--offset", "0.03", "--no-lateral"]))
    >>> model["offset"], model["lateral"], model["wheel"].vertical_mass
    (0.03, False, 595.0)
    """
    g = p.add_argument_group("case")
    number: dict = {"action": _Axis} if axes else {"type": _number}
    sweeps = " (or an axis: START:STOP:STEP or A,B,...)" if axes else ""
    if case:
        g.add_argument(
            "--load", **number, default=100e3,
            help=f"W, static load, N (default: 100e3){sweeps}",
        )  # fmt: skip
        g.add_argument(
            "--offset", **number, default=0.010,
            help="delta, contact offset from the rail centre line, m, on the rail head: "
            f"|delta| <= {validation.OFFSET_LIMIT:.4f} (default: 0.01){sweeps}",
        )  # fmt: skip
        lat = g.add_mutually_exclusive_group()
        lat.add_argument(
            "--lateral", **({"action": _Axis} if axes else {"type": _on_off}), default=True,
            metavar="{on,off}",
            help="lateral interaction on or off (off: the paper's Figure 12 case; default: "
            f"on){' (or the axis on,off)' if axes else ''}",
        )  # fmt: skip
        lat.add_argument(
            "--no-lateral", dest="lateral", action="store_false",
            help="the same as --lateral off",
        )  # fmt: skip
    if speed:
        g.add_argument(
        "--speed", **number, default=SPEED,
        help=f"V, train speed, m/s (default: {SPEED:.2f} = 140 km/h; at most the rail speed "
        f"record, {validation.MAX_SPEED:.1f}); shifts the roughness bands too{sweeps}",
    )  # fmt: skip
    w = p.add_argument_group("wheel")
    for f in fields(Wheel):
        if f.name not in _WHEEL_HELP:  # the modes have their own options
            continue
        w.add_argument(
            f"--{f.name.replace('_', '-')}", type=_number, default=f.default,
            help=f"{_WHEEL_HELP[f.name]} (default: {f.default:g})",
        )  # fmt: skip
    _add_wheel_mode_options(w)
    c = p.add_argument_group("contact")
    for f in fields(Contact):
        option = f"--{f.name.replace('_', '-')}"
        if f.name == "creep_law":
            c.add_argument(
                option, choices=CREEP_LAWS, default=f.default,
                help=f"{_CONTACT_HELP[f.name]} (default: {f.default})",
            )  # fmt: skip
        else:
            c.add_argument(
                option, type=_number, default=f.default,
                help=f"{_CONTACT_HELP[f.name]} (default: {f.default:g})",
            )  # fmt: skip
    t = p.add_argument_group("track")
    t.add_argument(
        "--track", metavar="FILE", default=None,
        help="receptance CSV (wheelrail.fitting.fit_track_csv layout) to fit the track model "
        "to, with the paper's orders (default: the paper's Table 2 models)",
    )  # fmt: skip
    t.add_argument(
        "--realisation", choices=REALISATIONS, default="modal",
        help="time-domain realisation of the track transfer functions (default: modal); "
        "the number of roughness realisations is -n",
    )  # fmt: skip
    if not sleepers:
        return
    t.add_argument(
        "--sleepers", metavar="N_BAYS", type=int, default=None,
        help="the rail on N_BAYS bays of discrete sleepers (DiscreteTrack.for_moving_wheel: "
        "Table 1 per support, 12 elements per bay; 41 is its default), the contact moving over "
        "it (docs/discrete.md)",
    )  # fmt: skip
    t.add_argument(
        "--end-bays", metavar="N", type=int, default=None,
        help="with --sleepers: bays of absorbing end zone at each end (default: "
        "DiscreteTrack's, 10)",
    )  # fmt: skip
    t.add_argument(
        "--position", metavar="X", type=float, default=None,
        help="with --sleepers: where the contact starts, a fraction of the central bay from a "
        "sleeper (default 0: above a sleeper)",
    )  # fmt: skip


def model_from_args(args: argparse.Namespace) -> dict:
    """The model keyword arguments of :func:`wheelrail.simulate` from the options of
    :func:`add_model_options`: ``speed``, ``track``, ``wheel``, ``contact`` and, where the
    command has them, ``load``, ``offset`` and ``lateral``; with ``--sleepers``, ``position``
    too (``--position`` or ``--end-bays`` without ``--sleepers`` is an error naming it).

    Examples
    --------
    >>> args = build_parser().parse_args(["reproduce", "--out", "o", "--small-mass", "2"])
    >>> sorted(model_from_args(args)), model_from_args(args)["contact"].small_mass
    (['contact', 'speed', 'track', 'wheel'], 2.0)
    """
    from .track import TrackModel

    track: Any
    sleepers = getattr(args, "sleepers", None)
    if sleepers is None:
        for name in ("position", "end_bays"):
            if getattr(args, name, None) is not None:
                flag = "--" + name.replace("_", "-")
                raise validation.error(
                    name, f"{flag} applies to --sleepers only, got {flag} {getattr(args, name)}"
                )
    if sleepers is not None:
        from .discrete import DiscreteTrack

        if args.track is not None:
            raise validation.error(
                "sleepers", f"and --track are two tracks: give one, got --track {args.track}"
            )
        end = {} if args.end_bays is None else {"end_bays": args.end_bays}
        track = DiscreteTrack.for_moving_wheel(n_bays=sleepers, **end)
    elif args.track is None:
        track = TrackModel.paper(realisation=args.realisation)
    else:
        from .fitting import fit_track_csv

        track = _read_file("track", fit_track_csv, args.track, realisation=args.realisation)
    model = {
        "track": track,
        "wheel": Wheel(
            **{name: getattr(args, name) for name in _WHEEL_HELP},
            modes=None
            if args.wheel_modes is None
            else _read_file("wheel_modes", WheelModes.from_csv, args.wheel_modes),
            rotation=args.wheel_rotation,
        ),
        "contact": Contact(**{f.name: getattr(args, f.name) for f in fields(Contact)}),
    }
    for name in ("speed", "load", "offset", "lateral"):
        if hasattr(args, name):
            model[name] = getattr(args, name)
    if sleepers is not None:
        model["position"] = 0.0 if args.position is None else args.position
    return model


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``wheelrail`` (for documentation and tests).

    Examples
    --------
    >>> args = build_parser().parse_args(["ensemble", "--out", "runs", "--no-lateral"])
    >>> args.command, args.lateral, args.realisations
    ('ensemble', False, 1000)
    """
    parser = argparse.ArgumentParser(
        prog="wheelrail",
        description="Non-linear coupled vertical/lateral wheel/rail interaction "
        "(Wu & Thompson 2002).",
        # No abbreviated options: '--n' or '--realis' would silently mean whichever option the
        # prefix matches today and break in scripts when an option is added.
        allow_abbrev=False,
    )
    parser.add_argument("--version", action="version", version=f"wheelrail {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    # ---------------------------------------------------------------------------- reproduce
    rep = sub.add_parser(
        "reproduce",
        allow_abbrev=False,
        usage="%(prog)s --out DIR [options]",
        help="run the paper's four cases, write Figures 2-12, results and the findings table",
        description="Run the paper's section 5 cases, (delta, W) = (10 mm, 100 kN), (30 mm, "
        "100 kN), (10 mm, 50 kN) and (30 mm, 100 kN) with the lateral force off, under one "
        "roughness series; write PNG figures 2-5, 7-12, case_*.npz and summary.md/json with "
        "findings a-i of the paper evaluated from the data (PASS/FAIL).  Figures need "
        "matplotlib: pip install 'wheelrail[plot]'.",
    )
    rep.add_argument("--out", required=True, metavar="DIR", help="output directory (created)")
    _add_common_run_options(rep, duration=0.11, seed=1)
    rep.add_argument(
        "--settle", type=_number, default=None, metavar="T",
        help="start-up time excluded from statistics and spectra, s (default: 0.01)",
    )  # fmt: skip
    rep.add_argument(
        "--fade-in", type=_number, default=None, metavar="T",
        help="raised-cosine fade-in of the roughness, s (default: 0.005)",
    )  # fmt: skip
    rep.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    rep.add_argument(
        "--wheel", choices=("rigid", "flexible"), default="rigid",
        help="flexible: also run the four cases with the modes of the representative 920 mm "
        "wheel (wheelrail.wheel_920; or those of --wheel-modes) beside the rigid wheel on the "
        "same roughness and report "
        "how they change f_v, f_l and y_r (wheel_comparison.md, wheel_flexible_spectra.png)",
    )  # fmt: skip
    rep.add_argument("--quiet", action="store_true", help="no progress on stderr")
    add_model_options(rep, case=False)

    # ----------------------------------------------------------------------------- simulate
    sim = sub.add_parser(
        "simulate",
        allow_abbrev=False,
        usage="%(prog)s [options]   (see --help for the model parameters)",
        help="simulate one case and print peak forces and contact statistics",
        description="Simulate one case under a random roughness from a one-third-octave "
        "spectrum and print peak forces and contact statistics; every model parameter is an "
        "option (defaults: the paper's values).",
    )
    add_model_options(sim, sleepers=True)
    _add_common_run_options(sim, duration=0.11, seed=1)
    r = sim.add_argument_group("roughness")
    r.add_argument(
        "--fade-in", type=_number, default=0.0, metavar="T",
        help="raised-cosine fade-in of the roughness, s (default: 0, none)",
    )  # fmt: skip
    r.add_argument(
        "--bandwidth", type=_number, default=5.0,
        help="narrow-band line spacing, Hz (default: 5, the paper's)",
    )  # fmt: skip
    r.add_argument(
        "--cutoff", type=_number, default=50.0,
        help="lines below this frequency are zero, Hz (default: 50, the paper's)",
    )  # fmt: skip
    o = sim.add_argument_group("output")
    o.add_argument("--out", metavar="FILE", default=None, help="write the results to this .npz")
    o.add_argument(
        "--outputs", metavar="NAMES", default=None,
        help="comma-separated series to keep in the .npz, e.g. vertical_force,lateral_force "
        "(default: all; time, roughness and in_contact always)",
    )  # fmt: skip
    o.add_argument(
        "--every", type=_count, default=1, metavar="K",
        help="keep every K-th sample of the series (default: 1); statistics use every step",
    )  # fmt: skip

    # ----------------------------------------------------------------------------- ensemble
    ens = sub.add_parser(
        "ensemble",
        allow_abbrev=False,
        usage="%(prog)s --out DIR [options]   (see --help for the model parameters)",
        help="Monte Carlo ensemble of random roughness realisations",
        description="Run N random-phase roughness realisations of the wheel/rail model and "
        "write their statistics (peak forces, loss of contact, one-third-octave band levels) "
        "to DIR: statistics.csv, ensemble.npz, failed.csv, summary.txt (and, with --plot, "
        "band_percentiles.png).",
    )
    ens.add_argument(
        "-n", "--realisations", type=_count, default=1000, help="realisations (default: 1000)"
    )  # fmt: skip
    ens.add_argument("--out", required=True, metavar="DIR", help="output directory (created)")
    add_model_options(ens, sleepers=True)
    _add_common_run_options(ens, duration=0.11, seed=0)
    e = ens.add_argument_group("ensemble")
    e.add_argument(
        "--settle", type=_number, default=SETTLE, metavar="T",
        help=f"start of the statistics window, s (default: {SETTLE:g})",
    )  # fmt: skip
    e.add_argument("--workers", type=_count, help="threads (default: all cores)")
    e.add_argument("--chunk", type=_count, help="realisations per chunk (a progress step)")
    e.add_argument("--plot", action="store_true", help="also write band_percentiles.png")
    e.add_argument("--quiet", action="store_true", help="no progress bar on stderr")
    # ------------------------------------------------------------------------------- impact
    imp = sub.add_parser(
        "impact",
        allow_abbrev=False,
        usage="%(prog)s (--flat L | --dip D,L | --step H | --profile CSV) --out DIR [options]",
        help="impact study of a wheel flat or rail defect over a range of speeds",
        description="Run one defect (driven through its wheel-centre trajectory) at many speeds "
        "and write the table of peak forces, loss of contact and rail displacements "
        "(impact_study.csv, summary.txt) and figures (impact_peaks.png, impact_histories.png; "
        "they need matplotlib: pip install 'wheelrail[plot]').",
    )
    d = imp.add_argument_group("defect (one of)")
    x = d.add_mutually_exclusive_group(required=True)
    x.add_argument("--flat", type=_number, metavar="L", help="wheel flat of length L, m")
    x.add_argument("--dip", type=_pair, metavar="D,L", help="rail cosine dip: depth,length, m")
    x.add_argument("--step", type=_number, metavar="H", help="rail joint step, m (+ up, - down)")
    x.add_argument("--profile", metavar="CSV", help="a measured profile (Profile.from_csv)")
    d.add_argument(
        "--shape", choices=("new", "rounded"), default="new", help="wheel flat shape (default: new)"
    )  # fmt: skip
    d.add_argument(
        "--depth", type=_number, default=None, help="rounded flat depth, m (default: L^2/16R)"
    )  # fmt: skip
    d.add_argument(
        "--flat-radius", type=_number, default=None,
        help="R of the wheel for the flat and the trajectory, m (default: a --profile's own "
        "period / 2 pi, else 0.46)",
    )  # fmt: skip
    d.add_argument(
        "--raw", action="store_true", help="drive the contact with the raw profile, not its "
        "wheel-centre trajectory",
    )  # fmt: skip
    r = imp.add_argument_group("run")
    r.add_argument(
        "--speeds", default="10:200:10",
        help="km/h: START:STOP:STEP (inclusive) or a comma list (default: 10:200:10)",
    )  # fmt: skip
    r.add_argument("--dt", type=_number, default=1e-6, help="time step, s (default: 1e-6)")
    r.add_argument("--workers", type=_count, default=None, help="threads (default: all cores)")
    imp.add_argument("--out", required=True, metavar="DIR", help="output directory (created)")
    imp.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    add_model_options(imp, speed=False)
    # -------------------------------------------------------------------------------- sweep
    swp = sub.add_parser(
        "sweep",
        allow_abbrev=False,
        usage="%(prog)s --offset A,B|START:STOP:STEP [--load ...] [--grid NAME=VALUES] "
        "--out DIR [options]",
        help="parameter sweep: Monte Carlo ensembles over a grid of model parameters",
        description="Run N random roughness realisations at every point of a grid of model "
        "parameters (wheelrail.sweep) and write the dataset to DIR (sweep.nc, netCDF through "
        "xarray, or sweep.csv without it), failed.csv, summary.txt and sweep.png (each "
        "statistic against the first axis: median and 5-95 % band over the realisations; "
        "the other axes as separate lines). An axis is START:STOP:STEP (STOP included) or a "
        "comma list; --load, --offset, --speed and --lateral take one, --grid any other "
        "(contact.small_mass=0.5,1,2; wheel.vertical_mass=500,600). An option with one value "
        "fixes the parameter. The axes are in the order given.",
    )
    swp.add_argument(
        "-n", "--realisations", type=_count, default=20,
        help="realisations per grid point (default: 20)",
    )  # fmt: skip
    swp.add_argument("--out", required=True, metavar="DIR", help="output directory (created)")
    swp.add_argument(
        "--grid", action=_Axis, metavar="NAME=VALUES", default=None,
        help="an axis of any wheel.<field> or contact.<field> (or offset, load, speed, "
        "lateral); repeatable",
    )  # fmt: skip
    add_model_options(swp, axes=True, sleepers=True)
    _add_common_run_options(swp, duration=0.11, seed=0)
    e = swp.add_argument_group("sweep")
    e.add_argument(
        "--settle", type=_number, default=None, metavar="T",
        help="start of the statistics window, s (default: the ensemble's, 0.01)",
    )  # fmt: skip
    e.add_argument(
        "--streams", choices=("point", "common"), default="point",
        help="seeds: each grid point its own (point, default) or the same phases at every "
        "point (common random numbers)",
    )  # fmt: skip
    e.add_argument("--workers", type=_count, help="threads (default: all cores)")
    e.add_argument("--no-figures", action="store_true", help="skip sweep.png")
    e.add_argument("--quiet", action="store_true", help="no progress on stderr")
    parser.set_defaults(
        _commands={"reproduce": rep, "simulate": sim, "ensemble": ens, "impact": imp, "sweep": swp}
    )
    return parser


def _named(parser: argparse.ArgumentParser, exc: InputError) -> str:
    """Prefix a package error message with the command-line option it is about, if any.

    The package names its parameters (``exc.parameter``: ``load``, ``contact.small_mass``,
    ``dt``); on the command line the user typed ``--load`` or ``--small-mass``.
    """
    message = str(exc)
    if exc.parameter is None:
        return message
    dest = exc.parameter.split(".", 1)[-1]
    options = {a.dest for a in parser._actions}  # argparse has no public list
    if dest in options:
        return f"argument --{dest.replace('_', '-')}: {message}"
    return message


def _read_file(dest: str, reader, path, **options):
    """``reader(path, **options)``, a file reader's ``path`` error renamed ``dest`` (the option's
    name: ``wheel_modes`` for ``--wheel-modes``), so that the message names the option typed."""
    try:
        return reader(path, **options)
    except InputError as exc:
        if exc.parameter != "path":
            raise
        raise validation.error(dest, exc.reason or str(exc)) from None


def _output_directory(path) -> None:
    parent = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(parent):
        raise validation.error("out", f"the directory does not exist, got {parent!r}")


def _read_spectrum(path):
    from .roughness import CORRUGATED_140, RoughnessSpectrum

    if path is None:
        return CORRUGATED_140, "CORRUGATED_140"
    spectrum = _read_file("spectrum", RoughnessSpectrum.from_csv, path)
    name = os.path.basename(path)
    return spectrum, f"{spectrum.name} ({name})" if spectrum.name else name


def _cmd_simulate(args) -> int:
    from .roughness import generate
    from .simulation import simulate

    if args.out is not None:
        _output_directory(args.out)
    spectrum, _ = _read_spectrum(args.spectrum)
    model = model_from_args(args)
    roughness = generate(
        spectrum, args.dt, args.duration, speed=args.speed, seed=args.seed,
        bandwidth=args.bandwidth, cutoff=args.cutoff, fade_in=args.fade_in,
    )  # fmt: skip
    outputs = None if args.outputs is None else [n.strip() for n in args.outputs.split(",")]
    result = simulate(roughness, args.dt, outputs=outputs, every=args.every, **model)
    print(result.summary())
    if args.out is not None:
        result.to_npz(args.out)
        print(f"results written to {args.out}")
    return 0


def _cmd_reproduce(args) -> int:
    from . import reproduce as rp

    spectrum, name = _read_spectrum(args.spectrum)
    repro = rp.reproduce(
        args.out,
        seed=args.seed,
        dt=args.dt,
        duration=args.duration,
        settle=rp.DEFAULT_SETTLE if args.settle is None else args.settle,
        fade_in=rp.DEFAULT_FADE_IN if args.fade_in is None else args.fade_in,
        spectrum=spectrum,
        spectrum_name=name,
        figures=not args.no_figures,
        progress=not args.quiet,
        **model_from_args(args),
    )
    width = max(len(f.title) for f in repro.findings)
    for f in repro.findings:
        print(f"{f.key}. {f.verdict}  {f.title:<{width}}  {f.measured}")
    passed = sum(f.passed for f in repro.findings)
    print(f"{passed} of {len(repro.findings)} findings PASS; files in {args.out}")
    if args.wheel == "flexible":
        return _flexible_wheel(args, spectrum, rp)
    return 0


def _flexible_wheel(args, spectrum, rp) -> int:
    """``reproduce --wheel flexible``: the cases with the rigid and the flexible wheel."""

    from .flexible import compare_wheels

    model = model_from_args(args)
    wheel = model.pop("wheel")  # its masses; its modes (--wheel-modes) replace wheel_920's
    try:
        comparison = compare_wheels(
            modes=wheel.modes,
            rotation=wheel.rotation,
            wheel=wheel,
            seed=args.seed,
            dt=args.dt,
            duration=args.duration,
            settle=rp.DEFAULT_SETTLE if args.settle is None else args.settle,
            fade_in=rp.DEFAULT_FADE_IN if args.fade_in is None else args.fade_in,
            spectrum=spectrum,
            **model,
        )
    except RuntimeError as exc:  # a kernel without wheel modes
        print(f"wheelrail reproduce --wheel flexible: {exc}", file=sys.stderr)
        return 1
    text = comparison.summary()
    with open(os.path.join(args.out, "wheel_comparison.md"), "w") as fh:
        fh.write("# The paper's cases with the flexible wheel\n\n" + text + "\n")
    if not args.no_figures:
        from .wheel_figures import comparison_figure

        comparison_figure(args.out, comparison)
    print(text)
    return 0


def _cmd_ensemble(args) -> int:
    """Run :func:`wheelrail.ensemble` with a progress bar and write the files to ``--out``:
    ``statistics.csv`` (one row per realisation, the columns of
    :meth:`EnsembleResult.to_pandas`), ``ensemble.npz`` (:meth:`EnsembleResult.to_npz`),
    ``failed.csv`` (index, seed entropy and spawn key, time, step, message) and
    ``summary.txt``; with ``--plot``, ``band_percentiles.png``."""
    from .montecarlo import ensemble

    spectrum, _ = _read_spectrum(args.spectrum)
    res = ensemble(
        args.realisations,
        spectrum,
        seed=args.seed,
        duration=args.duration,
        dt=args.dt,
        settle=args.settle,
        workers=args.workers,
        chunk=args.chunk,
        progress=not args.quiet,
        **model_from_args(args),
    )
    os.makedirs(args.out, exist_ok=True)
    res.to_csv(os.path.join(args.out, "statistics.csv"))
    res.to_npz(os.path.join(args.out, "ensemble.npz"))
    with open(os.path.join(args.out, "failed.csv"), "w", encoding="utf-8") as handle:
        handle.write("realisation,entropy,spawn_key,time_s,step,message\n")
        for f in res.failed:
            message = f.message.replace('"', "'")
            handle.write(
                f'{f.index},{f.seed.entropy},{f.seed.spawn_key[0]},{f.time},{f.step},"{message}"\n'
            )
    text = res.summary()
    with open(os.path.join(args.out, "summary.txt"), "w", encoding="utf-8") as handle:
        handle.write(text + "\n")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        res.plot_percentiles().savefig(os.path.join(args.out, "band_percentiles.png"), dpi=120)
    print(text)
    print(f"written to {args.out}")
    return 0


def _cmd_impact(args) -> int:
    """Run :func:`wheelrail.impact_study` for one defect and write ``impact_study.csv``,
    ``summary.txt`` and (unless ``--no-figures``) the figures of
    :func:`wheelrail.impacts.write_figures` to ``--out``."""
    from . import defects
    from . import impacts as im

    if args.flat is not None:
        defect = defects.wheel_flat(
            args.flat,
            shape=args.shape,
            depth=args.depth,
            wheel_radius=defects.DEFAULT_WHEEL_RADIUS
            if args.flat_radius is None
            else args.flat_radius,
        )
    elif args.dip is not None:
        defect = defects.dip(*args.dip)
    elif args.step is not None:
        defect = defects.step(args.step)
    else:
        defect = _read_file("profile", defects.Profile.from_csv, args.profile)
    study = im.impact_study(
        defect,
        im.parse_speeds(args.speeds),
        wheel_radius=args.flat_radius,
        trajectory=not args.raw,
        dt=args.dt,
        workers=args.workers,
        **model_from_args(args),
    )
    os.makedirs(args.out, exist_ok=True)
    study.to_csv(os.path.join(args.out, "impact_study.csv"))
    text = study.summary()
    with open(os.path.join(args.out, "summary.txt"), "w", encoding="utf-8") as handle:
        handle.write(text + "\n")
    if not args.no_figures:
        im.write_figures(study, args.out)
    print(text)
    print(f"written to {args.out}")
    return 0


def _cmd_sweep(args) -> int:
    """Run :func:`wheelrail.sweep` over the axes given (in order) and write ``sweep.nc`` (or
    ``sweep.csv``), ``failed.csv``, ``summary.txt`` and (unless ``--no-figures``) ``sweep.png``
    to ``--out``."""
    from dataclasses import replace

    from .sweeps import parse_axis, sweep

    spectrum, name = _read_spectrum(args.spectrum)
    model = model_from_args(args)
    grid: dict = {}
    for key, text in getattr(args, "axes", None) or []:
        if key in grid:
            raise validation.error(key, f"given twice as an axis, got {text!r}")
        values = parse_axis(key, text)
        if len(values) > 1:
            grid[key] = values
        elif key.startswith(("wheel.", "contact.")):  # one value: fixed
            group, field = key.split(".", 1)
            model[group] = replace(model[group], **{field: values[0]})
        else:
            model[key] = values[0]
    if not grid:
        raise validation.error(
            "grid", "no axis with two or more values (e.g. --offset 0.01,0.03), got none"
        )
    for key in grid:
        if "." not in key:
            model.pop(key, None)
    res = sweep(
        grid,
        args.realisations,
        spectrum=spectrum,
        seed=args.seed,
        streams=args.streams,
        duration=args.duration,
        dt=args.dt,
        settle=args.settle,
        workers=args.workers,
        progress=not args.quiet,
        **model,
    )
    os.makedirs(args.out, exist_ok=True)
    written = res.write(os.path.join(args.out, "sweep"))
    with open(os.path.join(args.out, "failed.csv"), "w", encoding="utf-8") as handle:
        handle.write(",".join([*res.dims, "realisation", "time_s", "step", "message"]) + "\n")
        for f in res.failed:
            r = f.realisation
            message = r.message.replace('"', "'")
            cells = [str(f.point[d]) for d in res.dims]
            handle.write(",".join([*cells, str(r.index), str(r.time), str(r.step)]))
            handle.write(f',"{message}"\n')
    ok = res.statistics["ok"]
    peak = res.percentiles("peak_vertical_force", (5, 50, 95))
    if np.any(ok):
        spread = (
            f"peak vertical force over the grid: median {np.nanmedian(peak[1]) / 1e3:.2f} kN (5 % "
            f"point {np.nanmin(peak[0]) / 1e3:.2f} to 95 % point {np.nanmax(peak[2]) / 1e3:.2f})"
        )
    else:
        spread = "peak vertical force over the grid: no realisation completed (see failed.csv)"
    lines = [
        f"{res!r}",
        f"grid: {', '.join(f'{k} = {list(v)}' for k, v in res.axes.items())}",
        f"spectrum {name}; {int(ok.sum())} of {ok.size} realisations completed",
        spread,
        f"dataset: {os.path.basename(written)} "
        f"({'netCDF' if written.endswith('.nc') else 'CSV, xarray not installed'})",
    ]
    text = "\n".join(lines)
    with open(os.path.join(args.out, "summary.txt"), "w", encoding="utf-8") as handle:
        handle.write(text + "\n")
    if not args.no_figures:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig = res.plot()
        fig.savefig(os.path.join(args.out, "sweep.png"), dpi=110)
        plt.close(fig)
    print(text)
    print(f"written to {args.out}")
    return 0


_COMMANDS = {
    "simulate": _cmd_simulate,
    "reproduce": _cmd_reproduce,
    "ensemble": _cmd_ensemble,
    "impact": _cmd_impact,
    "sweep": _cmd_sweep,
}


def main(argv=None) -> int:
    """Entry point of the ``wheelrail`` console script and ``python -m wheelrail``.

    Returns the exit code: 0 on success, 1 on a numerical failure or missing dependency, 2 on bad
    arguments (argparse's convention).

    Examples
    --------
    >>> main(["simulate", "--duration", "0.002", "--dt", "4e-6"])  # doctest: +ELLIPSIS
    W = 100 kN, offset = 10 mm, V = 140 km/h, lateral on, 501 samples at dt = 4e-06 s
    ...
    0
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    sub = args._commands[args.command]  # its prog and usage, for error messages
    try:
        return _COMMANDS[args.command](args)
    except InputError as exc:  # the package names the parameter
        sub.print_usage(sys.stderr)
        print(f"{sub.prog}: error: {_named(sub, exc)}", file=sys.stderr)
        return 2
    except OSError as exc:  # an unreadable spectrum/track file or an unwritable output
        print(f"{sub.prog}: error: {exc}", file=sys.stderr)
        return 2
    except SimulationError as exc:
        print(f"{sub.prog}: simulation failed: {exc}", file=sys.stderr)
        return 1
    except ImportError as exc:  # matplotlib for the figures
        print(f"{sub.prog}: error: {exc}", file=sys.stderr)
        return 1
