"""Causal (viscous) damping of the rail on discrete sleepers: the reference frequencies at which
each element's hysteretic loss is matched by a viscous damper (:class:`ViscousDamping`), with
defaults set by the track's resonances (:mod:`wheelrail.track.resonances`)."""

from __future__ import annotations

from dataclasses import dataclass

from .. import _validation as validation

__all__ = ["ViscousDamping"]


@dataclass(frozen=True)
class ViscousDamping:
    """Reference frequencies of the causal (viscous) damping of a :class:`DiscreteTrack`, Hz.

    Hysteretic damping ``k (1 + i eta)`` is replaced, element by element, by a viscous damper
    ``c = eta k / omega_ref`` with the same dissipation at ``omega_ref = 2 pi f_ref``
    (``c omega = eta k`` there; below it the damper dissipates less, above it more).  ``None``
    takes the default, chosen where that element's loss matters most:

    * ``pad``: the pinned-pinned frequency (:func:`pinned_pinned_frequency`, 1060 Hz for
      Table 1 at 0.6 m).  The pads' loss sets the rail-on-pad resonance (550 Hz, the upper of
      :func:`support_resonances`) and the decay of the bending waves that propagate above it;
      a reference at the resonance itself under-damps the pinned-pinned band and over-damps
      2-5 kHz by up to 9x (``c omega / k`` grows with frequency), which the pinned-pinned
      frequency, in the middle of the band where the pads act, balances;
    * ``ballast``: the track-on-ballast resonance, the lower of :func:`support_resonances`
      (79.6 Hz), where the whole track bounces on the ballast; above the pad resonance the pads
      isolate the sleepers and the ballast damper hardly matters (the error is least at this
      reference: 65 Hz or 100 Hz are worse);
    * ``rail``: the second pinned-pinned frequency (``order=2``, 2816 Hz): the rail's own loss
      ``eta_r`` enters as stiffness-proportional damping ``eta_r K_e / omega_ref`` of each
      element and sets the heights of the pinned-pinned peaks (their modes have nodes at the
      sleepers, so the pads hardly damp them); 2816 Hz balances the first order against the
      second and third (at the first order, 1060 Hz, the second peak is 5.6 dB low);
    * ``end``: the graded end-zone loss, as the same stiffness-proportional element damping
      ``eta_end,e K_e / omega_ref``; by default the rail's reference.  It grows with frequency,
      so the end zones absorb the short waves (which the supports damp least) more than the
      hysteretic zone does and the long ones less; the track-length convergence holds
      (``docs/discrete.md``).  It also puts the slow real eigenvalues of the overdamped
      end-zone element modes, which accumulate at ``-omega_ref / (eta_r + eta_end)``
      (9.1 kHz for the default zone), above the ``fmax`` a moving wheel needs.

    With these defaults the viscous receptance of the default track is within 1.0-1.1 dB rms
    (4.3 dB max) of the hysteretic one over 50 Hz - 5 kHz, against 1.2 dB rms (5.6 dB max)
    with the pad at its resonance and the rail at the pinned-pinned frequency
    (``docs/discrete.md``, "Time-domain damping and state-space modes").

    Parameters
    ----------
    pad, ballast, rail, end : float or None
        Reference frequencies, Hz (finite, positive), or ``None`` for the default above.

    Examples
    --------
    >>> ViscousDamping(pad=600.0).pad
    600.0
    """

    pad: float | None = None
    ballast: float | None = None
    rail: float | None = None
    end: float | None = None

    def __post_init__(self) -> None:
        for name in ("pad", "ballast", "rail", "end"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, validation.positive(name, value))
