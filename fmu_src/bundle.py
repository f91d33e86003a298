"""Stage an FMU's Python code under package names that belong to that FMU alone.

Every pythonfmu FMU runs in its host's one interpreter, and pythonfmu puts each FMU's
``resources`` folder first on ``sys.path``. Two FMUs that both bundled top-level
packages named ``models``, ``fmu_src`` or ``pythonfmu`` would share whichever copy was
imported first, so Vessel.fmu followed by TetherCage.fmu failed with ``No module named
'models.tether_model'``, and an FMU could silently run a checkout's or another
version's modules. Here each FMU's code goes into one package of its own:

    resources/<Model>_<tag>.py            the slave module (named in slavemodule.txt)
    resources/tethersim_<model>_<tag>/    the package: models/, fmu_src/ (the slave's
                                          script among them), pythonfmu/

The slave module only imports the slave class ``<Model>`` from the package's copy of the
script: pythonfmu runs the slave module again at every fmi2Instantiate, and a module
that defined the class made a class per instantiation that never died
(``fmu_src/slave_support.hold_slave_module``).

``<tag>`` is a hash of everything bundled, so FMUs built from different versions never
share a name, and FMUs built from the same sources (Vessel FMUs of two hulls) share
identical code only. The copies' imports of ``models``, ``fmu_src`` and ``pythonfmu``
are rewritten to the package (``from models.errors import X`` →
``from tethersim_tethercage_<tag>.models.errors import X``), keeping line numbers, so
nothing of the host's ``sys.path`` (an editable install, a decoy ``models``) is
imported. The project's own sources keep plain absolute imports.

Every module of the package also ships its bytecode for the build's interpreter
(``__pycache__/<module>.<cache tag>.pyc``, checked-hash: valid wherever the FMU is
unpacked, since a host's unpacking gives the files new times, and recompiled by Python
when the source beside it differs): a host that unpacks the FMU into a new folder at
every load compiled some 230 kB of source at every load otherwise (about 45 ms for
TetherCage). Another interpreter version ignores these files and compiles the source.
"""
from __future__ import annotations

import ast
import hashlib
import importlib.util
import py_compile
from dataclasses import dataclass
from pathlib import Path

import pythonfmu

BUNDLED_ROOTS = ("models", "fmu_src", "pythonfmu")
"""Top-level packages whose imports are rewritten into the FMU's own package."""

PYTHONFMU_DIR = Path(pythonfmu.__file__).resolve().parent
# pythonfmu's command-line modules, not imported by the package (its __init__ does import the
# builder, which needs only the standard library)
_PYTHONFMU_BUILD_ONLY = {"__main__.py", "csvbuilder.py", "deploy.py"}

MANIFEST = "bundle_manifest.txt"
"""resources/<MANIFEST>: every bundled file, one path relative to resources/ a line."""


@dataclass(frozen=True)
class Bundle:
    package: str        # the FMU's package (a folder of resources/)
    module: str         # the slave module's name (resources/<module>.py)
    files: tuple[str, ...]  # every file written, relative to the stage


def rewrite_imports(source: str, package: str, filename: str = "<source>") -> str:
    """``source`` with its absolute imports of BUNDLED_ROOTS moved into ``package``.

    Each rewritten statement keeps its first line and is padded with newlines to its
    old extent, so line numbers in tracebacks stay those of the project's file.
    ``import models.x`` without ``as`` would bind ``package`` instead of ``models`` and
    is refused (ValueError), as is any star import of a bundled module.
    """
    tree = ast.parse(source, filename)
    edits = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module \
                and node.module.split(".")[0] in BUNDLED_ROOTS:
            if any(alias.name == "*" for alias in node.names):
                raise ValueError(f"{filename}:{node.lineno}: star import from {node.module}")
            new = ast.ImportFrom(module=f"{package}.{node.module}", names=node.names, level=0)
        elif isinstance(node, ast.Import) and any(a.name.split(".")[0] in BUNDLED_ROOTS for a in node.names):
            names = []
            for alias in node.names:
                if alias.name.split(".")[0] in BUNDLED_ROOTS:
                    if alias.asname is None:
                        raise ValueError(f"{filename}:{node.lineno}: write 'import {alias.name} as ...' "
                                         f"or 'from ... import ...' (bundled code is renamed)")
                    alias = ast.alias(name=f"{package}.{alias.name}", asname=alias.asname)
                names.append(alias)
            new = ast.Import(names=names)
        else:
            continue
        edits.append((node.lineno, node.col_offset, node.end_lineno, node.end_col_offset,
                      ast.unparse(new) + "\n" * (node.end_lineno - node.lineno)))
    lines = source.splitlines(keepends=True)
    for start, col, end, end_col, text in sorted(edits, reverse=True):
        head, tail = lines[start - 1][:col], lines[end - 1][end_col:]
        lines[start - 1:end] = [head + text + tail]
    return "".join(lines)


def _sources(project_root: Path, modules: list[str]) -> dict[str, bytes]:
    """Package-relative path → content of every Python file to bundle: the project's
    ``modules`` (paths relative to ``project_root``) and pythonfmu's run-time modules."""
    files = {rel: (project_root / rel).read_bytes() for rel in modules}
    for path in sorted(PYTHONFMU_DIR.glob("*.py")):
        if path.name not in _PYTHONFMU_BUILD_ONLY:
            files[f"pythonfmu/{path.name}"] = path.read_bytes()
    return files


def stage_bundle(project_root: Path, model: str, script: str, modules: list[str], stage: Path) -> Bundle:
    """Write FMU ``model``'s code into ``stage`` (the future ``resources`` folder).

    ``script``: the slave script (relative to ``project_root``); ``modules``: the
    project files it needs (relative paths, e.g. ``models/errors.py``). Writes the
    package, the slave module and the manifest; returns the names.
    """
    sources = _sources(project_root, modules)
    script_source = (project_root / script).read_bytes()
    digest = hashlib.sha256(model.encode())
    for rel in sorted(sources):
        digest.update(rel.encode() + b"\0" + sources[rel] + b"\0")
    digest.update(script_source)
    tag = digest.hexdigest()[:12]
    package, module = f"tethersim_{model.lower()}_{tag}", f"{model}_{tag}"

    written = []
    package_dir = stage / package
    init_files = {Path(rel).parent / "__init__.py" for rel in sources} | {Path("__init__.py")}
    for rel in sorted(init_files):
        if rel.as_posix() not in sources:
            sources[rel.as_posix()] = f'"""Bundled code of {model}.fmu (fmu_src/bundle.py)."""\n'.encode()
    for rel, content in sorted(sources.items()):
        target = package_dir / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(rewrite_imports(content.decode("utf-8"), package, rel), encoding="utf-8")
        written += [f"{package}/{rel}", _bytecode(target, stage)]
    script_copy = package_dir / script
    script_copy.write_text(rewrite_imports(script_source.decode("utf-8"), package, script), encoding="utf-8")
    written += [f"{package}/{script}", _bytecode(script_copy, stage)]
    (stage / f"{module}.py").write_text(slave_module(model, package, Path(script).with_suffix("").as_posix()),
                                        encoding="utf-8")
    written.append(f"{module}.py")
    return Bundle(package, module, tuple(written))


def _bytecode(source: Path, stage: Path) -> str:
    """Compile ``source`` to its checked-hash ``.pyc`` beside it (``__pycache__``, this
    interpreter's cache tag); the path written, relative to ``stage``."""
    pyc = Path(importlib.util.cache_from_source(str(source)))
    py_compile.compile(str(source), cfile=str(pyc), doraise=True,
                       invalidation_mode=py_compile.PycInvalidationMode.CHECKED_HASH)
    return pyc.relative_to(stage).as_posix()


def slave_module(model: str, package: str, script_module: str) -> str:
    """The source of the slave module of FMU ``model``: the import of class ``model``
    from the package's copy of the script (``script_module``, e.g. ``fmu_src/TetherCage``)."""
    dotted = f"{package}.{script_module.replace('/', '.')}"
    return (f'"""The slave module of {model}.fmu (resources/slavemodule.txt; fmu_src/bundle.py). pythonfmu runs\n'
            f'it at every fmi2Instantiate: it makes nothing new (fmu_src/slave_support.py, hold_slave_module)."""\n'
            f"from {dotted} import {model}\n"
            f"from {package}.fmu_src.slave_support import hold_slave_module\n\n"
            f"hold_slave_module(globals(), locals())\n")


def write_manifest(stage: Path, files: list[str]) -> Path:
    """resources/bundle_manifest.txt listing ``files`` (and itself)."""
    path = stage / MANIFEST
    path.write_text("".join(f"{rel}\n" for rel in sorted({*files, MANIFEST})), encoding="utf-8")
    return path
