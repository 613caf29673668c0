"""The shipped wheel modes: :func:`wheel_920`, without any finite-element dependency.

``data/wheel_920_modes.csv`` holds the modes of the representative 920 mm wheel
(``wheelrail.wheel.section_920.WHEEL_920``) up to 6 kHz, computed by
``wheelrail.wheel.section_920.wheel_920_modes()``
(``docs/wheel.md``; regenerate with ``wheelrail.wheelfe.write_wheel_920_csv()``).  This module only
reads the file, so the base install loads them with numpy alone.
"""

from __future__ import annotations

from importlib import resources

from .modes import WheelModes

__all__ = ["wheel_920", "WHEEL_920_CSV"]

#: The file name of the shipped modes, in the package's ``data`` directory.
WHEEL_920_CSV = "wheel_920_modes.csv"


def wheel_920() -> WheelModes:
    """The modes of the representative 920 mm wheel at its contact point, 0-6 kHz.

    Clamped at the bore, non-rotating, 0-10 nodal diameters, read at the rolling circle (radius
    0.46 m, the paper's r_w) in the model's axes (vertical = radial, lateral = axial towards the
    field side); unit shapes at the contact, so ``modal_mass`` is the modal mass there; damping
    ratios 1e-3 (n = 0), 1e-2 (n = 1), 1e-4 (n >= 2).  The section is representative, not a
    product's drawing (``docs/wheel.md``).

    Examples
    --------
    >>> import wheelrail as wr
    >>> modes = wr.wheel_920()
    >>> modes.radius
    0.46
    >>> int(modes.nodal_diameters[modes.frequencies.argmin()])
    1
    """
    with resources.as_file(
        resources.files("wheelrail").joinpath("data").joinpath(WHEEL_920_CSV)
    ) as path:
        return WheelModes.from_csv(path)
