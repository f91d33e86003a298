"""Tests of harness.runs.results: atomic results folders and the time-series CSV format."""

import os

import numpy as np
import pytest

from harness.runs.results import atomic_folder, read_timeseries, write_timeseries
from harness.inputs.signals import SignalFileError


class Interrupted(Exception):
    """Stands for any failure while the results are being written."""


def entries(folder):
    return sorted(p.name for p in folder.iterdir())


def test_failure_mid_write_leaves_no_folder(tmp_path):
    target = tmp_path / "results" / "main"
    with pytest.raises(Interrupted):
        with atomic_folder(target) as staging:
            (staging / "timeseries.csv").write_text("time [s]\n0\n")
            assert not target.exists()  # nothing at the name while writing
            raise Interrupted
    assert not target.exists()
    assert entries(target.parent) == []  # the staging folder is gone too


def test_failure_mid_write_keeps_the_old_folder(tmp_path):
    target = tmp_path / "main"
    with atomic_folder(target) as staging:
        (staging / "summary.json").write_text("old")
    with pytest.raises(Interrupted):
        with atomic_folder(target) as staging:
            (staging / "summary.json").write_text("new, half written")
            assert (target / "summary.json").read_text() == "old"
            raise Interrupted
    assert entries(tmp_path) == ["main"]
    assert entries(target) == ["summary.json"]
    assert (target / "summary.json").read_text() == "old"


def test_complete_write_replaces_the_old_folder(tmp_path):
    target = tmp_path / "main"
    with atomic_folder(target) as staging:
        (staging / "stale.png").write_text("old")
    with atomic_folder(target) as staging:
        (staging / "summary.json").write_text("new")
    assert entries(tmp_path) == ["main"]
    assert entries(target) == ["summary.json"]  # nothing of the old folder is left
    mask = os.umask(0)
    os.umask(mask)
    assert target.stat().st_mode & 0o777 == 0o777 & ~mask  # not mkdtemp's private 0700


def test_timeseries_round_trip_and_header(tmp_path):
    time = np.arange(5) * 0.01
    signals = {"tension.top": 87142.0 + np.arange(5.0) / 3.0,
               "tether.slack": np.array([False, True, True, False, False]),
               "snap.count": np.array([0, 0, 0, 1, 1])}
    path = write_timeseries(tmp_path / "ts.csv", time, signals, {"tension.top": "N"})
    assert path.read_text().splitlines()[0] == \
        "time [s],tension.top [N],tether.slack [1],snap.count [1]"
    assert path.read_text().splitlines()[2] == "0.01,87142.33333,1,0"  # 10 digits
    table, units = read_timeseries(path)
    assert units == {"time": "s", "tension.top": "N", "tether.slack": "1", "snap.count": "1"}
    np.testing.assert_allclose(table["tension.top"], signals["tension.top"], rtol=1e-10)
    np.testing.assert_array_equal(table["snap.count"], signals["snap.count"])


@pytest.mark.parametrize("text, line, problem", [
    ("1,2\n3,4\n", 1, "expected a header 'time [s],<name> [<unit>],…'"),
    ("time [s],x [m]\n0,1\n0.1,oops\n", 3, "not a finite number: 'oops'"),
    ("time [s],x [m]\n0,1\n0.1,nan\n", 3, "not a finite number: 'nan'"),
    ("time [s],x [m]\n0,1\n0.1\n", 3, "1 fields, the header names 2"),
    ("time [s],x [m]\n", 2, "no data rows"),
])
def test_bad_timeseries_name_the_line(tmp_path, text, line, problem):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(SignalFileError) as caught:
        read_timeseries(path)
    assert (caught.value.line, caught.value.problem) == (line, problem)
