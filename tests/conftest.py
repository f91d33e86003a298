"""Shared fixtures: the built FMUs and a fresh-process FMU host."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from models.tether.tether_analytic import static_top_tension
from models.tether.tether_params import TetherCageParameters

ROOT = Path(__file__).resolve().parent.parent

STATIC_TENSION = static_top_tension(TetherCageParameters().length, TetherCageParameters().weight_per_length,
                                    TetherCageParameters().cage_weight)
"""Static top tension W·L + W_CG of the default ROPOS system at 1730 m: 87 142 N."""
WAVES = {"wave.kind": 1, "wave.height": 2.0, "wave.period": 8.0, "mooring.surge_stiffness": 1e5,
         "mooring.sway_stiffness": 1e5, "mooring.yaw_stiffness": 1e8}
"""Vessel.fmu parameters of the coupled tests: regular head waves 2 m / 8 s, soft moorings
so the ship does not drift off."""
FMU_DIR = ROOT / "build" / "fmu"
DRIVER = Path(__file__).with_name("fmu_driver.py")


def built_fmu(name: str) -> Path:
    """build/fmu/<name>.fmu, rebuilt first if missing or older than any source it bundles."""
    path = FMU_DIR / f"{name}.fmu"
    sources = [*ROOT.glob("models/**/*.py"), *ROOT.glob("fmu_src/*")]
    if not path.exists() or path.stat().st_mtime < max(p.stat().st_mtime for p in sources):
        from fmu_src.build import build
        build(name, FMU_DIR)
    return path


@pytest.fixture(scope="session")
def tethercage_fmu() -> Path:
    """build/fmu/TetherCage.fmu (``./build.sh test`` builds it; rebuilt here when stale)."""
    return built_fmu("TetherCage")


def run_in_fresh_host(scenario: str, spec: dict, workdir: Path, timeout: float = 300.0,
                      driver: Path = DRIVER, python: str | Path = sys.executable,
                      env: dict | None = None) -> tuple[dict, str]:
    """Run ``tests/fmu_driver.py SCENARIO`` (or ``driver``) in a new process of ``python``
    (default this one) with environment ``env`` (default this one's); return (result,
    combined output).

    Asserts that the host process exited with code 0 (no crash at unload or exit).
    """
    spec_path = workdir / f"{scenario}.json"
    spec_path.write_text(json.dumps(spec))
    proc = subprocess.run([str(python), str(driver), scenario, str(spec_path)], cwd=workdir,
                          capture_output=True, text=True, timeout=timeout, env=env)
    output = proc.stdout + proc.stderr
    assert proc.returncode == 0, f"host exited with {proc.returncode}:\n{output[-3000:]}"
    line = next(l for l in proc.stdout.splitlines() if l.startswith("RESULT "))
    return json.loads(line[len("RESULT "):]), output


def run_for_arrays(scenario: str, spec: dict, tmp_path_factory, name: str, driver: Path) -> tuple[dict, dict]:
    """``run_in_fresh_host`` of ``driver`` in a new folder ``name`` with ``spec["out"]`` set
    there; returns (result, the arrays the driver saved)."""
    work = tmp_path_factory.mktemp(name)
    spec = {**spec, "out": str(work / "out.npz")}
    result, _ = run_in_fresh_host(scenario, spec, work, driver=driver)
    return result, dict(np.load(spec["out"]))


@pytest.fixture(scope="session")
def vessel_fmu() -> Path:
    """build/fmu/Vessel.fmu (rebuilt here when stale)."""
    return built_fmu("Vessel")


@pytest.fixture(scope="session")
def winch_fmu() -> Path:
    """build/fmu/Winch.fmu (rebuilt here when stale)."""
    return built_fmu("Winch")


@pytest.fixture(scope="session")
def clean_venv(tmp_path_factory, tethercage_fmu, vessel_fmu, winch_fmu) -> Path:
    """The python of a venv with fmpy, libcosimpy and the FMUs' requirements only
    (tests/clean_venv.py)."""
    from importlib import metadata
    from clean_venv import make_clean_venv
    return make_clean_venv(tmp_path_factory.mktemp("clean_venv") / "venv", [tethercage_fmu, vessel_fmu, winch_fmu],
                           [f"libcosimpy=={metadata.version('libcosimpy')}"])
