"""Roughness excitation from one-third-octave spectra (Wu & Thompson 2002, section 5).

The paper excites the wheel/rail system with the combined wheel and rail roughness ``r``, a
relative displacement moving at the train speed ``V`` (eq. (7a)). Section 5 builds the time
series from a one-third-octave roughness spectrum (Figure 7): a narrow-band spectrum with lines
every 5 Hz carries each band's power, lines below 50 Hz are set to zero, every line gets a random
phase uniform in (-pi, pi), and an inverse Fourier transform gives the series.

Building blocks, usable on their own (e.g. for a Monte Carlo ensemble that reuses one set of
amplitudes with many phase vectors):

* :class:`RoughnessSpectrum` -- band levels in dB re 1 um, by frequency at a speed or by
  wavelength (``f = V / lambda``).
* :func:`line_amplitudes` -- the narrow-band line spectrum of a band spectrum.
* :func:`random_phases` -- the phase vector for a seed (its draw order defines the series).
* :func:`synthesise` -- amplitudes and phases to one period of the series (inverse FFT);
  :func:`period_samples` -- its length for a line spacing and time step.
* :func:`generate` -- all of the above, as in the paper.
* :func:`from_profile` -- a measured spatial profile as a time series instead.

Shipped spectra: :data:`CORRUGATED_140` (representative of the paper's case, not its data) and
:data:`ISO3095_LIMIT`. Sign convention, units and provenance: ``docs/roughness.md``.
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
from importlib import resources
from typing import NamedTuple

import numpy as np
import scipy.fft
from scipy.interpolate import CubicSpline

from . import spectra, validation
from .paper import SPEED

__all__ = [
    "CORRUGATED_140",
    "DEFAULT_SPEED",
    "ISO3095_LIMIT",
    "LineSpectrum",
    "RoughnessSpectrum",
    "from_profile",
    "generate",
    "line_amplitudes",
    "period_samples",
    "random_phases",
    "synthesise",
]

#: The paper's train speed, 140 km/h in m/s (section 5): :data:`wheelrail.paper.SPEED`.
DEFAULT_SPEED = SPEED

#: Reference rms of the roughness levels, m (dB re 1 um).
_REFERENCE = 1e-6

#: A wavelength band ``j`` (centre ``10**(j/10)`` m) at speed ``V`` is the frequency band
#: ``n = -j`` of a spectrum given at this reference speed: ``V / 10**(j/10) = (V/1000) f_c(-j)``.
_WAVELENGTH_SPEED = 1000.0

#: Largest relative distance of a given band centre from a standard band's exact or nominal
#: centre. Nominal labels differ from exact centres by at most 1.2 % (31.5 vs 31.62); adjacent
#: bands are 26 % apart, so 2 % is unambiguous.
_CENTRE_TOLERANCE = 0.02


def _vector(name, value):
    return validation.finite_array(name, value, ndim=1, min_size=1)


def _band_numbers(name, centres, offset):
    """Band numbers of nominal centres ``centres`` (in units where band n is 10**(n/10 + offset)).

    Checks that the centres are positive, distinct, sorted (ascending) and consecutive standard
    one-third-octave bands.
    """
    if np.any(centres <= 0.0):
        raise validation.error(name, f"must be positive, got {centres.tolist()}")
    if np.unique(centres).size != centres.size:
        raise validation.error(name, f"contains duplicated bands, got {centres.tolist()}")
    scaled = centres / 10.0**offset * 1000.0  # in units where band n is 1000 * 10**(n/10)
    n = spectra.band_number(scaled)
    n = np.atleast_1d(n)
    exact = spectra.exact_centre(n)
    nominal = spectra.nominal_centre(n)
    off = np.minimum(np.abs(scaled / exact - 1.0), np.abs(scaled / nominal - 1.0))
    if np.any(off > _CENTRE_TOLERANCE):
        bad = centres[off > _CENTRE_TOLERANCE]
        raise validation.error(
            name,
            "must be one-third-octave band centres (exact or nominal), but some are more than "
            f"{_CENTRE_TOLERANCE:.0%} from any band centre, got {bad.tolist()}",
        )
    return n


@dataclasses.dataclass(frozen=True, eq=False)
class RoughnessSpectrum:
    """A one-third-octave roughness spectrum: levels in dB re 1 um per band (section 5, Fig. 7).

    A spectrum is stored by integer band numbers, exactly, either as frequency bands at a stated
    ``speed`` or as wavelength bands (``speed=None``). Build one with :meth:`from_frequency`,
    :meth:`from_wavelength` or :meth:`from_csv`; the fields are for code that works with band
    numbers. At train speed ``V`` a band of centre wavelength ``lambda_c`` has centre frequency
    ``f_c = V / lambda_c`` and edges ``f_c * 10**(+-1/20)``: at a speed other than the stated one,
    the bands move off the standard frequency bands, as they physically do.

    Parameters
    ----------
    bands : array_like of int
        Consecutive band numbers in ascending frequency. Frequency bands ``n`` (centre
        ``1000 * 10**(n/10)`` Hz at ``speed``, :func:`wheelrail.spectra.exact_centre`) when
        ``speed`` is given, increasing by one; wavelength bands ``j`` (centre ``10**(j/10)`` m,
        e.g. ``j = -15`` is ISO 3095's 31.5 mm) when ``speed`` is None, decreasing by one.
    levels : array_like of float
        Roughness level of each band, dB re 1 um: ``20 log10(r_rms / 1e-6 m)``, ``r_rms`` the rms
        roughness in the band.
    speed : float or None
        Train speed ``V`` at which the frequency bands hold, m/s; None for a spectrum by
        wavelength.
    name : str
        A label (kept in CSV files).

    Raises
    ------
    InputError
        If a level is NaN or infinite, the bands are not consecutive integers in ascending
        frequency, the lengths differ, or ``speed`` is not finite and positive.

    Examples
    --------
    >>> s = RoughnessSpectrum.from_frequency([800, 1000, 1250], [30.1, 29.4, 23.9], speed=140 / 3.6)
    >>> s.nominal_centres.tolist()
    [800.0, 1000.0, 1250.0]
    >>> np.round(1000 * s.centre_wavelengths(), 1).tolist()  # lambda = V / f, in mm
    [49.0, 38.9, 30.9]
    """

    bands: np.ndarray
    levels: np.ndarray
    speed: float | None = None
    name: str = ""

    def __post_init__(self):
        try:
            raw = np.array(self.bands)
            bands = raw.astype(np.int64)
        except (TypeError, ValueError) as exc:
            raise validation.error("bands", f"expected an array of integers, got {exc}") from None
        if bands.ndim != 1 or bands.size == 0:
            raise validation.error(
                "bands", f"expected a non-empty 1-D array, got shape {bands.shape}"
            )
        if not np.array_equal(bands, raw):
            raise validation.error("bands", f"expected integers, got {raw.tolist()}")
        levels = _vector("levels", self.levels)
        if levels.size != bands.size:
            raise validation.error(
                "levels", f"expected one level per band ({bands.size}), got {levels.size} values"
            )
        if self.speed is None:
            step, what = -1, "wavelength band numbers must decrease by one (ascending frequency)"
        else:
            object.__setattr__(self, "speed", validation.positive("speed", self.speed))
            step, what = 1, "frequency band numbers must increase by one"
        if bands.size > 1 and not np.all(np.diff(bands) == step):
            raise validation.error("bands", f"must be consecutive: {what}, got {bands.tolist()}")
        bands.setflags(write=False)
        levels.setflags(write=False)
        object.__setattr__(self, "bands", bands)
        object.__setattr__(self, "levels", levels)
        object.__setattr__(self, "name", str(self.name))

    # ----------------------------------------------------------------------------- construction
    @classmethod
    def from_frequency(cls, frequencies, levels, speed, *, name=""):
        """Spectrum by one-third-octave band centre frequency at train speed ``speed``.

        Parameters
        ----------
        frequencies : array_like
            Band centre frequencies, Hz, ascending: nominal labels (50, 63, 80, ...) or exact
            centres.
        levels : array_like
            Level of each band, dB re 1 um.
        speed : float
            Train speed at which the spectrum holds, m/s.
        name : str, optional
            A label.

        Returns
        -------
        RoughnessSpectrum

        Raises
        ------
        InputError
            If ``frequencies`` are not ascending, distinct, consecutive band centres, a level is
            not finite, or ``speed`` is not finite and positive.
        """
        frequencies = _vector("frequencies", frequencies)
        speed = validation.positive("speed", speed)
        if frequencies.size > 1 and np.any(np.diff(frequencies) < 0.0):
            if np.unique(frequencies).size == frequencies.size:
                raise validation.error(
                    "frequencies", f"must be ascending, got {frequencies.tolist()}"
                )
        n = _band_numbers("frequencies", frequencies, 3)
        if n.size > 1 and not np.all(np.diff(n) == 1):
            raise validation.error(
                "frequencies",
                f"must be consecutive one-third-octave bands, got {frequencies.tolist()}",
            )
        return cls(n, levels, speed, name)

    @classmethod
    def from_wavelength(cls, wavelengths, levels, *, name=""):
        """Spectrum by one-third-octave band centre wavelength.

        Parameters
        ----------
        wavelengths : array_like
            Band centre wavelengths, m, descending (ascending frequency, the order of ISO 3095's
            table): nominal labels (0.4, 0.315, 0.25, ...) or exact centres ``10**(j/10)``.
        levels : array_like
            Level of each band, dB re 1 um.
        name : str, optional
            A label.

        Returns
        -------
        RoughnessSpectrum

        Raises
        ------
        InputError
            If ``wavelengths`` are not descending, distinct, consecutive band centres or a level
            is not finite.
        """
        wavelengths = _vector("wavelengths", wavelengths)
        if wavelengths.size > 1 and np.any(np.diff(wavelengths) > 0.0):
            if np.unique(wavelengths).size == wavelengths.size:
                raise validation.error(
                    "wavelengths",
                    f"must be descending (ascending frequency), got {wavelengths.tolist()}",
                )
        j = _band_numbers("wavelengths", wavelengths, 0)
        if j.size > 1 and not np.all(np.diff(j) == -1):
            raise validation.error(
                "wavelengths",
                f"must be consecutive one-third-octave bands, got {wavelengths.tolist()}",
            )
        return cls(j, levels, None, name)

    def replace(self, **changes):
        """A copy with some fields changed (validated again), like :func:`dataclasses.replace`."""
        return dataclasses.replace(self, **changes)

    # ----------------------------------------------------------------------------- conversion
    @property
    def by_wavelength(self):
        """True if the bands are wavelength bands (``speed is None``)."""
        return self.speed is None

    @property
    def nominal_centres(self):
        """Nominal band labels: Hz at :attr:`speed`, or m for a spectrum by wavelength."""
        if self.by_wavelength:
            return np.asarray(spectra.nominal_centre(self.bands - 30), dtype=float)
        return np.asarray(spectra.nominal_centre(self.bands), dtype=float)

    def _frequency_bands(self):
        """Equivalent frequency band numbers and the speed at which they hold."""
        if self.by_wavelength:
            return -self.bands, _WAVELENGTH_SPEED
        return self.bands, self.speed

    def _speed(self, speed):
        if speed is None:
            if self.by_wavelength:
                raise validation.error(
                    "speed", "is required for a spectrum by wavelength, got None"
                )
            return self.speed
        return validation.positive("speed", speed)

    def centre_frequencies(self, speed=None):
        """Exact band centre frequencies ``f_c = V / lambda_c`` at train speed ``speed``, Hz.

        Parameters
        ----------
        speed : float, optional
            Train speed, m/s; defaults to :attr:`speed` (required for a spectrum by wavelength).
        """
        n, ref = self._frequency_bands()
        return spectra.exact_centre(n) * (self._speed(speed) / ref)

    def centre_wavelengths(self):
        """Exact band centre wavelengths ``lambda_c``, m (``V / f_c`` for one by frequency)."""
        n, ref = self._frequency_bands()
        return ref / spectra.exact_centre(n)

    def band_edges(self, speed=None):
        """Band edge frequencies at train speed ``speed``, Hz, ascending, ``len(bands) + 1``.

        Band ``i`` is ``[edges[i], edges[i + 1])``. At the spectrum's own speed these are exactly
        the edges :func:`wheelrail.spectra.third_octave` uses.

        Parameters
        ----------
        speed : float, optional
            Train speed, m/s; defaults to :attr:`speed` (required for a spectrum by wavelength).
        """
        n, ref = self._frequency_bands()
        boundaries = np.arange(n[0], n[-1] + 2)
        return spectra._edge(boundaries) * (self._speed(speed) / ref)

    def contact_filtered(self, *, load, wheel_radius=0.46, method="cnossos", rail_radius=0.3):
        """The spectrum seen by the contact: levels plus the contact filter at each band centre.

        Each band's level gets :func:`wheelrail.contact_filter` at its exact centre wavelength
        (``V / f_c`` for a spectrum by frequency), so the result has the same bands, speed and
        kind and goes to :func:`generate` or :func:`wheelrail.ensemble` unchanged.

        Parameters
        ----------
        load : float
            W, the static **wheel** load, N (CNOSSOS reads its table at the axle load 2W).
        wheel_radius : float
            R, m (default 0.46).
        method : {"cnossos", "hertz"}
            See :func:`wheelrail.contact_filter`.
        rail_radius : float
            Transverse rail head radius for ``"hertz"``, m (default 0.3).

        Returns
        -------
        RoughnessSpectrum
            Named ``"<name> (contact filter <method>, W = ... kN)"``.

        Raises
        ------
        InputError
            As :func:`wheelrail.contact_filter` (e.g. a load outside the CNOSSOS table).

        Examples
        --------
        >>> f = CORRUGATED_140.contact_filtered(load=50e3, method="cnossos")
        >>> bool(np.all(f.levels <= CORRUGATED_140.levels))
        True
        """
        from .contact_filters import contact_filter

        attenuation = contact_filter(
            self.centre_wavelengths(),
            load=load,
            wheel_radius=wheel_radius,
            method=method,
            rail_radius=rail_radius,
        )
        label = f"{self.name} " if self.name else ""
        return self.replace(
            levels=self.levels + attenuation,
            name=f"{label}(contact filter {method}, W = {float(load) / 1e3:g} kN)",
        )

    def mean_squares(self):
        """Mean-square roughness in each band, m^2: ``(1e-6 * 10**(L/20))**2``."""
        return _REFERENCE**2 * 10.0 ** (self.levels / 10.0)

    def __eq__(self, other):
        if not isinstance(other, RoughnessSpectrum):
            return NotImplemented
        return (
            self.speed == other.speed
            and self.name == other.name
            and np.array_equal(self.bands, other.bands)
            and np.array_equal(self.levels, other.levels)
        )

    __hash__ = None  # type: ignore[assignment]  # arrays inside: equal spectra need not be hashable

    # ----------------------------------------------------------------------------- CSV
    @classmethod
    def from_csv(cls, path, *, speed=None):
        """Read a spectrum from a CSV file of (band, level) rows.

        The format (written by :meth:`to_csv`)::

            # name: CORRUGATED_140
            # speed_m_s: 38.888888888888886
            frequency_hz,level_db
            50,17.2
            63,17.2

        Lines starting with ``#`` are comments; ``# name:`` and ``# speed_m_s:`` are read. The
        header names the band column ``frequency_hz`` (centre frequency, Hz, at the speed),
        ``wavelength_m`` or ``wavelength_mm``; the level column is ``level_db`` (dB re 1 um).

        Parameters
        ----------
        path : str or os.PathLike
            The file.
        speed : float, optional
            Train speed for a file by frequency without a ``# speed_m_s:`` line, m/s. If the file
            has one, the two must agree.

        Returns
        -------
        RoughnessSpectrum

        Raises
        ------
        InputError
            If the file cannot be read (``path: cannot read ...``, e.g. it does not exist), is
            malformed (the message gives the line), or the bands or levels are invalid as for
            :meth:`from_frequency` / :meth:`from_wavelength`.

        Examples
        --------
        >>> import os, tempfile
        >>> path = os.path.join(tempfile.mkdtemp(), "quiet.csv")
        >>> CORRUGATED_140.replace(levels=CORRUGATED_140.levels - 20.0).to_csv(path)
        >>> RoughnessSpectrum.from_csv(path).bands.size == CORRUGATED_140.bands.size
        True
        >>> RoughnessSpectrum.from_csv("no_such_file.csv")  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        wheelrail.InputError: path: cannot read 'no_such_file.csv': No such file or directory
        """
        try:
            with open(path, encoding="utf-8") as handle:
                text = handle.read()
        except OSError as err:  # missing, a directory, unreadable: name the parameter
            raise validation.error(
                "path", f"cannot read {os.fspath(path)!r}: {err.strerror or err}"
            ) from None
        except UnicodeDecodeError as err:
            raise validation.error(
                "path", f"cannot read {os.fspath(path)!r}: not UTF-8 text ({err.reason})"
            ) from None
        return _parse_csv(text, os.fspath(path), speed)

    def to_csv(self, path):
        """Write the spectrum as CSV (the format of :meth:`from_csv`), levels exactly.

        Parameters
        ----------
        path : str or os.PathLike
            The file to write.
        """
        lines = []
        if self.name:
            lines.append(f"# name: {self.name}")
        lines.append("# levels in dB re 1 um (rms roughness in the band)")
        if self.by_wavelength:
            lines.append("wavelength_mm,level_db")
            centres = spectra.nominal_centre(self.bands)  # band j in mm is 1000 * 10**(j/10)
        else:
            lines.append(f"# speed_m_s: {self.speed!r}")
            lines.append("frequency_hz,level_db")
            centres = self.nominal_centres
        for centre, level in zip(np.atleast_1d(centres), self.levels):
            lines.append(f"{float(centre):g},{float(level)!r}")
        with open(path, "w", encoding="utf-8", newline="\n") as handle:
            handle.write("\n".join(lines) + "\n")


_META = re.compile(r"^#\s*(name|speed_m_s)\s*:\s*(.*?)\s*$")
_BAND_COLUMNS = {"frequency_hz": 1.0, "wavelength_m": 1.0, "wavelength_mm": 1e-3}


def _parse_csv(text, source, speed):
    meta = {}
    header = None
    centres, levels = [], []
    for number, line in enumerate(text.splitlines(), start=1):
        line = line.strip()
        if not line:
            continue
        if line.startswith("#"):
            match = _META.match(line)
            if match:
                meta[match.group(1)] = match.group(2)
            continue
        cells = [cell.strip() for cell in line.split(",")]
        if header is None:
            header = [cell.lower() for cell in cells]
            if len(header) != 2 or header[0] not in _BAND_COLUMNS or header[1] != "level_db":
                raise validation.error(
                    "path",
                    f"{source} line {number}: the header must be 'frequency_hz,level_db', "
                    f"'wavelength_m,level_db' or 'wavelength_mm,level_db', got {line!r}",
                )
            continue
        if len(cells) != 2:
            raise validation.error(
                "path", f"{source} line {number}: expected 2 columns, got {line!r}"
            )
        try:
            centres.append(float(cells[0]))
            levels.append(float(cells[1]))
        except ValueError as exc:
            raise validation.error(
                "path", f"{source} line {number}: expected numbers, got {line!r}"
            ) from exc
    if header is None or not centres:
        raise validation.error("path", f"{source}: no header and data rows found")
    name = meta.get("name", "")
    if header[0] == "frequency_hz":
        file_speed = meta.get("speed_m_s")
        if file_speed is not None:
            try:
                file_speed = float(file_speed)
            except ValueError as exc:
                raise validation.error(
                    "path", f"{source}: speed_m_s is not a number, got {file_speed!r}"
                ) from exc
            if speed is not None and float(speed) != file_speed:
                raise validation.error(
                    "speed",
                    f"disagrees with the file's speed_m_s {file_speed!r} ({source}), got {speed!r}",
                )
            speed = file_speed
        if speed is None:
            raise validation.error(
                "speed",
                f"is required: {source} gives the spectrum by frequency without a "
                "'# speed_m_s:' line, got None",
            )
        return RoughnessSpectrum.from_frequency(centres, levels, speed, name=name)
    if speed is not None:
        raise validation.error(
            "speed", f"must not be given: {source} gives the spectrum by wavelength, got {speed!r}"
        )
    scale = _BAND_COLUMNS[header[0]]
    return RoughnessSpectrum.from_wavelength(np.asarray(centres) * scale, levels, name=name)


def _shipped(filename):
    text = resources.files("wheelrail").joinpath("data").joinpath(filename).read_text("utf-8")
    return _parse_csv(text, f"wheelrail/data/{filename}", None)


#: Representative combined wheel/rail roughness of cast-iron block-braked wheels on corrugated rail
#: at 140 km/h, by frequency (50 Hz - 5 kHz); the default excitation. Not the paper's Figure 7
#: data (which are not printed): see docs/roughness.md for how it was constructed.
CORRUGATED_140 = _shipped("corrugated_140.csv")

#: The ISO 3095:2013 rail roughness limit, by wavelength (400 mm - 3.15 mm).
ISO3095_LIMIT = _shipped("iso3095_limit.csv")


# --------------------------------------------------------------------------------- synthesis
class LineSpectrum(NamedTuple):
    """The narrow-band line spectrum of a roughness spectrum (:func:`line_amplitudes`).

    Attributes
    ----------
    frequencies : numpy.ndarray, shape (K,)
        Line frequencies ``f_k = k * bandwidth``, ``k = 1 ... K``, Hz.
    amplitudes : numpy.ndarray, shape (K,)
        Cosine amplitude ``a_k`` of each line, m (zero below the cutoff and outside the bands).
    """

    frequencies: np.ndarray
    amplitudes: np.ndarray


def _check_bandwidth(spectrum, speed, bandwidth, cutoff):
    """Reject a line spacing wider than a band that reaches above the cutoff; return those bands."""
    edges = spectrum.band_edges(speed)
    if edges[-1] <= cutoff:
        raise validation.error(
            "cutoff",
            f"removes every band (the highest ends at {edges[-1]:.6g} Hz), got {cutoff!r} Hz",
        )
    widths = np.diff(edges)
    active = edges[1:] > cutoff
    narrowest = float(np.min(widths[active]))
    if bandwidth > narrowest:
        i = int(np.flatnonzero(active & (widths == narrowest))[0])
        raise validation.error(
            "bandwidth",
            f"wider than the narrowest band ({narrowest:.6g} Hz, centred at "
            f"{spectrum.centre_frequencies(speed)[i]:.6g} Hz at speed {speed:.6g} m/s), which "
            f"could hold no line; use a smaller bandwidth, got {bandwidth!r} Hz",
        )
    return active


def line_amplitudes(spectrum, *, speed=DEFAULT_SPEED, bandwidth=5.0, cutoff=50.0, fmax=None):
    """Narrow-band line spectrum of a one-third-octave roughness spectrum (section 5).

    Lines lie at ``f_k = k * bandwidth`` for ``k = 1 ... K``, ``K`` the last line below the upper
    edge of the spectrum's highest band at ``speed``. The mean square ``P_b`` of each band is
    spread evenly over the ``M_b`` lines with ``lower <= f_k < upper`` (the band rule of
    :mod:`wheelrail.spectra`), each line a cosine of amplitude ``a_k = sqrt(2 P_b / M_b)``. Then,
    as in the paper, lines below ``cutoff`` are set to zero: a band that straddles the cutoff
    keeps only the share of its power above it. Lines outside all bands are zero.

    Parameters
    ----------
    spectrum : RoughnessSpectrum
        The band levels.
    speed : float, optional
        Train speed ``V``, m/s (default 140 km/h). Band ``i`` lies at ``V / lambda_c``.
    bandwidth : float, optional
        Line spacing, Hz (the paper's 5 Hz). Must not exceed the width of the narrowest band
        above ``cutoff``, so that every band has a line.
    cutoff : float, optional
        Lines below this frequency are zero, Hz (the paper's 50 Hz).
    fmax : float, optional
        Highest frequency the lines may reach, Hz (e.g. the Nyquist frequency); a band reaching
        above it is an error rather than truncated.

    Returns
    -------
    LineSpectrum
        ``(frequencies, amplitudes)``, one entry per line ``k = 1 ... K``.

    Raises
    ------
    InputError
        If ``spectrum`` is not a :class:`RoughnessSpectrum`, ``speed`` or ``bandwidth`` is not
        finite and positive, ``cutoff`` is negative or above every band, ``bandwidth`` is wider
        than a band, or the highest band reaches above ``fmax``.

    Examples
    --------
    >>> lines = line_amplitudes(CORRUGATED_140)
    >>> lines.frequencies[:3].tolist(), lines.frequencies.size
    ([5.0, 10.0, 15.0], 1124)
    """
    validation.instance("spectrum", spectrum, RoughnessSpectrum)
    speed = validation.positive("speed", speed)
    bandwidth = validation.positive("bandwidth", bandwidth)
    cutoff = validation.non_negative("cutoff", cutoff)
    edges = spectrum.band_edges(speed)
    if fmax is not None:
        fmax = validation.positive("fmax", fmax)
        if edges[-1] > fmax:
            raise validation.error(
                "fmax",
                f"below the upper edge {edges[-1]:.6g} Hz of the highest band at speed "
                f"{speed:.6g} m/s, got {fmax!r} Hz",
            )
    active = _check_bandwidth(spectrum, speed, bandwidth, cutoff)
    count = int(math.ceil(edges[-1] / bandwidth))
    frequencies = np.arange(1, count + 1) * bandwidth
    frequencies = frequencies[frequencies < edges[-1]]
    band = np.searchsorted(edges, frequencies, side="right") - 1
    inside = (band >= 0) & (band < spectrum.bands.size)
    lines_per_band = np.bincount(band[inside], minlength=spectrum.bands.size)
    if np.any(lines_per_band[active] == 0):  # cannot happen when bandwidth <= every width
        raise validation.error("bandwidth", f"leaves a band without a line, got {bandwidth!r} Hz")
    per_line = np.zeros(spectrum.bands.size)
    per_line[active] = 2.0 * spectrum.mean_squares()[active] / lines_per_band[active]
    amplitudes = np.zeros(frequencies.size)
    amplitudes[inside] = np.sqrt(per_line[band[inside]])
    amplitudes[frequencies < cutoff] = 0.0
    return LineSpectrum(frequencies, amplitudes)


def random_phases(seed, count):
    """The random line phases for a seed: the draw that defines a generated series.

    Exactly ``numpy.random.default_rng(seed).uniform(-pi, pi, size=count)``: one phase per line
    ``k = 1 ... count`` in ascending frequency, including lines whose amplitude is zero. Because
    the generator's doubles come in sequence, a longer line spectrum (a finer ``dt`` or a spectrum
    reaching higher) keeps the phases of the lines the shorter one had.

    Parameters
    ----------
    seed : None, int, array_like of int, numpy.random.SeedSequence or numpy.random.Generator
        Anything :func:`numpy.random.default_rng` accepts; None draws fresh entropy. For an
        ensemble, ``numpy.random.SeedSequence(root).spawn(R)`` gives one seed per realisation.
    count : int
        Number of lines.

    Returns
    -------
    numpy.ndarray, shape (count,)
        Phases in [-pi, pi), rad.

    Raises
    ------
    InputError
        If ``seed`` is not accepted by :func:`numpy.random.default_rng` or ``count`` is negative.

    Examples
    --------
    >>> import numpy as np
    >>> p = random_phases(1, 3)
    >>> bool(np.all((-np.pi <= p) & (p < np.pi))), p.shape
    (True, (3,))
    """
    count = validation.integer("count", count, minimum=0)
    try:
        rng = np.random.default_rng(seed)
    except (TypeError, ValueError) as exc:
        raise validation.error(
            "seed", f"not a valid seed for numpy.random.default_rng ({exc}), got {seed!r}"
        ) from exc
    return rng.uniform(-np.pi, np.pi, size=int(count))


def synthesise(amplitudes, phases, n):
    """One period of the series ``r_i = sum_k a_k cos(2 pi k i / n + phi_k)`` by inverse FFT.

    With lines at ``f_k = k / (n dt)`` this is ``r(t_i)`` at ``t_i = i dt``, ``i = 0 ... n-1``;
    the series repeats with period ``n dt``. Vectorised over leading axes of ``phases``, so many
    realisations (one phase vector each) share one call.

    Parameters
    ----------
    amplitudes : array_like, shape (K,)
        Cosine amplitude of line ``k = 1 ... K``, m.
    phases : array_like, shape (..., K)
        Phase of each line, rad.
    n : int
        Samples per period; ``n > 2K`` so that every line is below the Nyquist frequency.

    Returns
    -------
    numpy.ndarray, shape (..., n)
        The series.

    Raises
    ------
    InputError
        If the shapes disagree, a value is not finite, or ``n <= 2K``.

    Examples
    --------
    >>> r = synthesise([0.0, 1.0], [0.0, 0.0], 8)  # a unit cosine on line 2
    >>> (np.round(r, 12) + 0.0).tolist()  # + 0.0 turns -0.0 into 0.0
    [1.0, 0.0, -1.0, 0.0, 1.0, 0.0, -1.0, 0.0]
    """
    amplitudes = _vector("amplitudes", amplitudes)
    phases = np.asarray(phases, dtype=float)
    if phases.ndim < 1 or phases.shape[-1] != amplitudes.size:
        raise validation.error(
            "phases",
            f"expected shape (..., {amplitudes.size}) to match amplitudes, got {phases.shape}",
        )
    if not np.all(np.isfinite(phases)):
        raise validation.error("phases", "must be finite, got NaN or infinity")
    if int(n) != n or n <= 2 * amplitudes.size:
        raise validation.error(
            "n",
            f"must be an integer above 2K = {2 * amplitudes.size} (lines below Nyquist), got {n!r}",
        )
    n = int(n)
    lines = amplitudes.size
    coefficients = np.zeros(phases.shape[:-1] + (n // 2 + 1,), dtype=complex)
    # irfft: r_i = (1/n) [Z_0 + 2 Re sum_k Z_k e^(2 pi i k i/n)], so Z_k = (n/2) a_k e^(i phi_k)
    coefficients[..., 1 : lines + 1] = (0.5 * n) * amplitudes * np.exp(1j * phases)
    return scipy.fft.irfft(coefficients, n=n, axis=-1)


def period_samples(bandwidth, dt):
    """Samples per period of a generated series: ``N = round(1 / (bandwidth * dt))``.

    The lines are then at ``k / (N dt)``, exactly ``k * bandwidth`` when ``1 / (bandwidth dt)`` is
    an integer (e.g. 5 Hz with dt = 2, 10 or 20 us) and otherwise within ``1/(2N)`` of it.

    Examples
    --------
    >>> period_samples(5.0, 2e-6)   # 0.2 s at 2 us: lines every 5 Hz
    100000
    """
    return max(int(round(1.0 / (bandwidth * dt))), 1)


def generate(
    spectrum,
    dt,
    duration,
    *,
    speed=DEFAULT_SPEED,
    seed=None,
    bandwidth=5.0,
    cutoff=50.0,
    fade_in=None,
):
    """Random roughness time series from a one-third-octave spectrum (section 5).

    The paper's method: :func:`line_amplitudes` spreads each band's power evenly over lines
    ``bandwidth`` apart (zero below ``cutoff``), :func:`random_phases` gives each line a phase
    uniform in (-pi, pi), and :func:`synthesise` inverse-FFTs them to one period of
    ``N = round(1 / (bandwidth * dt))`` samples. The line spacing used is ``1 / (N dt)``, which
    is ``bandwidth`` exactly when ``1 / (bandwidth dt)`` is an integer.

    The series is periodic with period ``N dt`` (0.2 s for 5 Hz lines). It is returned at
    ``t_i = i dt`` for ``i = 0 ... round(duration / dt)``: a shorter duration is the first part of
    the period, a longer one repeats it. Note that the last sample is at ``t = duration``, so for
    exactly one period (e.g. for :func:`wheelrail.spectra.third_octave`) take ``r[:N]``.

    Parameters
    ----------
    spectrum : RoughnessSpectrum or None
        The band levels; None means :data:`CORRUGATED_140`.
    dt : float
        Time step, s. The spectrum's highest band at ``speed`` must end at or below the Nyquist
        frequency ``1 / (2 dt)``.
    duration : float
        Length of the series, s.
    speed : float, optional
        Train speed ``V``, m/s (default 140 km/h, the paper's).
    seed : optional
        Seed for :func:`random_phases` (int, SeedSequence, Generator or None). The same seed
        gives a bit-identical series.
    bandwidth : float, optional
        Line spacing, Hz (5 Hz in the paper).
    cutoff : float, optional
        Lines below this frequency are zero, Hz (50 Hz in the paper).
    fade_in : float, optional
        Length of a raised-cosine fade-in ``w(t) = (1 - cos(pi t / fade_in)) / 2`` for
        ``t < fade_in``, s, which lets the simulation start from static equilibrium without a
        start-up transient. None or 0: no fade.

    Returns
    -------
    numpy.ndarray, shape (round(duration / dt) + 1,)
        Roughness ``r(t_i)``, m, in the paper's sign convention (eq. (7a): negative is an
        asperity).

    Raises
    ------
    InputError
        If ``dt``, ``duration`` or ``speed`` is not finite and positive, ``dt`` is too coarse for
        the highest band, ``bandwidth`` is wider than the narrowest band, ``fade_in`` is
        negative, or the seed is invalid.

    Examples
    --------
    >>> r = generate(CORRUGATED_140, 2e-6, 0.11, seed=1)
    >>> r.shape
    (55001,)
    >>> bool(np.array_equal(r, generate(CORRUGATED_140, 2e-6, 0.11, seed=1)))
    True
    """
    if spectrum is None:
        spectrum = CORRUGATED_140
    validation.instance("spectrum", spectrum, RoughnessSpectrum)
    dt = validation.positive("dt", dt)
    duration = validation.positive("duration", duration)
    speed = validation.speed(speed)
    bandwidth = validation.positive("bandwidth", bandwidth)
    if fade_in is not None:
        fade_in = validation.non_negative("fade_in", fade_in)
    top = float(spectrum.band_edges(speed)[-1])
    nyquist = 0.5 / dt
    if top > nyquist:
        raise validation.error(
            "dt",
            f"too coarse: the highest band reaches {top:.6g} Hz at speed {speed:.6g} m/s, above "
            f"the Nyquist frequency {nyquist:.6g} Hz (use dt <= {0.5 / top:.6g} s), got {dt!r} s",
        )
    # the requested spacing first, so that an error names the value the caller gave
    _check_bandwidth(spectrum, speed, bandwidth, validation.non_negative("cutoff", cutoff))
    n_period = period_samples(bandwidth, dt)
    lines = line_amplitudes(
        spectrum, speed=speed, bandwidth=1.0 / (n_period * dt), cutoff=cutoff, fmax=nyquist
    )
    phases = random_phases(seed, lines.amplitudes.size)
    period = synthesise(lines.amplitudes, phases, n_period)
    samples = int(round(duration / dt)) + 1
    series = np.resize(period, samples)  # repeats the period as often as needed
    if fade_in:
        # Only the samples that can lie in the ramp (t_i = i dt < fade_in for i <= fade_in / dt):
        # the same arithmetic on the same samples as over the whole record, without two
        # record-length temporaries (160 MB for a 20 s record at 2 us).
        head = min(samples, int(fade_in / dt) + 2)
        t = dt * np.arange(head)
        ramp = t < fade_in
        series[:head][ramp] *= 0.5 * (1.0 - np.cos(np.pi * t[ramp] / fade_in))
    return series


def from_profile(x, r, speed, dt):
    """A measured spatial roughness profile as a time series at train speed ``V`` (eq. (7a)).

    The contact point passes position ``x[0] + V t`` at time ``t``; the profile is interpolated
    (cubic spline) at ``t_i = i dt`` for ``i = 0 ... floor((x[-1] - x[0]) / (V dt))``.

    Parameters
    ----------
    x : array_like, shape (M,)
        Positions along the rail, m, strictly increasing.
    r : array_like, shape (M,)
        Roughness at ``x``, m, in the paper's convention (negative is an asperity; a measured
        surface height ``h``, positive up, is ``r = -h``).
    speed : float
        Train speed ``V``, m/s.
    dt : float
        Time step, s. ``V dt`` must not exceed the mean profile spacing: a coarser time series
        would alias wavelengths shorter than ``2 V dt``; low-pass filter and decimate the profile
        first.

    Returns
    -------
    numpy.ndarray
        Roughness ``r(t_i)``, m.

    Raises
    ------
    InputError
        If ``x`` and ``r`` differ in length, have fewer than 2 samples or non-finite values,
        ``x`` is not strictly increasing, ``speed`` or ``dt`` is not finite and positive, the
        profile is shorter than one step, or ``V dt`` is coarser than the profile spacing.

    Examples
    --------
    >>> x = np.linspace(0.0, 1.0, 1001)  # 1 mm spacing
    >>> series = from_profile(x, 1e-6 * np.sin(2 * np.pi * x / 0.05), speed=40.0, dt=2e-5)
    >>> series.shape  # 1 m at 0.8 mm per step
    (1251,)
    """
    x = _vector("x", x)
    r = _vector("r", r)
    if x.size != r.size:
        raise validation.error("r", f"expected the length of x ({x.size}), got {r.size} values")
    if x.size < 2:
        raise validation.error("x", f"expected at least 2 samples, got {x.size}")
    if np.any(np.diff(x) <= 0.0):
        i = int(np.argmax(np.diff(x) <= 0.0))
        raise validation.error(
            "x", f"must be strictly increasing, got x[{i}] = {x[i]!r}, x[{i + 1}] = {x[i + 1]!r}"
        )
    speed = validation.speed(speed)
    dt = validation.positive("dt", dt)
    step = speed * dt
    length = x[-1] - x[0]
    spacing = length / (x.size - 1)
    if step > spacing * (1.0 + 1e-9):  # 1e-9: a step equal to the spacing, up to rounding
        raise validation.error(
            "dt",
            f"too coarse for the profile: V dt = {step:.6g} m exceeds its mean spacing "
            f"{spacing:.6g} m, so short wavelengths would alias (use dt <= "
            f"{spacing / speed:.6g} s or low-pass filter and decimate the profile), got {dt!r} s",
        )
    samples = int(math.floor(length / step * (1.0 + 1e-12))) + 1  # 1e-12: rounding of length
    position = np.minimum(x[0] + step * np.arange(samples), x[-1])
    return CubicSpline(x, r)(position)
