"""The wheel's parameters: its vertical and lateral masses (the paper's rigid wheel, section 4)
and optionally its modes at the contact point, as a frozen dataclass with the paper's values as
defaults.

Examples
--------
>>> from wheelrail.wheel import Wheel
>>> Wheel().replace(vertical_mass=600.0).vertical_mass
600.0
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._frozen import _Replace
from ..errors import input_error
from ..paper import SPEED, WHEEL
from .modes import WheelModes

__all__ = ["Wheel"]


@dataclass(frozen=True)
class Wheel(_Replace):
    """The wheel: a rigid mass in each direction, eq. (5)-(6), and optionally its modes.

    Parameters
    ----------
    vertical_mass : float
        M_wx, the unsprung mass in the vertical direction, kg (paper: 595 kg).
    lateral_mass : float
        M_wy, the effective lateral mass including rotation about the z axis, kg (paper: 865 kg).
    modes : WheelModes, optional
        The wheel's modes at the contact point (clamped at the hub; ``docs/wheel.md``).  None (the
        default, the paper's model) is the rigid wheel.
    rotation : bool
        Whether the modes with n >= 1 nodal diameters split into the forward and backward waves
        of a rolling wheel, at f_n -/+ n V / (2 pi R) (:meth:`WheelModes.rotating`).

    Examples
    --------
    >>> import wheelrail as wr
    >>> wr.Wheel().replace(vertical_mass=600.0).vertical_mass
    600.0
    """

    vertical_mass: float = WHEEL["M_wx"]
    lateral_mass: float = WHEEL["M_wy"]
    modes: WheelModes | None = None
    rotation: bool = False

    def __post_init__(self) -> None:
        if self.modes is not None and not isinstance(self.modes, WheelModes):
            raise input_error(
                "wheel.modes",
                f"expected a wheelrail.WheelModes or None, got {type(self.modes).__name__}",
            )
        if not isinstance(self.rotation, (bool, np.bool_)):
            raise input_error("wheel.rotation", f"expected True or False, got {self.rotation!r}")
        if self.rotation and self.modes is None:
            raise input_error(
                "wheel.rotation",
                "splits the modes of a flexible wheel, but modes is None (a rigid wheel has "
                "nothing to split), got True",
            )

    def contact_modes(self, speed: float = SPEED) -> WheelModes | None:
        """The modes the contact sees at ``speed`` (m/s): :attr:`modes`, split by
        :meth:`WheelModes.rotating` when :attr:`rotation` is set; None for a rigid wheel."""
        if self.modes is None:
            return None
        return self.modes.rotating(speed) if self.rotation else self.modes
