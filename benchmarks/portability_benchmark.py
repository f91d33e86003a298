"""What running our FMUs outside this project costs: load-to-first-step and run times of
TetherCage.fmu and Vessel.fmu in a fresh fmpy process and in the plain C host (bare
environment: the FMU's entry library starts the Python runtime itself), alone and
coupled. Prints one line per case (best of ``--repeat``).

    .venv/bin/python benchmarks/portability_benchmark.py [--repeat 3] [--duration 60]
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from harness.runs.c_host import run_coupled, run_fmu_alone  # noqa: E402

FMU_DIR = ROOT / "build" / "fmu"
DRIVER = ROOT / "tests" / "portable_driver.py"
WAVES = {"wave.kind": 1.0, "wave.height": 2.0, "wave.period": 8.0, "mooring.surge_stiffness": 1e5,
         "mooring.sway_stiffness": 1e5, "mooring.yaw_stiffness": 1e8}


def timed(run) -> float:
    start = time.perf_counter()
    run()
    return time.perf_counter() - start


def fmpy_process(fmus: list[Path], duration: float) -> None:
    """tests/portable_driver.py "alone" in a new process of this interpreter."""
    import json
    with tempfile.TemporaryDirectory() as tmp:
        spec = Path(tmp) / "spec.json"
        spec.write_text(json.dumps({"fmus": [str(f) for f in fmus], "duration": duration, "out": f"{tmp}/o.npz"}))
        subprocess.run([sys.executable, str(DRIVER), "alone", str(spec)], check=True, capture_output=True, cwd=tmp)


def c_host_checked(run) -> None:
    if run.returncode != 0:
        raise RuntimeError(run.log[-2000:])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--duration", type=float, default=60.0, help="simulated time of the coupled run [s]")
    args = parser.parse_args(argv)
    tether, vessel = FMU_DIR / "TetherCage.fmu", FMU_DIR / "Vessel.fmu"
    cases = {
        "fmpy process, TetherCage, 1 step": lambda: fmpy_process([tether], 0.01),
        "fmpy process, Vessel, 1 step": lambda: fmpy_process([vessel], 0.05),
        "C host (bare env), TetherCage, 1 step": lambda: c_host_checked(run_fmu_alone(tether, 0.01)),
        "C host (bare env), Vessel, 1 step": lambda: c_host_checked(run_fmu_alone(vessel, 0.05)),
        "C host (bare env), both, 1 step": lambda: c_host_checked(run_coupled(vessel, tether, 0.02, 0.02)),
        f"C host (bare env), coupled {args.duration:g} s at 20 ms, 2 m / 8 s waves":
            lambda: c_host_checked(run_coupled(vessel, tether, args.duration, 0.02, vessel_params=WAVES)),
    }
    for name, run in cases.items():
        best = min(timed(run) for _ in range(args.repeat))
        print(f"{name:<62} {best:7.2f} s (best of {args.repeat}, process start to exit)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
