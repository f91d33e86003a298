"""The figures of one sweep case, and its utilisation against the sweep's criteria.

Metrics (SI; heave up, tension positive in tension), per case:

============================  ===========================================================
``tension.top.max``, ``.min``  top tension (the tether's pull on the sheave) [N]
``tension.cage.min``           tension at the cage, T(L) [N]; below 0 never (tension-only)
``snap.count``                 snap loads counted by the FMU (its ``snap.count`` at the end)
``slack.fraction``             share of the samples with ``tether.slack`` (any element slack)
``cage.heave.rms``             rms of the cage heave from static equilibrium [m]
``aframe.heave.rms``           rms of the sheave heave [m] (coupled sweeps only)
``solver.newton_failures``     the FMU's count of Newton substeps that hit their limit (0)
============================  ===========================================================

Windows are those of ``tethersim run``'s summary (:func:`harness.analyses.report.analyse`):
the tension extremes and the rms values over the analysis window after the input's fade-in
(``sea.ramp``, or a tether run's ``input.ramp``), the slack fraction and the snap
count over the whole run.  A coupled sweep takes the top tension, the cage heave and the
sheave heave from the master's record; the cage tension, slack and snap count, which the
masters do not record, from a replay of the tether's exact per-step inputs into a fresh
TetherCage instance (:func:`harness.sweep.execute.replay_tether`), which reproduces the
coupled run's tether bit for bit (it checks so on the top tension).

Criteria (``[criteria]`` of the sweep file), one per metric: a number is the **maximum
allowed** (``"tension.top.max" = 2.0e5``, ``"snap.count" = 0``); ``{ max = L }`` says the
same, ``{ min = L }`` (L > 0) is a **minimum required** (``"tension.cage.min" = { min =
5000.0 }``: never below 5 kN at the cage).  Utilisation of one criterion: value / L for a
maximum (L = 0: 0 when the value is <= 0, else infinite), L / value for a minimum (infinite
when the value is <= 0); the case's utilisation is the largest, and it passes when that is
<= 1.  Without a ``[criteria]`` table the criteria are :data:`DEFAULT_CRITERIA`: no snap
load and no slack at all, the paper's operability question.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from harness.analyses.analysis import analysis_window

METRICS = ("tension.top.max", "tension.top.min", "tension.cage.min", "snap.count",
           "slack.fraction", "cage.heave.rms", "aframe.heave.rms", "solver.newton_failures")
"""Metric columns of ``cases.csv``, in this order."""

COUPLED_ONLY = ("aframe.heave.rms",)
INTEGER_METRICS = ("snap.count", "solver.newton_failures")
UNITS = {"tension.top.max": "N", "tension.top.min": "N", "tension.cage.min": "N",
         "snap.count": "", "slack.fraction": "", "cage.heave.rms": "m",
         "aframe.heave.rms": "m", "solver.newton_failures": ""}


@dataclass(frozen=True)
class Criterion:
    """A limit on one metric: ``kind`` "max" (the most allowed) or "min" (the least
    required)."""

    metric: str
    limit: float
    kind: str = "max"

    def utilisation(self, value: float | None) -> float | None:
        """value / limit (max) or limit / value (min); None when the value is missing."""
        if value is None or (isinstance(value, float) and math.isnan(value)):
            return None
        if self.kind == "max":
            if self.limit > 0.0:
                return float(value) / self.limit
            return 0.0 if value <= 0.0 else math.inf
        return self.limit / float(value) if value > 0.0 else math.inf

    def describe(self) -> str:
        """``tension.top.max <= 200 kN``-like text for plots and messages."""
        unit = UNITS.get(self.metric, "")
        limit = self.limit
        if unit == "N" and abs(limit) >= 1e3:
            text = f"{limit / 1e3:g} kN"
        else:
            text = f"{limit:g}{' ' + unit if unit else ''}"
        return f"{self.metric} {'<=' if self.kind == 'max' else '>='} {text}"


DEFAULT_CRITERIA = (Criterion("snap.count", 0.0), Criterion("slack.fraction", 0.0))
"""The criteria of a sweep file without ``[criteria]``: no snap load, no slack."""


def assess(metrics: Mapping[str, object], criteria: tuple[Criterion, ...]
           ) -> dict[str, object]:
    """``utilisation.<metric>`` per criterion, ``utilisation`` (the largest) and ``pass``
    (utilisation <= 1); all None when a criterion's metric is missing (a failed case)."""
    out: dict[str, object] = {}
    values = []
    for criterion in criteria:
        u = criterion.utilisation(metrics.get(criterion.metric))
        out[f"utilisation.{criterion.metric}"] = u
        values.append(u)
    if not values or any(u is None for u in values):
        out["utilisation"], out["pass"] = None, None
    else:
        out["utilisation"] = max(values)
        out["pass"] = bool(out["utilisation"] <= 1.0)
    return out


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def tether_metrics(time: np.ndarray, signals: Mapping[str, np.ndarray], ramp: float
                   ) -> dict[str, object]:
    """Metrics of a TetherCage run from its recorded signals (the FMU's output names)."""
    keep = analysis_window(time, ramp)
    top, cage = signals["tension.top"][keep], signals["tension.cage"][keep]
    return {
        "tension.top.max": float(np.max(top)),
        "tension.top.min": float(np.min(top)),
        "tension.cage.min": float(np.min(cage)),
        "snap.count": int(signals["snap.count"][-1]),
        "slack.fraction": float(np.mean(signals["tether.slack"])),
        "cage.heave.rms": _rms(signals["cage.heave"][keep]),
        "aframe.heave.rms": None,
        "solver.newton_failures": int(signals["solver.newton_failures"][-1]),
    }


def coupled_metrics(time: np.ndarray, tension: np.ndarray, cage_heave: np.ndarray,
                    sheave_heave: np.ndarray, replay: Mapping[str, np.ndarray], ramp: float
                    ) -> dict[str, object]:
    """Metrics of a coupled run: the master's record (top tension, cage and sheave heave)
    and the tether replay's signals (cage tension, slack, snaps, solver health)."""
    metrics = tether_metrics(time, {**replay, "tension.top": tension, "cage.heave": cage_heave},
                             ramp)
    metrics["aframe.heave.rms"] = _rms(sheave_heave[analysis_window(time, ramp)])
    return metrics
