"""tethersim host harness: scenarios, fmpy runs of TetherCage.fmu, analyses, calibration.

``harness.run(...)`` runs a scenario (see :mod:`harness.api` for the example); the
heavier modules (fmpy, matplotlib) load only when it is first used.
"""

from __future__ import annotations


def __getattr__(name: str):
    if name in ("run", "RunResult"):
        from harness import api
        return getattr(api, name)
    raise AttributeError(f"module 'harness' has no attribute {name!r}")
