"""wheelrail: non-linear wheel/rail interaction with vertical/lateral coupling.

The model of T.X. Wu and D.J. Thompson (2002), "Wheel/rail non-linear interaction with coupling
between vertical and lateral directions", with a Rust kernel.
"""

from __future__ import annotations

from . import (
    defects,
    discrete,
    fitting,
    linear,
    paper,
    receptance,
    reproduce,
    roughness,
    spectra,
    statespace,
    validation,
)
from ._core import InputError, SimulationError, __version__
from .contact_filter import contact_filter, hertz_semi_axes
from .defects import Profile
from .discrete import DiscreteTrack, TrackModes, ViscousDamping
from .fitting import FitQuality, fit_receptance, fit_track, fit_track_csv
from .impacts import ImpactStudy, impact_study
from .montecarlo import EnsembleResult, FailedRealisation, ensemble
from .parameters import Contact, Wheel, wheel_receptances
from .receptance import (
    LateralReceptances,
    TrackParameters,
    lateral_receptances,
    plot_receptances,
    vertical_receptance,
)
from .roughness import CORRUGATED_140, ISO3095_LIMIT, RoughnessSpectrum, generate
from .simulation import SimulationResult, simulate, stable_time_step
from .spectra import third_octave
from .statespace import StateSpaceModes
from .sweep import SweepResult, sweep
from .track import TrackModel, TransferFunction
from .wheelmodes import WheelModes
from .wheels import wheel_920

__all__ = [
    "CORRUGATED_140",
    "Contact",
    "DiscreteTrack",
    "EnsembleResult",
    "FailedRealisation",
    "FitQuality",
    "ISO3095_LIMIT",
    "ImpactStudy",
    "InputError",
    "LateralReceptances",
    "Profile",
    "RoughnessSpectrum",
    "SimulationError",
    "SimulationResult",
    "StateSpaceModes",
    "SweepResult",
    "TrackModel",
    "TrackModes",
    "TrackParameters",
    "TransferFunction",
    "ViscousDamping",
    "Wheel",
    "WheelModes",
    "__version__",
    "contact_filter",
    "defects",
    "discrete",
    "ensemble",
    "fit_receptance",
    "fit_track",
    "fit_track_csv",
    "fitting",
    "generate",
    "hertz_semi_axes",
    "impact_study",
    "lateral_receptances",
    "linear",
    "paper",
    "plot_receptances",
    "receptance",
    "reproduce",
    "roughness",
    "simulate",
    "spectra",
    "stable_time_step",
    "statespace",
    "sweep",
    "third_octave",
    "validation",
    "vertical_receptance",
    "wheel_920",
    "wheel_receptances",
]
