"""A virtualenv with nothing of this project: what a user's machine has for our FMUs.

``make_clean_venv(folder, fmus, extra)`` creates ``folder`` with the interpreter this
suite runs on (``python -m venv``), and installs fmpy (the version the project pins),
the union of the FMUs' own ``resources/requirements.txt`` and ``extra`` packages — no
project install, no editable finder. Processes started with :func:`clean_environment`
run there with no PYTHONPATH and a working folder outside the checkout, so nothing of
the checkout can be imported.
"""
from __future__ import annotations

import subprocess
import sys
import zipfile
from importlib import metadata
from pathlib import Path


def fmu_requirements(fmus) -> list[str]:
    """The union of the FMUs' resources/requirements.txt lines."""
    lines = set()
    for fmu in fmus:
        with zipfile.ZipFile(fmu) as z:
            lines |= {line.strip() for line in z.read("resources/requirements.txt").decode().splitlines()
                      if line.strip()}
    return sorted(lines)


def make_clean_venv(folder: Path, fmus, extra=()) -> Path:
    """Create the clean venv in ``folder``; returns its python."""
    subprocess.run([sys.executable, "-m", "venv", str(folder)], check=True, capture_output=True)
    python = folder / "bin" / "python"
    packages = [f"fmpy=={metadata.version('fmpy')}", *fmu_requirements(fmus), *extra]
    proc = subprocess.run([str(python), "-m", "pip", "install", "--quiet", "--disable-pip-version-check",
                           *packages], capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"pip install {' '.join(packages)} failed:\n{proc.stdout}\n{proc.stderr}")
    return python


def clean_environment(python: Path, home: str) -> dict[str, str]:
    """Environment of a process in the clean venv: its bin first on PATH, HOME, nothing else."""
    return {"PATH": f"{python.parent}:/usr/bin:/bin", "HOME": home}
