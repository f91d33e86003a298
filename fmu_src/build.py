"""Build the project's FMUs into a folder (``python -m fmu_src.build --dest build/fmu``).

Each FMU's ``resources`` holds its slave module and, in a package of its own
(``fmu_src/bundle.py``: names unique to the FMU and its sources, so any mix of our FMUs
shares one interpreter), the ``models`` modules it imports, ``fmu_src/slave_support.py``
and pythonfmu's run-time modules. Beside them: ``requirements.txt`` (the Python packages
a host needs; ``pythonfmu deploy`` installs them), ``python_interpreter.txt`` (this
build's interpreter, the last choice of a C host: ``fmu_src/python_runtime.py``),
``python_probe.py`` (run by the FMU's entry library to learn an interpreter's runtime),
``bundle_manifest.txt`` (every bundled file) and any files the FMU's ``resources`` hook
generates (``resources(stage, cache) -> [paths]``, called before the FMU is assembled,
with ``build/cache`` for expensive results: Vessel's hydrodynamic database).

The modelDescription comes from an instance of the staged slave class (its ``to_xml``),
with needsExecutionTool=false, canGetAndSetFMUstate=true and canSerializeFMUstate=true;
the binaries are pythonfmu's, fronted by the status shim (``fmu_src/status_shim.c``),
which gives fmi2Error for rejected parameters and inputs and starts a Python runtime in
hosts that have none.
"""
from __future__ import annotations

import argparse
import importlib
import os
import shutil
import sys
import tempfile
import zipfile
from importlib import metadata
from pathlib import Path
from xml.dom.minidom import parseString
from xml.etree.ElementTree import tostring

from fmu_src.bundle import MANIFEST, PYTHONFMU_DIR, Bundle, stage_bundle, write_manifest
from fmu_src.status_shim import install_status_shim

ROOT = Path(__file__).resolve().parent.parent
CACHE = ROOT / "build" / "cache"

# Run-time requirements of the FMUs, pinned to what this build was made and tested with.
RUNTIME_PACKAGES = ("numpy", "scipy", "numba")

INTERPRETER_FILE = "python_interpreter.txt"
PROBE_FILE = "python_probe.py"
CAPABILITIES = {"needsExecutionTool": "false", "canGetAndSetFMUstate": "true", "canSerializeFMUstate": "true"}


def vessel_resources(stage: Path, cache: Path, hull=None) -> list[Path]:
    """Vessel's resources hook: database + parameter defaults of ``hull`` (a
    models.vessel.hull_build.HullSpec; None: the default support ship) into ``stage``."""
    from models.vessel.hull_build import DEFAULT_SHIP, write_resources
    return write_resources(hull or DEFAULT_SHIP, stage, cache)


SUPPORT = ["fmu_src/__init__.py", "fmu_src/slave_support.py", "fmu_src/fmu_state.py"]
MODELS = ["models/__init__.py", "models/jit.py", "models/errors.py", "models/parameter_fields.py",
          "models/state_check.py"]

FMUS = {
    "TetherCage": dict(script="fmu_src/TetherCage.py",
                       modules=MODELS + [f"models/tether/{m}.py" for m in (
                           "__init__", "tether_analytic", "tether_params", "tether_layout", "cage_wake", "snap_load",
                           "tether_kernel", "tether_payout", "tether_bounds", "sheave_inputs", "tether_model",
                           "native_step")]
                       + ["fmu_src/native_path.py"]),
    "Winch": dict(script="fmu_src/Winch.py",
                  modules=MODELS + [f"models/winch/{m}.py" for m in (
                      "__init__", "winch_params", "winch_kernel", "winch_model", "native_step")]
                  + ["fmu_src/native_path.py"],
                  packages=("numpy", "numba")),
    "Vessel": dict(script="fmu_src/Vessel.py",
                   modules=MODELS + [f"models/vessel/{m}.py" for m in (
                       "__init__", "checks", "mesh", "kinematics", "waves", "wave_kernels", "wetted", "wetted_kernels",
                       "hydrostatics", "froude_krylov", "hydrodb", "radiation", "radiation_ss", "equilibrium",
                       "reference_point", "morison", "vessel_params", "vessel_model")],
                   resources=lambda stage, cache: vessel_resources(stage, cache)),
}


def requirements_text(packages=RUNTIME_PACKAGES) -> str:
    return "".join(f"{name}=={metadata.version(name)}\n" for name in packages)


def model_description(stage: Path, bundle: Bundle) -> bytes:
    """modelDescription.xml of the staged slave: its class instantiated from the staged
    module (so the build runs the very code the FMU bundles), the capabilities set."""
    sys.path.insert(0, str(stage))
    try:
        module = importlib.import_module(bundle.module)
        slave_base = importlib.import_module(f"{bundle.package}.pythonfmu").Fmi2Slave
        classes = [c for c in vars(module).values() if isinstance(c, type) and issubclass(c, slave_base)]
        if len(classes) != 1:
            raise RuntimeError(f"{bundle.module}: expected one slave class, found {classes}")
        xml = classes[0](instance_name="build", resources=str(stage)).to_xml()
    finally:
        sys.path.remove(str(stage))
        for name in [m for m in sys.modules if m == bundle.module or m.split(".")[0] == bundle.package]:
            del sys.modules[name]
    xml.find("CoSimulation").attrib.update(CAPABILITIES)
    return parseString(tostring(xml, "UTF-8")).toprettyxml(encoding="UTF-8")


def write_fmu(out: Path, model_identifier: str, stage: Path, description: bytes) -> None:
    """Zip the files of ``stage``'s manifest as resources/ (not the bytecode the build's
    own import of the slave writes), the modelDescription and pythonfmu's libraries
    (binaries/<platform>/<model_identifier>.<ext>) into ``out``."""
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as fmu:
        fmu.writestr("modelDescription.xml", description)
        for rel in sorted((stage / MANIFEST).read_text(encoding="utf-8").split()):
            fmu.write(stage / rel, f"resources/{rel}")
        binaries = PYTHONFMU_DIR / "resources" / "binaries"
        for lib in sorted([*binaries.rglob("*.so"), *binaries.rglob("*.dll"), *binaries.rglob("*.dylib")]):
            platform = lib.parent.relative_to(binaries).as_posix()
            fmu.write(lib, f"binaries/{platform}/{model_identifier}{lib.suffix}")


def build(name: str, dest: Path, resources=None, filename: str | None = None) -> Path:
    """Build FMU ``name`` into ``dest`` (written atomically) as ``filename`` (default
    ``<name>.fmu``); ``resources`` replaces the FMU's resources hook (e.g. another hull
    for Vessel). Returns the FMU's path."""
    spec = FMUS[name]
    generate = resources or spec.get("resources")
    dest.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f"build_{name}_") as tmp:
        stage = Path(tmp) / "resources"
        stage.mkdir()
        bundle = stage_bundle(ROOT, name, spec["script"], spec["modules"] + SUPPORT, stage)
        (stage / "slavemodule.txt").write_text(bundle.module)
        (stage / "requirements.txt").write_text(requirements_text(spec.get("packages", RUNTIME_PACKAGES)))
        (stage / INTERPRETER_FILE).write_text(f"{sys.executable}\n")
        shutil.copy2(ROOT / "fmu_src" / PROBE_FILE, stage / PROBE_FILE)
        extra = generate(stage, CACHE) if generate else []
        write_manifest(stage, [*bundle.files, "slavemodule.txt", "requirements.txt", INTERPRETER_FILE, PROBE_FILE,
                               *(Path(p).resolve().relative_to(stage.resolve()).as_posix() for p in extra)])
        out = Path(tmp) / f"{name}.fmu"
        write_fmu(out, name, stage, model_description(stage, bundle))
        install_status_shim(out, name)
        final = dest / (filename or f"{name}.fmu")
        fd, partial = tempfile.mkstemp(prefix=f".{final.name}.", suffix=".tmp", dir=dest)
        os.close(fd)
        shutil.move(str(out), partial)
        os.replace(partial, final)
    return final


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dest", type=Path, default=ROOT / "build" / "fmu")
    parser.add_argument("names", nargs="*", default=list(FMUS), help="FMUs to build (default: all)")
    args = parser.parse_args(argv)
    for name in args.names:
        print(f"built {build(name, args.dest)}")
    # Foreign-host files of the coupled systems, once their FMUs are there.
    from fmu_src.osp_files import TWO_BODY, WITH_WINCH, write_osp_files
    for system in (TWO_BODY, WITH_WINCH):
        if all((args.dest / f"{name}.fmu").exists() for name in system.instances.values()):
            for path in write_osp_files(args.dest, system=system):
                print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
