"""Results folders, written atomically, and the time-series CSV format.

:func:`atomic_folder` stages every file in a hidden sibling folder
(``.<name>.<random>.partial``) and moves it into place only when all are written: a
reader sees the previous complete folder or the new complete one, never a half-written
one.  An existing folder is first renamed aside (``.<name>.<random>.old``), the new one
renamed into place, the old one then deleted — two renames on the same file system,
so the name is missing only between them (microseconds); if the second rename fails
the old folder is put back.  If writing fails, the staging folder is removed and any
existing folder is left as it was.

Time series CSV (``timeseries.csv``): a header ``time [s],ship.heave [m],…`` (name and
unit in brackets, ``1`` for dimensionless), then one row a sample, numbers with 10
significant digits, Booleans as 0/1.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
import warnings
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator, Mapping

import numpy as np

from harness.inputs.signals import SignalFileError


@contextmanager
def atomic_folder(target: str | os.PathLike) -> Iterator[Path]:
    """``with atomic_folder(path) as staging:`` write files into ``staging``; on a normal
    exit the staging folder becomes ``path`` (see the module docstring)."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".partial",
                                    dir=target.parent))
    mask = os.umask(0)  # mkdtemp makes the folder private (0700): give the usual mode
    os.umask(mask)
    staging.chmod(0o777 & ~mask)
    try:
        yield staging
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    old = None
    if target.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".old",
                                    dir=target.parent))
        os.replace(target, old)  # onto the empty placeholder folder
    try:
        os.rename(staging, target)
    except BaseException:
        if old is not None:
            os.rename(old, target)
        shutil.rmtree(staging, ignore_errors=True)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def write_timeseries(path: str | os.PathLike, time: np.ndarray,
                     signals: Mapping[str, np.ndarray], units: Mapping[str, str]) -> Path:
    """Write ``time`` and every signal as CSV (format in the module docstring)."""
    names = list(signals)
    header = ",".join(["time [s]"] + [f"{n} [{units.get(n) or '1'}]" for n in names])
    table = np.column_stack([time] + [np.asarray(signals[n], dtype=float) for n in names])
    formats = ["%.10g"] + ["%d" if np.asarray(signals[n]).dtype.kind in "bi" else "%.10g"
                           for n in names]
    np.savetxt(path, table, fmt=formats, delimiter=",", header=header, comments="")
    return Path(path)


def read_timeseries(path: str | os.PathLike) -> tuple[dict[str, np.ndarray], dict[str, str]]:
    """Read a time-series CSV: arrays and units by column name (``time`` included).

    Raises :class:`harness.inputs.signals.SignalFileError` naming the file and line for a
    missing header (the first column must be ``time [s]``), a row with the wrong number of fields or a value that is not a
    finite number.
    """
    path = Path(path)
    with open(path, encoding="utf-8") as handle:
        header = handle.readline().strip()
    columns = [_split_header(entry) for entry in header.split(",")]
    if columns[0] != ("time", "s") or any(name == "" for name, _ in columns):
        raise SignalFileError(path, 1, "expected a header 'time [s],<name> [<unit>],…'")
    try:
        with warnings.catch_warnings():  # an empty table is reported below
            warnings.simplefilter("ignore", UserWarning)
            data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except ValueError:
        raise _first_bad_row(path, len(columns)) from None
    if data.shape[0] == 0 or data.shape[1] != len(columns) or not np.all(np.isfinite(data)):
        raise _first_bad_row(path, len(columns))
    names = [name for name, _ in columns]
    return dict(zip(names, data.T)), dict(columns)


def _split_header(entry: str) -> tuple[str, str]:
    name, _, unit = entry.partition("[")
    return name.strip(), unit.rstrip().rstrip("]").strip()


def _first_bad_row(path: Path, count: int) -> SignalFileError:
    with open(path, encoding="utf-8") as handle:
        for number, line in enumerate(handle, start=1):
            if number == 1:
                continue
            fields = line.strip().split(",")
            if len(fields) != count:
                return SignalFileError(path, number, f"{len(fields)} fields, the header "
                                                     f"names {count}")
            for field in fields:
                try:
                    ok = math.isfinite(float(field))
                except ValueError:
                    ok = False
                if not ok:
                    return SignalFileError(path, number, f"not a finite number: {field!r}")
    return SignalFileError(path, 2, "no data rows")


def write_json(path: str | os.PathLike, content: Mapping) -> Path:
    """Write ``content`` as indented JSON (NaN or infinity is an error, not written)."""
    Path(path).write_text(json.dumps(content, indent=2, allow_nan=False) + "\n",
                          encoding="utf-8")
    return Path(path)


def write_run_folder(folder: str | os.PathLike, time: np.ndarray, signals: Mapping[str, np.ndarray],
                     units: Mapping[str, str], scenario_toml: str, draw, make_summary) -> dict:
    """Write a run's results folder atomically (:func:`atomic_folder`): ``timeseries.csv``,
    ``scenario.toml`` (the scenario, reloadable), the figures ``draw(staging)`` returns
    (paths) and ``summary.json`` = ``make_summary(files)``, the list of the folder's file
    names; returns the summary."""
    with atomic_folder(folder) as staging:
        write_timeseries(staging / "timeseries.csv", time, signals, units)
        (staging / "scenario.toml").write_text(scenario_toml, encoding="utf-8")
        drawn = draw(staging)
        content = make_summary(["timeseries.csv", "scenario.toml", "summary.json"] + [p.name for p in drawn])
        write_json(staging / "summary.json", content)
    return content
