"""Operability sweeps: ``tethersim sweep SWEEP.toml`` runs many cases of a scenario (sea
states x set-ups x seeds) serially, on a local process pool or on a Dask cluster, and
writes a table of their metrics, an operability diagram and a summary.

* :mod:`harness.sweep.sweep_file` — reading and checking the sweep file, every case built
  before any runs (errors name the file, line and key);
* :mod:`harness.sweep.cases` — the grid and listed cases with their seeds, stable case ids;
* :mod:`harness.sweep.execute` — one case as one task (:func:`~harness.sweep.execute.run_case`),
  the serial, process-pool and Dask executors;
* :mod:`harness.sweep.metrics` — the metrics of a case and its utilisation against the
  criteria;
* :mod:`harness.sweep.table` — ``cases.csv`` appended row by row, read back to resume;
* :mod:`harness.sweep.operability` — ``operability.png``;
* :mod:`harness.sweep.job` — :func:`run_sweep`, the folder and ``summary.json``.

Example::

    from harness.sweep import Executor, run_sweep
    result = run_sweep("ops.toml", "results/ops", executor=Executor("pool", workers=2))
    result.summary["cases_per_hour"], result.rows        # rows by case id
"""

from __future__ import annotations


def __getattr__(name: str):
    if name in ("run_sweep", "SweepResult"):
        from harness.sweep import job
        return getattr(job, name)
    if name in ("Executor", "run_case", "CaseTask"):
        from harness.sweep import execute
        return getattr(execute, name)
    if name in ("load_sweep", "Sweep"):
        from harness.sweep import sweep_file
        return getattr(sweep_file, name)
    raise AttributeError(f"module 'harness.sweep' has no attribute {name!r}")
