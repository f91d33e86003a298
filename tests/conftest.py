"""Shared fixtures: the built FMUs and a fresh-process FMU host."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

# pythonfmu FMUs run in the host's interpreter and put their resources folder first on
# sys.path (the harness tests run TetherCage.fmu in the pytest process). Importing the
# installed packages here first keeps an FMU's bundled copies of pythonfmu, models and
# fmu_src from shadowing them for the tests that follow.
import fmu_src.build  # noqa: E402,F401
import models.tether_model  # noqa: E402,F401
import pythonfmu  # noqa: E402,F401

ROOT = Path(__file__).resolve().parent.parent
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
                      driver: Path = DRIVER) -> tuple[dict, str]:
    """Run ``tests/fmu_driver.py SCENARIO`` (or ``driver``) in a new process; return
    (result, combined output).

    Asserts that the host process exited with code 0 (no crash at unload or exit).
    """
    spec_path = workdir / f"{scenario}.json"
    spec_path.write_text(json.dumps(spec))
    proc = subprocess.run([sys.executable, str(driver), scenario, str(spec_path)], cwd=workdir,
                          capture_output=True, text=True, timeout=timeout)
    output = proc.stdout + proc.stderr
    assert proc.returncode == 0, f"host exited with {proc.returncode}:\n{output[-3000:]}"
    line = next(l for l in proc.stdout.splitlines() if l.startswith("RESULT "))
    return json.loads(line[len("RESULT "):]), output
