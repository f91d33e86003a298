"""Throughput of ``tethersim sweep``: cases per hour serially and on 2 workers, and the
overhead per case against its simulation time.

    .venv/bin/python benchmarks/sweep_benchmark.py                 # 8 cases of 300 s, N = 50
    .venv/bin/python benchmarks/sweep_benchmark.py --duration 1200 --cases 8 --dask --repeat 2
    .venv/bin/python benchmarks/sweep_benchmark.py --coupled --duration 120 --cases 4
    .venv/bin/python benchmarks/sweep_benchmark.py --duration 1200 --python-path   # native and Python path

The same sweep (the default scenario, or with --coupled the coupled default case, over a
grid of Hs and seeds) runs serially in this process, on a local process pool of 2
(harness.sweep.execute) and, with --dask, on a Dask LocalCluster of 2 single-threaded
worker processes on 127.0.0.1, each into a fresh folder.  Per executor it prints the
sweep's wall time (executor start-up included), cases per hour and its ratio to the
serial figure, and per case (means): the task in its worker, the co-simulation loop (the
case's simulation time), the in-task overhead (their difference: extracting and loading
the FMUs, making the ship motion, the metrics; "FMU load" is the FMUs' part of it) and
the scheduling overhead (workers x wall time / cases - task: start-up, dispatch, idle
workers); "overhead/sim" is in-task + scheduling overhead over the simulation time.  It also checks that every
executor gave the same numbers bit for bit.  On a shared machine the figures move with
the other load (a co-simulation loop slower on the pool than serially says the cores were
busy): --repeat N runs every executor N times, interleaved, and prints the best of each.
With --python-path every executor also runs the sweep with ``TETHERSIM_NATIVE=0`` in its
environment, which the workers inherit (checked: a spawned process of the pool's kind
reports the value), so that the FMUs take every step in Python: the native path's gain
in cases per hour (the bit-for-bit check then also compares the two paths).
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import csv
import multiprocessing
import os
import shutil
import statistics
import tempfile
from contextlib import contextmanager
from pathlib import Path

from fmu_src.native_path import NATIVE_ENV
from harness.sweep.execute import Executor
from harness.sweep.job import run_sweep
from harness.sweep.metrics import METRICS


def _sweep_text(duration: float, cases: int, coupled: bool, elements: int) -> str:
    seeds = 2 if cases % 2 == 0 else 1
    heights = [1.0 + i for i in range(cases // seeds)]
    key = "sea.hs"
    return (f"[sweep]\nduration = {duration!r}\nseeds = {seeds}\ncoupled = {str(coupled).lower()}\n"
            f"[sweep.set]\n\"tether.elements\" = {elements}\n"
            f"[sweep.grid]\n\"{key}\" = {heights!r}\n")


def _steady(folder: Path) -> str:
    """Medians over the cases (a worker's first case pays its process's one-off imports
    and kernel loading; the median is the steady state)."""
    with open(folder / "cases.csv", newline="") as handle:
        rows = [row for row in csv.DictReader(handle) if row["status"] == "ok"]
    task = [float(r["wall_time_s"]) for r in rows]
    sim = [float(r["simulation_wall_time_s"]) for r in rows]
    load = [float(r["fmu_load_wall_time_s"]) for r in rows]
    return (f"{'':<36} medians: task {statistics.median(task):.2f} s, sim "
            f"{statistics.median(sim):.2f} s, in-task overhead "
            f"{statistics.median([t - x for t, x in zip(task, sim)]):.2f} s, FMU load "
            f"{statistics.median(load):.2f} s")


def _numbers(folder: Path) -> list[tuple]:
    with open(folder / "cases.csv", newline="") as handle:
        return [(row["case_id"], row["status"], *(row[m] for m in METRICS))
                for row in csv.DictReader(handle)]


def _line(label: str, run: dict, serial_rate: float) -> str:
    per, rate = run["per_case"], run["cases_per_hour"]
    overhead = per["in_task_overhead_s"] + max(per["scheduling_overhead_s"], 0.0)
    return (f"{label:<36} {run['wall_time_s']:7.1f} {rate:8.0f} {rate / serial_rate:6.2f} "
            f"{per['task_wall_time_s']:7.2f} {per['simulation_wall_time_s']:7.2f} "
            f"{per['in_task_overhead_s']:8.2f} {per['fmu_load_wall_time_s']:9.2f} "
            f"{per['scheduling_overhead_s']:7.2f}  "
            f"{100 * overhead / per['simulation_wall_time_s']:.1f} %")


@contextmanager
def _environment(values: dict):
    """This process's environment with ``values`` set (inherited by the workers an
    executor starts in the block), restored afterwards."""
    saved = {name: os.environ.get(name) for name in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def _spawned_sees(name: str) -> str | None:
    """The value of environment variable ``name`` in a process spawned as the local
    pool spawns its workers (harness.sweep.execute)."""
    with cf.ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn")) as pool:
        return pool.submit(os.getenv, name).result()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=300.0, help="s per case (300)")
    parser.add_argument("--cases", type=int, default=8, help="cases in the sweep (8)")
    parser.add_argument("--elements", type=int, default=50, help="tether.elements (50)")
    parser.add_argument("--coupled", action="store_true", help="coupled cases")
    parser.add_argument("--dask", action="store_true", help="also a Dask LocalCluster of 2")
    parser.add_argument("--repeat", type=int, default=1,
                        help="rounds of every executor, interleaved; prints the best of each")
    parser.add_argument("--python-path", action="store_true",
                        help=f"also every executor with {NATIVE_ENV}=0 (the FMUs' Python path)")
    args = parser.parse_args()

    scratch = Path(tempfile.mkdtemp(prefix="sweep-benchmark."))
    try:
        path = scratch / "bench.toml"
        path.write_text(_sweep_text(args.duration, args.cases, args.coupled, args.elements))
        runs = [("serial", lambda: Executor("serial")),
                ("pool of 2", lambda: Executor("pool", workers=2))]
        cluster = None
        if args.dask:
            from distributed import LocalCluster

            def dask_executor():
                nonlocal cluster
                cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                       worker_dashboard_address=None)
                return Executor("dask", address=cluster.scheduler_address)
            runs.append(("dask LocalCluster of 2", dask_executor))
        runs = [(label, make, {}) for label, make in runs]
        if args.python_path:
            python_path = {NATIVE_ENV: "0"}
            with _environment(python_path):
                seen = _spawned_sees(NATIVE_ENV)
            if seen != "0":
                raise SystemExit(f"a spawned worker sees {NATIVE_ENV}={seen!r}, not '0'")
            print(f"{NATIVE_ENV}=0 set for the Python path: a spawned worker sees {NATIVE_ENV}={seen}")
            runs += [(f"{label}, Python path", make, python_path) for label, make, _ in runs]
        print(f"{args.cases} {'coupled ' if args.coupled else ''}cases of {args.duration:g} s, "
              f"tether.elements {args.elements}; {args.repeat} round(s), executors interleaved")
        header = (f"{'executor':<36} {'wall s':>7} {'cases/h':>8} {'ratio':>6} {'task s':>7} "
                  f"{'sim s':>7} {'in-task':>8} {'FMU load':>9} {'sched.':>7}  overhead/sim")
        print(header)
        reference, same = None, True
        best: dict[str, dict] = {}
        for round_ in range(args.repeat):
            for label, make, environment in runs:
                folder = scratch / f"{label.replace(' ', '-').replace(',', '')}-{round_}"
                try:
                    with _environment(environment):
                        result = run_sweep(path, folder, executor=make(), progress=False, plots=False)
                finally:
                    if cluster is not None:
                        cluster.close()
                        cluster = None
                this = result.summary["this_run"]
                if label not in best or this["cases_per_hour"] > best[label]["cases_per_hour"]:
                    best[label] = this
                print(_line(label, this, best["serial"]["cases_per_hour"]))
                print(_steady(folder))
                numbers = _numbers(folder)
                if result.summary["cases"]["failed"]:
                    print(f"  {result.summary['cases']['failed']} case(s) failed")
                if reference is None:
                    reference = numbers
                elif numbers != reference:
                    same = False
                    print("  NOT the serial numbers bit for bit")
        if args.repeat > 1:
            print(f"best of {args.repeat}:")
            for label, this in best.items():
                print(_line(label, this, best["serial"]["cases_per_hour"]))
        print("every executor gave the serial numbers bit for bit" if same else
              "the executors DISAGREE")
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


if __name__ == "__main__":
    main()
