"""Ship-motion input signals for the tether FMU: sheave heave records and synthetic seas.

Every reader and generator returns a :class:`ShipMotion`: sheave heave, its velocity and
its acceleration on a uniform time grid, in SI units (s, m, m/s, m/s²), **heave positive
UP** (the usual seakeeping frame).  The tether model uses z positive DOWN; the coupling
code converts once, in one place (``Z_S = -heave``).

Conventions used throughout:

- one-sided spectral densities S(f) in m²/Hz over frequency f in Hz, variance = ∫ S df;
- significant sheave motion ``Hs = 4·std(heave)``;
- a realisation of a spectrum is ``heave(t) = Re Σ_k Z_k exp(i 2π f_k t)`` on the FFT grid
  ``f_k = k/(n·dt)``, so velocity and acceleration follow exactly (``i2πf``, ``-(2πf)²``)
  and the record is periodic over its ``n`` samples.
"""

from __future__ import annotations

import csv
import math
import os
import re
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
from scipy import fft as sfft
from scipy.interpolate import make_interp_spline

STANDARD_GRAVITY = 9.80665  # m/s², the value of the unit "g"

_TIME_UNITS = {"s": 1.0, "sec": 1.0, "second": 1.0, "seconds": 1.0, "ms": 1.0e-3}
_HEAVE_UNITS = {"m": 1.0, "cm": 1.0e-2, "mm": 1.0e-3}
_ACCELERATION_UNITS = {
    "m/s2": 1.0, "ms-2": 1.0, "m.s-2": 1.0, "m/sec2": 1.0,
    "cm/s2": 1.0e-2, "mm/s2": 1.0e-3, "g": STANDARD_GRAVITY,
}
_UNITS = {"time": _TIME_UNITS, "heave": _HEAVE_UNITS, "acceleration": _ACCELERATION_UNITS}
FORCE_UNITS = {"N": 1.0, "kN": 1.0e3}
"""Force units :func:`read_columns` accepts → N (case-insensitive, like every unit here)."""
VELOCITY_UNITS = {"m/s": 1.0, "ms-1": 1.0, "m.s-1": 1.0, "cm/s": 1.0e-2, "mm/s": 1.0e-3}
"""Velocity units → m/s."""
ACCELERATION_UNITS = _ACCELERATION_UNITS
"""Acceleration units → m/s² (``g`` = 9.80665 m/s²)."""
# Column-name words that give a column's role when its header carries no known unit.
_NAME_WORDS = {
    "time": {"t", "time"},
    "acceleration": {"acc", "accel", "acceleration", "az"},
    "heave": {"heave", "z", "displacement", "disp"},
}
_KINDS = ("heave", "acceleration")


# ---------------------------------------------------------------------------------------
# The record type
# ---------------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class ShipMotion:
    """Sheave motion on a uniform time grid.

    time [s] (uniform step), heave [m] positive UP, velocity [m/s] = d(heave)/dt,
    acceleration [m/s²] = d²(heave)/dt².  Arrays are 1-D float64 of equal length ≥ 2,
    all finite; the constructor checks this and raises ``ValueError`` otherwise.
    """

    time: np.ndarray
    heave: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray

    def __post_init__(self) -> None:
        names = ("time", "heave", "velocity", "acceleration")
        for name in names:
            array = np.array(getattr(self, name), dtype=float)
            if array.ndim != 1 or not np.all(np.isfinite(array)):
                raise ValueError(f"ShipMotion.{name} must be a finite 1-D array")
            array.setflags(write=False)
            object.__setattr__(self, name, array)
        lengths = {len(getattr(self, name)) for name in names}
        if len(lengths) != 1 or len(self.time) < 2:
            raise ValueError(f"ShipMotion arrays must share one length >= 2, got {lengths}")
        step = self.dt
        if step <= 0.0:
            raise ValueError("ShipMotion.time must increase")
        grid = self.time[0] + step * np.arange(len(self.time))
        if np.max(np.abs(self.time - grid)) > 1.0e-6 * step:
            raise ValueError("ShipMotion.time must be uniformly spaced")

    @property
    def dt(self) -> float:
        """Time step [s]."""
        return float(self.time[-1] - self.time[0]) / (len(self.time) - 1)

    @property
    def significant_height(self) -> float:
        """Significant sheave motion 4·std(heave) [m]."""
        return 4.0 * float(np.std(self.heave))

    def scaled(self, factor: float) -> ShipMotion:
        """The same motion with heave, velocity and acceleration multiplied by ``factor``."""
        return ShipMotion(self.time, factor * self.heave, factor * self.velocity,
                          factor * self.acceleration)

    def to_csv(self, path: str | os.PathLike) -> Path:
        """Write ``time [s],heave [m],velocity [m/s],acceleration [m/s2]`` atomically.

        The rows go to a temporary file in the target folder, which then replaces
        ``path`` (``os.replace``), so a reader never sees a half-written file.  Read it
        back with ``read_record(path, kind="heave")`` (or ``kind="acceleration"``).
        """
        path = Path(path)
        table = np.column_stack([self.time, self.heave, self.velocity, self.acceleration])
        handle = tempfile.NamedTemporaryFile(
            "w", dir=path.parent, prefix=f".{path.name}.", suffix=".tmp", delete=False,
            newline="")
        try:
            with handle:
                handle.write("time [s],heave [m],velocity [m/s],acceleration [m/s2]\n")
                np.savetxt(handle, table, fmt="%.12g", delimiter=",")
                handle.flush()
                os.fsync(handle.fileno())
            os.replace(handle.name, path)
        except BaseException:
            Path(handle.name).unlink(missing_ok=True)
            raise
        return path


# ---------------------------------------------------------------------------------------
# Differentiation and integration
# ---------------------------------------------------------------------------------------

def butterworth_highpass_gain(frequency: np.ndarray, corner_hz: float,
                              order: int = 4) -> np.ndarray:
    """Zero-phase gain |B(f)|² = 1/(1 + (f_c/f)^(2n)) of an order-n Butterworth high-pass.

    This is the gain ``scipy.signal.sosfiltfilt`` applies with that filter (forward and
    backward pass).  Zero at f = 0.  frequency and corner_hz in Hz.
    """
    frequency = np.abs(np.asarray(frequency, dtype=float))
    gain = np.zeros_like(frequency)
    positive = frequency > 0.0
    gain[positive] = 1.0 / (1.0 + (corner_hz / frequency[positive]) ** (2 * order))
    return gain


def integrate_acceleration(acceleration: np.ndarray, dt: float, *,
                           highpass_hz: float = 0.04,
                           order: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """Velocity [m/s] and heave [m] from heave acceleration [m/s²], drift removed.

    Method (frequency domain, zero phase):

    1. remove the mean of ``a`` and zero-pad it to at least twice its length (so the
       FFT convolution does not wrap around), ``A(f) = FFT(a)``;
    2. ``V(f) = G(f)·A(f)/(i2πf)`` and ``X(f) = G(f)·A(f)/(i2πf)²`` with
       ``G = butterworth_highpass_gain(f, highpass_hz, order)`` — the gain of a zero-phase
       Butterworth high-pass (``sosfiltfilt``) — and ``V(0) = X(0) = 0``;
    3. inverse FFT, keep the first ``len(a)`` samples.

    The integration is exact for every Fourier component (no trapezoid error, no phase
    error); the only change to the signal is the gain G, which removes the drift that
    sensor bias and the unknown integration constants would cause.  At the default
    corner (0.04 Hz, order 4) G = 0.9993 at 0.1 Hz and > 0.9999 above 0.15 Hz: wave-band
    amplitudes are kept within 0.1 %.  Near each end of the record the missing data
    before/after make the result less accurate: errors exceed 1 % of the amplitude only
    within about 3/f_c (75 s at the default) of either end — trim or ramp that span.
    ``v`` and ``x`` are consistent: x' = v exactly in the Fourier sense.

    Raises ``ValueError`` if the record is shorter than 6/f_c (no usable interior) or
    the corner is not below the Nyquist frequency.
    """
    acceleration = np.asarray(acceleration, dtype=float)
    n = len(acceleration)
    _check_highpass(n, dt, highpass_hz)
    n_fft = sfft.next_fast_len(2 * n, real=True)
    frequency = np.fft.rfftfreq(n_fft, dt)
    spectrum = sfft.rfft(acceleration - acceleration.mean(), n_fft)
    gain = butterworth_highpass_gain(frequency, highpass_hz, order)
    inverse = np.zeros(len(frequency), dtype=complex)  # 1/(i2πf), 0 at f = 0
    inverse[1:] = 1.0 / (2j * np.pi * frequency[1:])
    velocity_spectrum = gain * inverse * spectrum
    velocity = sfft.irfft(velocity_spectrum, n_fft)[:n]
    heave = sfft.irfft(inverse * velocity_spectrum, n_fft)[:n]
    return velocity, heave


def _check_highpass(n: int, dt: float, highpass_hz: float) -> None:
    if not 0.0 < highpass_hz < 0.5 / dt:
        raise ValueError(f"high-pass corner {highpass_hz} Hz must lie in (0, Nyquist "
                         f"{0.5 / dt:g} Hz)")
    if n * dt < 6.0 / highpass_hz:
        raise ValueError(f"record of {n * dt:g} s is shorter than 6/f_c = "
                         f"{6.0 / highpass_hz:g} s needed to remove drift with a "
                         f"{highpass_hz:g} Hz high-pass; raise highpass_hz or give a "
                         f"longer record")


def differentiate_heave(heave: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Velocity [m/s] and acceleration [m/s²] from heave [m] by spline differentiation.

    Fits the quintic interpolating spline (``scipy.interpolate.make_interp_spline``,
    k = 5, not-a-knot ends) through the samples and evaluates its first and second
    derivatives at the samples.  Accurate to O(dt⁴)/O(dt³) for smooth signals, at the
    ends too.  It does not smooth: noise in a measured heave record is amplified by
    (2πf)² in the acceleration, so low-pass noisy records first.  Needs ≥ 6 samples.
    """
    heave = np.asarray(heave, dtype=float)
    if len(heave) < 6:
        raise ValueError(f"spline differentiation needs >= 6 samples, got {len(heave)}")
    times = dt * np.arange(len(heave))
    spline = make_interp_spline(times, heave, k=5)
    return spline.derivative(1)(times), spline.derivative(2)(times)


# ---------------------------------------------------------------------------------------
# Readers for measured records
# ---------------------------------------------------------------------------------------

class SignalFileError(ValueError):
    """A measured record that cannot be used.

    Message ``<file>: line <n>: <problem>``; the parts are also attributes ``path``,
    ``line`` (1-based, counting every physical line) and ``problem``.
    """

    def __init__(self, path: str | os.PathLike, line: int, problem: str) -> None:
        self.path = Path(path)
        self.line = line
        self.problem = problem
        super().__init__(f"{self.path}: line {line}: {problem}")


@dataclass(frozen=True)
class _Column:
    """One header entry: the name, the unit text (None if absent) and the role."""

    name: str
    unit: str | None
    role: str | None


@dataclass(frozen=True)
class _Table:
    """The raw numeric content of a record file."""

    path: Path
    header: list[_Column] | None
    header_line: int
    rows: list[list[str]]
    lines: list[int]


def read_record(path: str | os.PathLike, *, delimiter: str | None = None,
                time_column: int | str | None = None, column: int | str | None = None,
                kind: str | None = None, unit: str | None = None,
                time_unit: str | None = None, positive: str = "up",
                dt: float | None = None, gap_factor: float = 3.0, min_samples: int = 16,
                highpass_hz: float = 0.04) -> ShipMotion:
    """Read a measured sheave record (heave or heave acceleration) into a ShipMotion.

    File format: text, one sample per line; ``#`` lines and blank lines are skipped.
    ``delimiter``: ``","`` (CSV, quoted fields allowed) or ``"whitespace"``; default from
    the suffix (``.csv`` → CSV, anything else → whitespace).  The first other line is a
    header if any of its fields is not a number, e.g. ``time [s], heave [m]`` or
    ``t(s) acc(m/s2)``: each entry is a name and an optional unit in ``[]`` or ``()``.

    Units: time s, sec, ms; heave m, cm, mm; acceleration m/s2 (also m/s^2, m/s²,
    m s-2), cm/s2, mm/s2, g (= 9.80665 m/s²).  A column's role (time, heave,
    acceleration) comes from its unit, else from its name (t/time; heave/z/
    displacement; acc/accel/acceleration).

    Keyword options fill in or pick what the header does not say:

    - ``time_column``, ``column``: a 0-based index or a header name (case-insensitive).
      Defaults: the time column is the one with a time role (index 0 without header);
      the data column is the single non-time column with a heave or acceleration role
      (index 1 without header).
    - ``kind``: ``"heave"`` or ``"acceleration"``; must agree with the header's unit.
    - ``unit``, ``time_unit``: the units when the header gives none; must agree with
      the header's when both are given.  Time without a unit is taken in seconds.
    - ``positive``: ``"up"`` (default) or ``"down"`` — the record's sign convention;
      a ``"down"`` record is negated so the result is heave-up.

    Sampling: steps greater than ``gap_factor`` × the median step are gaps (an error).
    If every sample lies within 1 % of a step of the uniform grid through the first and
    last sample, the values are kept on that grid; otherwise (or when ``dt`` is given)
    the record is linearly interpolated onto a uniform grid of step ``dt`` (default: the
    median step) from the first sample time.

    Derived signals: from heave, velocity and acceleration by :func:`differentiate_heave`;
    from acceleration, velocity and heave by :func:`integrate_acceleration` with
    ``highpass_hz`` (zero-mean heave, edge transients as documented there).  A heave
    record keeps its mean (datum) as measured.

    Raises :class:`SignalFileError` (a ``ValueError``) naming the file, the line and the
    problem for: missing columns, unknown or conflicting units, values that are not
    finite numbers, repeated or decreasing time, gaps, fewer than ``min_samples`` samples,
    a record too short to integrate.  Bad option values raise ``ValueError``.
    """
    if kind is not None and kind not in _KINDS:
        raise ValueError(f"kind must be one of {_KINDS}, got {kind!r}")
    if positive not in ("up", "down"):
        raise ValueError(f"positive must be 'up' or 'down', got {positive!r}")
    if gap_factor <= 1.0 or min_samples < 6 or (dt is not None and dt <= 0.0):
        raise ValueError(f"need gap_factor > 1, min_samples >= 6, dt > 0; got "
                         f"{gap_factor}, {min_samples}, {dt}")
    table = _load_table(Path(path), delimiter)
    time_index = _time_column(table, time_column)
    data_index = _data_column(table, column, kind, time_index)
    kind = _column_kind(table, data_index, kind)
    time_scale = _unit_scale(table, time_index, "time", time_unit, default="s")
    data_scale = _unit_scale(table, data_index, kind, unit, default=None)
    times = _parse_column(table, time_index) * time_scale
    values = _parse_column(table, data_index) * data_scale
    if positive == "down":
        values = -values
    _check_sampling(table, times, gap_factor, min_samples)
    grid, values = _uniform_grid(times, values, dt)
    try:
        return _motion_from(kind, grid, values, highpass_hz)
    except ValueError as error:
        raise SignalFileError(table.path, table.lines[-1], str(error)) from error


def _load_table(path: Path, delimiter: str | None) -> _Table:
    if delimiter is None:
        delimiter = "," if path.suffix.lower() == ".csv" else "whitespace"
    if delimiter not in (",", "whitespace"):
        raise ValueError(f"delimiter must be ',' or 'whitespace', got {delimiter!r}")
    header, header_line, rows, lines = None, 0, [], []
    with open(path, newline="") as handle:
        for number, text in enumerate(handle, start=1):
            if not text.strip() or text.lstrip().startswith("#"):
                continue
            fields = _split(text, delimiter)
            if not rows and header is None and not all(map(_is_number, fields)):
                header, header_line = _parse_header(text, delimiter), number
                continue
            rows.append(fields)
            lines.append(number)
    if not rows:
        raise SignalFileError(path, max(header_line, 1), "no data rows")
    return _Table(path, header, header_line, rows, lines)


def _split(text: str, delimiter: str) -> list[str]:
    if delimiter == ",":
        return [field.strip() for field in next(csv.reader([text]))]
    return text.split()


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


# A header entry: a name, then optionally a unit in [] or (): "time [s]", "acc(m/s2)".
_UNIT_PART = r"\s*(?:[\[(]\s*(?P<unit>[^\[\]()]*?)\s*[\])])?"
_CSV_ENTRY = re.compile(r"^\s*(?P<name>[^\[\]()]*?)" + _UNIT_PART + r"\s*$")
_TEXT_ENTRY = re.compile(r"(?P<name>[^\s\[\]()]+)" + _UNIT_PART)


def _parse_header(text: str, delimiter: str) -> list[_Column]:
    if delimiter == ",":
        matches = [_CSV_ENTRY.match(field) for field in next(csv.reader([text]))]
    else:
        matches = list(_TEXT_ENTRY.finditer(text))
    return [_column(m["name"] if m else "", m["unit"] if m else None) for m in matches]


def _column(name: str, unit: str | None) -> _Column:
    unit = unit if unit else None
    return _Column(name, unit, _unit_role(unit) or _name_role(name))


def _normalise_unit(unit: str) -> str:
    unit = unit.strip().lower().replace(" ", "").replace("**", "").replace("^", "")
    return unit.replace("²", "2")


def _unit_role(unit: str | None) -> str | None:
    if unit is None:
        return None
    key = _normalise_unit(unit)
    return next((role for role, table in _UNITS.items() if key in table), None)


def _name_role(name: str) -> str | None:
    words = set(re.split(r"[^a-z0-9]+", name.lower()))
    return next((role for role, names in _NAME_WORDS.items() if words & names), None)


def _resolve_index(table: _Table, choice: int | str, what: str) -> int:
    if isinstance(choice, int):
        if choice < 0:
            raise ValueError(f"{what} column index must be >= 0, got {choice}")
        return choice
    names = [col.name.lower() for col in table.header or []]
    if choice.lower() not in names:
        raise SignalFileError(table.path, max(table.header_line, 1),
                              f"missing column: no {what} column named {choice!r} "
                              f"(header has {names or 'no names'})")
    return names.index(choice.lower())


def _time_column(table: _Table, choice: int | str | None) -> int:
    if choice is not None:
        return _resolve_index(table, choice, "time")
    if table.header is None:
        return 0
    roles = [col.role for col in table.header]
    if "time" not in roles:
        raise SignalFileError(table.path, table.header_line,
                              "missing column: no time column (name t/time or a time "
                              "unit); give time_column=")
    return roles.index("time")


def _data_column(table: _Table, choice: int | str | None, kind: str | None,
                 time_index: int) -> int:
    if choice is not None:
        return _resolve_index(table, choice, "data")
    if table.header is None:
        return 1
    wanted = (kind,) if kind else _KINDS
    candidates = [i for i, col in enumerate(table.header)
                  if i != time_index and col.role in wanted]
    if len(candidates) != 1:
        names = [table.header[i].name for i in candidates]
        problem = (f"ambiguous columns {names}: give column= or kind=" if candidates
                   else f"missing column: no {' or '.join(wanted)} column in the header")
        raise SignalFileError(table.path, table.header_line, problem)
    return candidates[0]


def _header_entry(table: _Table, index: int) -> _Column:
    """The header entry of a column; a blank one for headerless files or extra columns."""
    if table.header and index < len(table.header):
        return table.header[index]
    return _Column(f"#{index}", None, None)


def _column_kind(table: _Table, index: int, kind: str | None) -> str:
    role = _header_entry(table, index).role
    line = max(table.header_line, 1)
    if kind is not None and role in _KINDS and role != kind:
        raise SignalFileError(table.path, line, f"column {index} is {role} by its header "
                                                f"but kind={kind!r} was given")
    if kind is None and role not in _KINDS:
        raise SignalFileError(table.path, line, f"cannot tell whether column {index} is "
                                                f"heave or acceleration; give kind=")
    return kind or role


def _unit_scale(table: _Table, index: int, role: str, option: str | None,
                default: str | None) -> float:
    header_unit = _header_entry(table, index).unit
    line = max(table.header_line, 1)
    if header_unit and option and _normalise_unit(header_unit) != _normalise_unit(option):
        raise SignalFileError(table.path, line, f"column {index} has unit {header_unit!r} "
                                                f"in the header but {option!r} was given")
    unit = header_unit or option or default
    if unit is None:
        raise SignalFileError(table.path, line, f"no unit for column {index} ({role}); "
                                                f"give unit=")
    scale = _UNITS[role].get(_normalise_unit(unit))
    if scale is None:
        raise SignalFileError(table.path, line, f"unknown {role} unit {unit!r} for column "
                                                f"{index} (known: {', '.join(_UNITS[role])})")
    return scale


def _parse_column(table: _Table, index: int) -> np.ndarray:
    name = _header_entry(table, index).name
    values = np.empty(len(table.rows))
    for k, (fields, line) in enumerate(zip(table.rows, table.lines)):
        if index >= len(fields):
            raise SignalFileError(table.path, line, f"missing column: {len(fields)} fields, "
                                                    f"column {index} ({name}) absent")
        try:
            values[k] = float(fields[index])
        except ValueError:
            raise SignalFileError(table.path, line, f"unparsable value {fields[index]!r} "
                                                    f"in column {name}") from None
        if not math.isfinite(values[k]):
            raise SignalFileError(table.path, line, f"non-finite value {fields[index]!r} "
                                                    f"in column {name}")
    return values


def _check_sampling(table: _Table, times: np.ndarray, gap_factor: float,
                    min_samples: int) -> None:
    if len(times) < min_samples:
        raise SignalFileError(table.path, table.lines[-1], f"too few samples: {len(times)}, "
                                                           f"at least {min_samples} needed")
    steps = np.diff(times)
    bad = np.flatnonzero(steps <= 0.0)
    if bad.size:
        k = bad[0] + 1
        what = "repeated" if steps[bad[0]] == 0.0 else "non-monotonic (decreasing)"
        raise SignalFileError(table.path, table.lines[k], f"{what} time {times[k]:g} s "
                                                          f"after {times[k - 1]:g} s")
    median = float(np.median(steps))
    gaps = np.flatnonzero(steps > gap_factor * median)
    if gaps.size:
        k = gaps[0] + 1
        raise SignalFileError(table.path, table.lines[k],
                              f"gap of {steps[gaps[0]]:g} s before time {times[k]:g} s "
                              f"exceeds {gap_factor:g} x the median step {median:g} s")


def _uniform_grid(times: np.ndarray, values: np.ndarray,
                  dt: float | None) -> tuple[np.ndarray, np.ndarray]:
    if dt is None:
        step = (times[-1] - times[0]) / (len(times) - 1)
        grid = times[0] + step * np.arange(len(times))
        if np.max(np.abs(times - grid)) <= 0.01 * step:
            return grid, values
        dt = float(np.median(np.diff(times)))
    count = int(math.floor((times[-1] - times[0]) / dt * (1.0 + 1e-12))) + 1
    grid = times[0] + dt * np.arange(count)
    return grid, np.interp(grid, times, values)


def _motion_from(kind: str, time: np.ndarray, values: np.ndarray,
                 highpass_hz: float) -> ShipMotion:
    step = float(time[-1] - time[0]) / (len(time) - 1)
    if kind == "heave":
        velocity, acceleration = differentiate_heave(values, step)
        return ShipMotion(time, values, velocity, acceleration)
    velocity, heave = integrate_acceleration(values, step, highpass_hz=highpass_hz)
    return ShipMotion(time, heave, velocity, values)


def read_columns(path: str | os.PathLike, units: dict[str, dict[str, float]], *,
                 delimiter: str | None = None, min_samples: int = 16,
                 tolerance: float = 0.01) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Time [s] and named columns in SI units from a record with a header, uniformly
    sampled (what the calibration needs of its records).

    The file is read like :func:`read_record` reads one (``#`` and blank lines skipped,
    ``delimiter`` ``","`` or ``"whitespace"``, default from the suffix; the first other
    line is the header, each entry a name and a unit in ``[]`` or ``()``, e.g. the
    ``time [s],tension.top [N],…`` that ``tethersim run`` writes).  ``units`` maps each
    wanted column name (case-insensitive) to its accepted units, normalised text → SI
    factor (:data:`FORCE_UNITS`, :data:`VELOCITY_UNITS`, :data:`ACCELERATION_UNITS`);
    the time column (named t or time, or with a time unit; s, ms; seconds when it has
    no unit) is always read.

    Sampling: times must increase, with no gap over 3 × the median step, and every
    sample must lie within ``tolerance`` (1 %) of a step of the uniform grid through
    the first and last sample; the result is on that grid.  A record sampled otherwise
    is rejected, not resampled: interpolating a measured record smooths its noise and
    its jerks, which the fits would then see as the signal.

    Raises :class:`SignalFileError` naming the file and the line for a missing header,
    column or unit, an unknown unit, a value that is not a finite number, repeated,
    decreasing, gapped or non-uniform times, and fewer than ``min_samples`` samples.
    """
    table = _load_table(Path(path), delimiter)
    if table.header is None:
        raise SignalFileError(table.path, table.lines[0], "no header: expected column names "
                              "with units, e.g. 'time [s],tension.top [N]'")
    header_line = table.header_line
    roles = [column.role for column in table.header]
    if "time" not in roles:
        raise SignalFileError(table.path, header_line, "missing column: no time column "
                              "(named t or time, or with a time unit)")
    time_index = roles.index("time")
    names = [column.name.lower() for column in table.header]
    indices = {}
    for name in units:
        if name.lower() not in names:
            raise SignalFileError(table.path, header_line, f"missing column {name!r} (the "
                                  f"header has {', '.join(c.name for c in table.header)})")
        indices[name] = names.index(name.lower())
    scales = {}
    for name, accepted in units.items():
        unit = table.header[indices[name]].unit
        known = ", ".join(accepted)
        if unit is None:
            raise SignalFileError(table.path, header_line, f"no unit for column {name!r} in "
                                  f"the header, e.g. '{name} [{next(iter(accepted))}]' "
                                  f"(known: {known})")
        scale = {_normalise_unit(k): v for k, v in accepted.items()}.get(_normalise_unit(unit))
        if scale is None:
            raise SignalFileError(table.path, header_line, f"unknown unit {unit!r} for column "
                                  f"{name!r} (known: {known})")
        scales[name] = scale
    times = _parse_column(table, time_index) * _unit_scale(table, time_index, "time", None, "s")
    _check_sampling(table, times, 3.0, min_samples)
    step = (times[-1] - times[0]) / (len(times) - 1)
    grid = times[0] + step * np.arange(len(times))
    off = np.flatnonzero(np.abs(times - grid) > tolerance * step)
    if off.size:
        k = int(off[0])
        raise SignalFileError(table.path, table.lines[k], (
            f"non-uniform sampling: time {times[k]:.10g} s is "
            f"{abs(times[k] - grid[k]) / step:.2g} steps off the uniform grid of step "
            f"{step:.6g} s through the first and last samples (at most {tolerance:g} "
            f"allowed): the record must be uniformly sampled"))
    return grid, {name: _parse_column(table, index) * scales[name]
                  for name, index in indices.items()}


# ---------------------------------------------------------------------------------------
# Synthetic signals
# ---------------------------------------------------------------------------------------

def _time_grid(duration: float, dt: float) -> np.ndarray:
    if dt <= 0.0 or duration < dt:
        raise ValueError(f"need 0 < dt <= duration, got dt={dt}, duration={duration}")
    return dt * np.arange(int(round(duration / dt)) + 1)


def regular_wave(amplitude: float, period: float, duration: float, dt: float, *,
                 phase: float = 0.0) -> ShipMotion:
    """Regular sheave heave ``amplitude·sin(2πt/period + phase)`` over [0, duration].

    amplitude [m], period [s], duration [s], dt [s], phase [rad]; exact derivatives.
    """
    if period <= 0.0:
        raise ValueError(f"period must be positive, got {period}")
    time = _time_grid(duration, dt)
    omega = 2.0 * math.pi / period
    angle = omega * time + phase
    return ShipMotion(time, amplitude * np.sin(angle), amplitude * omega * np.cos(angle),
                      -amplitude * omega**2 * np.sin(angle))


def chirp(amplitude: float, f_start: float, f_end: float, duration: float,
          dt: float) -> ShipMotion:
    """Linear chirp ``amplitude·sin θ(t)``, θ = 2π(f_start t + (f_end - f_start) t²/(2 T)).

    The instantaneous frequency θ'/2π sweeps linearly from f_start to f_end [Hz] over
    [0, T], T = duration [s]; heave starts at 0 (velocity does not: use :func:`ramp_in`).  Exact
    derivatives: v = A θ' cos θ, a = A(θ'' cos θ - θ'² sin θ).
    """
    if min(f_start, f_end) <= 0.0:
        raise ValueError("chirp frequencies must be positive")
    time = _time_grid(duration, dt)
    rate = (f_end - f_start) / duration
    angle = 2.0 * math.pi * (f_start * time + 0.5 * rate * time**2)
    angle_rate = 2.0 * math.pi * (f_start + rate * time)
    angle_accel = 2.0 * math.pi * rate
    return ShipMotion(time, amplitude * np.sin(angle),
                      amplitude * angle_rate * np.cos(angle),
                      amplitude * (angle_accel * np.cos(angle)
                                   - angle_rate**2 * np.sin(angle)))


def ramp_in(motion: ShipMotion, duration: float) -> ShipMotion:
    """Fade a motion in over its first ``duration`` s with a C² window.

    w = s³(10 - 15 s + 6 s²), s = (t - t₀)/duration clipped to [0, 1] (quintic
    "smootherstep": w, w', w'' continuous, w' = w'' = 0 at both ends), so heave,
    velocity and acceleration start at 0 and stay continuous.  Derivatives follow by the
    product rule ((w z)' = w'z + w z', (w z)'' = w''z + 2w'z' + w z''), exactly.
    """
    if duration <= 0.0:
        raise ValueError(f"ramp duration must be positive, got {duration}")
    s = np.clip((motion.time - motion.time[0]) / duration, 0.0, 1.0)
    w = s**3 * (10.0 - 15.0 * s + 6.0 * s**2)
    dw = 30.0 * s**2 * (1.0 - s) ** 2 / duration
    ddw = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / duration**2
    return ShipMotion(motion.time, w * motion.heave,
                      dw * motion.heave + w * motion.velocity,
                      ddw * motion.heave + 2.0 * dw * motion.velocity
                      + w * motion.acceleration)


def jonswap_spectrum(frequency: np.ndarray, hs: float, tp: float,
                     gamma: float = 3.3) -> np.ndarray:
    """One-sided JONSWAP wave spectrum S(f) [m²/Hz] at frequency f [Hz].

    Shape (DNV-RP-C205 §3.5.5, in f):
    ``f⁻⁵ exp(-5/4 (f/f_p)⁻⁴) γ^exp(-(f - f_p)²/(2σ² f_p²))``, f_p = 1/tp,
    σ = 0.07 for f ≤ f_p and 0.09 above; normalised numerically so that
    ∫₀^∞ S df = Hs²/16 (exact, not the approximate A_γ = 1 - 0.287 ln γ factor).
    hs [m], tp [s], 1 ≤ gamma ≤ 10 (γ = 1 is Pierson-Moskowitz).
    """
    if hs < 0.0 or tp <= 0.0 or not 1.0 <= gamma <= 10.0:
        raise ValueError(f"need hs >= 0, tp > 0, 1 <= gamma <= 10; got {hs}, {tp}, {gamma}")
    peak = 1.0 / tp
    fine = np.linspace(0.0, 30.0 * peak, 30001)[1:]
    area = np.trapezoid(_jonswap_shape(fine, peak, gamma), fine)
    area += 0.25 * fine[-1] ** -4  # ∫ f⁻⁵ beyond the grid (γ and exp factors are 1 there)
    return hs**2 / 16.0 * _jonswap_shape(frequency, peak, gamma) / area


def _jonswap_shape(frequency: np.ndarray, peak: float, gamma: float) -> np.ndarray:
    f = np.asarray(frequency, dtype=float)
    shape = np.zeros_like(f)
    positive = f > 0.0
    fp = f[positive]
    sigma = np.where(fp <= peak, 0.07, 0.09)
    peak_factor = gamma ** np.exp(-((fp - peak) ** 2) / (2.0 * sigma**2 * peak**2))
    shape[positive] = fp**-5 * np.exp(-1.25 * (peak / fp) ** 4) * peak_factor
    return shape


# Default sheave RAO: a ~70 m research vessel (the paper's C.C.G.S. John P. Tully is 69 m)
# in head/following seas, sheave on a stern A-frame.
VESSEL_HEAVE_CORNER_HZ = 0.0936  # heave |H3| = 1/sqrt(1+(f/f_h)^8): 0.3 at 8 s, ~1 beyond 15 s
VESSEL_HEAVE_ORDER = 4
VESSEL_SHEAVE_ARM_M = 30.0  # sheave abaft the centre of flotation


def research_vessel_rao(frequency: np.ndarray) -> np.ndarray:
    """Default sheave heave RAO [m/m] (complex) at frequency f [Hz].

    Assumed, not measured: no RAO of the paper's ship is published.  Smooth engineering
    shape for a ~70 m vessel:

    - heave at the centre of flotation ``H3 = 1/sqrt(1 + (f/f_h)^8)``, f_h = 0.0936 Hz,
      i.e. ≈ 1 for periods above ~15 s (the ship follows long waves) and 0.3 at 8 s;
    - pitch adds at a sheave x_s = 30 m aft: for a hull following the wave its angle is
      the wave slope k·η (deep water, k = (2πf)²/g) attenuated like heave, 90° out of
      phase with heave, so ``H = H3·(1 + i k x_s)``.

    Resulting |H|: 1.04 at 20 s, 1.10 at 15 s, 0.96 at 10 s, 0.64 at 8 s, 0.43 at 6.7 s,
    0.24 at 5 s, 0.15 at 4 s.  The overshoot above 1 near 15 s is the pitch lever: a
    rigid hull lying along a curved wave surface rises and falls more at its stern than
    the surface there.  Phase is relative to the wave elevation at the centre of
    flotation.  Replace with the ship's own RAO (:class:`RAOTable`)
    whenever one is available.
    """
    f = np.asarray(frequency, dtype=float)
    heave = 1.0 / np.sqrt(1.0 + (f / VESSEL_HEAVE_CORNER_HZ) ** (2 * VESSEL_HEAVE_ORDER))
    wavenumber = (2.0 * math.pi * f) ** 2 / STANDARD_GRAVITY
    return heave * (1.0 + 1j * wavenumber * VESSEL_SHEAVE_ARM_M)


@dataclass(frozen=True, eq=False)
class RAOTable:
    """A user-supplied sheave RAO: magnitude [m/m] and optional phase against frequency.

    frequency in ``frequency_unit`` ("Hz" or "rad/s"), strictly increasing; phase in
    ``phase_unit`` ("deg" or "rad"), positive = sheave leads the wave; default 0.
    Calling the table with frequencies in Hz interpolates magnitude and (unwrapped)
    phase linearly and returns the complex RAO; a frequency outside the table raises
    ``ValueError`` (no extrapolation).
    """

    frequency: np.ndarray
    magnitude: np.ndarray
    phase: np.ndarray | None = None
    frequency_unit: str = "Hz"
    phase_unit: str = "deg"

    def __post_init__(self) -> None:
        scales = {"Hz": 1.0, "rad/s": 1.0 / (2.0 * math.pi)}
        angles = {"deg": math.pi / 180.0, "rad": 1.0}
        if self.frequency_unit not in scales or self.phase_unit not in angles:
            raise ValueError("frequency_unit must be 'Hz' or 'rad/s', phase_unit 'deg' or "
                             "'rad'")
        frequency = np.asarray(self.frequency, dtype=float) * scales[self.frequency_unit]
        magnitude = np.asarray(self.magnitude, dtype=float)
        phase = np.zeros_like(magnitude) if self.phase is None else \
            np.unwrap(np.asarray(self.phase, dtype=float) * angles[self.phase_unit])
        if not (frequency.ndim == 1 and frequency.shape == magnitude.shape == phase.shape
                and len(frequency) >= 2):
            raise ValueError("RAO table columns must be 1-D, of one length >= 2")
        if np.any(np.diff(frequency) <= 0.0) or np.any(magnitude < 0.0):
            raise ValueError("RAO frequencies must increase and magnitudes be >= 0")
        object.__setattr__(self, "_hz", frequency)
        object.__setattr__(self, "_magnitude", magnitude)
        object.__setattr__(self, "_phase", phase)

    def __call__(self, frequency_hz: np.ndarray) -> np.ndarray:
        f = np.asarray(frequency_hz, dtype=float)
        low, high = self._hz[0], self._hz[-1]
        if f.size and (f.min() < low or f.max() > high):
            raise ValueError(f"RAO table covers {low:g}-{high:g} Hz, asked for "
                             f"{f.min():g}-{f.max():g} Hz")
        magnitude = np.interp(f, self._hz, self._magnitude)
        return magnitude * np.exp(1j * np.interp(f, self._hz, self._phase))


def _realise(density: Callable[[np.ndarray], np.ndarray], duration: float, dt: float,
             rng: np.random.Generator, transfer: Callable[[np.ndarray], np.ndarray],
             floor: float) -> ShipMotion:
    """A Gaussian realisation of the heave spectrum ``density`` seen through ``transfer``.

    On the FFT grid f_k = k/(n dt) (k = 1 … n//2 - 1; DC and the last bin left out) each
    component has complex amplitude Z_k = sqrt(S(f_k) Δf)·(g₁ + i g₂)·H(f_k), g
    standard normal, so E|Z_k|²/2 = |H|² S Δf (random amplitude and phase: a Gaussian
    sea, Tucker et al. 1984).  Components where S < floor × max S are left out (and the
    transfer is not evaluated there).
    """
    time = _time_grid(duration, dt)
    n = len(time)
    frequency = np.fft.rfftfreq(n, dt)
    spectrum = np.zeros(len(frequency))
    spectrum[1:-1] = density(frequency[1:-1])
    keep = spectrum >= floor * spectrum.max() if spectrum.max() > 0.0 else spectrum > 0.0
    draws = rng.standard_normal((2, len(frequency)))
    coefficients = np.zeros(len(frequency), dtype=complex)
    amplitude = np.sqrt(spectrum[keep] / (n * dt))
    coefficients[keep] = amplitude * (draws[0, keep] + 1j * draws[1, keep]) \
        * transfer(frequency[keep])
    omega = 2.0 * math.pi * frequency
    scale = n / 2.0  # irfft(X)[j] = Re Σ Z_k e^{iω_k t_j} for X_k = n Z_k / 2
    heave, velocity, acceleration = (
        sfft.irfft(scale * factor * coefficients, n)
        for factor in (1.0, 1j * omega, -omega**2))
    return ShipMotion(time, heave, velocity, acceleration)


def irregular_sea(hs: float, tp: float, duration: float, dt: float, *, gamma: float = 3.3,
                  rao: Callable[[np.ndarray], np.ndarray] = research_vessel_rao,
                  seed: int | np.random.Generator | None = None,
                  floor: float = 1.0e-4) -> ShipMotion:
    """Sheave motion in a long-crested JONSWAP sea (Hs [m], Tp [s], γ) through an RAO.

    ``rao`` maps frequency [Hz] to the complex sheave RAO [m/m]: the default
    :func:`research_vessel_rao`, an :class:`RAOTable`, or any such callable.  ``seed``
    (int or ``numpy.random.Generator``) makes the realisation reproducible.  Gaussian
    random amplitudes and phases (see ``_realise``): the sheave Hs of one realisation
    scatters about its expected value ``4 sqrt(∫ |H|² S df)``; with an RAO of 1 that is
    the sea's Hs.  Wave components below ``floor`` × the spectral peak (default 1e-4,
    < 0.1 % of the variance) are dropped, so a table RAO need only cover the rest.
    Use :func:`scale_to` to set an exact significant sheave motion.
    """
    rng = np.random.default_rng(seed)
    return _realise(lambda f: jonswap_spectrum(f, hs, tp, gamma), duration, dt, rng, rao,
                    floor)


def band_limited_noise(rms: float, f_low: float, f_high: float, duration: float,
                       dt: float, *, seed: int | np.random.Generator | None = None
                       ) -> ShipMotion:
    """Gaussian heave noise with a flat spectrum between f_low and f_high [Hz].

    Density rms²/(f_high - f_low) m²/Hz inside the band, zero outside, so the expected
    heave rms is ``rms`` [m] (one realisation scatters about it; :func:`scale_to` sets it
    exactly).  For system identification: every band frequency is excited equally.
    """
    if not 0.0 < f_low < f_high < 0.5 / dt:
        raise ValueError(f"need 0 < f_low < f_high < Nyquist {0.5 / dt:g} Hz")
    level = rms**2 / (f_high - f_low)

    def density(f: np.ndarray) -> np.ndarray:
        return np.where((f >= f_low) & (f <= f_high), level, 0.0)

    return _realise(density, duration, dt, np.random.default_rng(seed),
                    lambda f: np.ones(len(f)), floor=0.0)


def scale_to(motion: ShipMotion, *, hs: float | None = None,
             rms: float | None = None) -> ShipMotion:
    """Scale a realisation to a significant sheave motion ``hs`` = 4·std [m] or an ``rms``.

    Exactly one target; rms is taken about the mean (= std of heave).  Heave, velocity
    and acceleration scale together, so the motion stays consistent.
    """
    if (hs is None) == (rms is None):
        raise ValueError("give exactly one of hs= or rms=")
    target = hs / 4.0 if hs is not None else rms
    current = float(np.std(motion.heave))
    if current == 0.0 or target < 0.0:
        raise ValueError("cannot scale a motion without heave, or to a negative target")
    return motion.scaled(target / current)
