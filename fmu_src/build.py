"""Build the project's FMUs into a folder (``python -m fmu_src.build --dest build/fmu``).

Each FMU bundles its slave script, the ``models`` modules it imports and the shared
``fmu_src/slave_support.py``, plus ``resources/requirements.txt`` (the Python packages
a host needs; ``pythonfmu deploy`` installs them) and any files its ``resources`` hook
generates (``resources(stage, cache) -> [paths]``, called before the FMU is assembled,
with ``build/cache`` for expensive results: Vessel's hydrodynamic database). Built with
needsExecutionTool=false, canGetAndSetFMUstate=true and canSerializeFMUstate=true; the
status shim (``fmu_src/status_shim.c``) fronts pythonfmu's library so rejected
parameters and inputs give fmi2Error.
"""
from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from importlib import metadata
from pathlib import Path

from pythonfmu import FmuBuilder

from fmu_src.status_shim import install_status_shim

ROOT = Path(__file__).resolve().parent.parent
CACHE = ROOT / "build" / "cache"

# Run-time requirements of the FMUs, pinned to what this build was made and tested with.
RUNTIME_PACKAGES = ("numpy", "scipy", "numba")


def vessel_resources(stage: Path, cache: Path, hull=None) -> list[Path]:
    """Vessel's resources hook: database + parameter defaults of ``hull`` (a
    models.vessel.hull_build.HullSpec; None: the default support ship) into ``stage``."""
    from models.vessel.hull_build import DEFAULT_SHIP, write_resources
    return write_resources(hull or DEFAULT_SHIP, stage, cache)


FMUS = {
    "TetherCage": dict(script="fmu_src/TetherCage.py",
                       modules=["models/__init__.py", "models/jit.py", "models/errors.py",
                                "models/parameter_fields.py", "models/tether_params.py", "models/tether_layout.py",
                                "models/cage_wake.py", "models/tether_kernel.py",
                                "models/tether_model.py"]),
    "Vessel": dict(script="fmu_src/Vessel.py",
                   modules=["models/__init__.py", "models/errors.py", "models/jit.py", "models/parameter_fields.py"]
                   + [f"models/vessel/{m}.py" for m in (
                       "__init__", "checks", "mesh", "kinematics", "waves", "wetted", "wetted_kernels", "hydrostatics",
                       "froude_krylov", "hydrodb", "radiation", "radiation_ss", "equilibrium",
                       "reference_point", "morison", "vessel_params", "vessel_model")],
                   packages=("numpy", "scipy"),
                   resources=lambda stage, cache: vessel_resources(stage, cache)),
}

SUPPORT = ["fmu_src/__init__.py", "fmu_src/slave_support.py"]


def requirements_text(packages=RUNTIME_PACKAGES) -> str:
    return "".join(f"{name}=={metadata.version(name)}\n" for name in packages)


def build(name: str, dest: Path, resources=None, filename: str | None = None) -> Path:
    """Build FMU ``name`` into ``dest`` (written atomically) as ``filename`` (default
    ``<name>.fmu``); ``resources`` replaces the FMU's resources hook (e.g. another hull
    for Vessel). Returns the FMU's path."""
    spec = FMUS[name]
    generate = resources or spec.get("resources")
    dest.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f"build_{name}_") as tmp:
        stage = Path(tmp) / "stage"
        for rel in spec["modules"] + SUPPORT:
            target = stage / rel
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / rel, target)
        script = stage / Path(spec["script"]).name
        shutil.copy2(ROOT / spec["script"], script)
        (stage / "requirements.txt").write_text(requirements_text(spec.get("packages", RUNTIME_PACKAGES)))
        extra = generate(stage, CACHE) if generate else []
        out = Path(tmp) / f"{name}.fmu"
        sys.path.insert(0, str(stage))
        try:
            FmuBuilder.build_FMU(script, dest=out,
                                 project_files=[stage / "models", stage / "fmu_src", stage / "requirements.txt",
                                                *extra],
                                 needsExecutionTool=False, canGetAndSetFMUstate=True, canSerializeFMUstate=True)
        finally:
            sys.path.remove(str(stage))
        install_status_shim(out, name)
        final = dest / (filename or f"{name}.fmu")
        shutil.move(str(out), final)
    return final


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dest", type=Path, default=ROOT / "build" / "fmu")
    parser.add_argument("names", nargs="*", default=list(FMUS), help="FMUs to build (default: all)")
    args = parser.parse_args(argv)
    for name in args.names:
        print(f"built {build(name, args.dest)}")
    # Foreign-host files of the coupled system (issue 5), once both FMUs are there.
    if all((args.dest / f"{name}.fmu").exists() for name in ("Vessel", "TetherCage")):
        from fmu_src.osp_files import write_osp_files
        for path in write_osp_files(args.dest):
            print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
