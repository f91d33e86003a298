"""tethersim host harness: scenarios, fmpy runs of TetherCage.fmu, analyses, calibration.

``harness.run(...)`` runs a scenario (see :mod:`harness.api` for the example),
``harness.run_coupled(...)`` a coupled Vessel.fmu + TetherCage.fmu scenario
(:mod:`harness.runs.coupled_job`); the heavier modules (fmpy, matplotlib) load only when
one is first used.
"""

from __future__ import annotations


def __getattr__(name: str):
    if name in ("run", "RunResult"):
        from harness import api
        return getattr(api, name)
    if name in ("run_coupled", "CoupledResult"):
        from harness.runs import coupled_job
        return getattr(coupled_job, name)
    raise AttributeError(f"module 'harness' has no attribute {name!r}")
