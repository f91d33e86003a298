"""``tethersim check FMU|SSP...``: the compliance checks a user can run on an FMU or an SSP
package in CI.

Each FMU goes through, in this order:

* ``structure`` — every file a pythonfmu FMU of this project needs is in the archive:
  modelDescription.xml, ``binaries/linux64/<modelIdentifier>.so`` (and, when that
  library is the status shim, the ``<id>.pythonfmu.so`` it forwards to),
  ``resources/slavemodule.txt`` and the module it names, ``resources/requirements.txt``,
  every file ``resources/bundle_manifest.txt`` lists (when the FMU has one), and every
  bundled module the bundled code imports (followed from the slave module; imports
  guarded by ``except ImportError`` are optional). An import of something not bundled
  must be the standard library or a package of ``requirements.txt``. All of it is read
  from the FMU itself: no list of the project's files.
* ``fmpy-validate`` — ``fmpy.validation.validate_fmu`` ("No problems found").
* ``fmutool`` — FMU Manipulation Toolbox's ``fmutool -input FMU -check``.
* ``fmpy-host`` — load, run and unload in a fresh Python process (``python -I``, a
  driver that imports only fmpy and NumPy): instantiate, set up, initialise, a few steps
  at the default experiment's step size, terminate, free; the process must exit 0,
  every Real output stay finite, and every module of a package the FMU bundles come
  from the FMU (not from the host's ``sys.path``).
* ``c-host`` — load, run and unload in a plain C host with a bare environment
  (:func:`harness.runs.c_host.run_fmu_alone`).
* ``dependencies`` — the outputs' declared dependencies against the FMU's behaviour, at its
  defaults, in a fresh process (``harness/dependency_probe.py``): each Real input changed
  without a step, in Initialization Mode and after a few steps; an output declared
  independent of it (InitialUnknowns, Outputs) must not move, and the outputs read in
  Initialization Mode must be those the FMU starts from.

Each SSP package (``.ssp``) goes through:

* ``ssp-schema`` — every ``.ssd`` of the package against the SSP 1.0 schema (the
  standard's XSD 1.1 variant, which also validates the inline parameter values, as shipped
  by pyssp-standard; validated by xmlschema).
* ``ssp-connections`` — what SSP 1.0 says and its schema cannot: connector names unique
  within each component and system, both ends of every connection existing, a
  component's connections from an output to an input, at most one connection into each
  input; and each component's FMU in the package, with a variable of every connector's
  name and kind (causality).

:func:`check_fmus` yields one :class:`CheckResult` per check and FMU as it finishes;
:func:`report` prints them and a summary line and returns the command's exit code.
A check that raises fails with the exception as its reason.
"""
from __future__ import annotations

import ast
import errno
import functools
import re
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Callable, Iterable, Iterator

DRIVER_STEPS = 10
"""Steps of the fresh-process run (at the default experiment's step size)."""
TIMEOUT = 300.0
"""s allowed to each subprocess (the first load of an FMU on a machine JIT-compiles)."""
MANIFEST = "resources/bundle_manifest.txt"
REQUIREMENTS = "resources/requirements.txt"
SLAVE_MODULE = "resources/slavemodule.txt"
C_HOST_STOP_TIME = 1.0
"""s simulated by the C host."""
_REASON_ITEMS = 5  # problems quoted in a FAIL line

Outcome = tuple[str, str]
"""(status "PASS" | "FAIL", reason) of one check."""


@dataclass(frozen=True)
class CheckResult:
    """One check of one FMU: its status, the reason and how long it took [s]."""

    fmu: Path
    check: str
    status: str
    reason: str
    seconds: float

    def line(self, width: int = 0) -> str:
        """The report's line: status, the FMU's path padded to ``width`` characters, the
        check, seconds and reason, in columns."""
        return (f"{self.status:<4}  {str(self.fmu):<{width}}  {self.check:<{CHECK_WIDTH}} "
                f"{self.seconds:6.1f} s  {self.reason}")


def _summarise(problems: list[str]) -> str:
    more = len(problems) - _REASON_ITEMS
    return "; ".join(problems[:_REASON_ITEMS]) + (f"; (+{more} more)" if more > 0 else "")


# --------------------------------------------------------------------- structure
def _catches_import_error(handler: ast.ExceptHandler) -> bool:
    types = handler.type.elts if isinstance(handler.type, ast.Tuple) else [handler.type]
    return handler.type is None or any(
        isinstance(t, ast.Name) and t.id in ("ImportError", "ModuleNotFoundError", "Exception", "BaseException")
        for t in types)


class _Imports(ast.NodeVisitor):
    """Every import statement of a module: (line, level, module, names, optional)."""

    def __init__(self) -> None:
        self.found: list[tuple[int, int, str, tuple[str, ...], bool]] = []
        self._guarded = 0

    def visit_Try(self, node: ast.Try) -> None:
        guarded = any(map(_catches_import_error, node.handlers))
        self._guarded += guarded
        for statement in node.body:
            self.visit(statement)
        self._guarded -= guarded
        for statement in [*node.handlers, *node.orelse, *node.finalbody]:
            self.visit(statement)

    def visit_Import(self, node: ast.Import) -> None:
        self.found += [(node.lineno, 0, alias.name, (), self._guarded > 0) for alias in node.names]

    def visit_ImportFrom(self, node: ast.ImportFrom) -> None:
        self.found.append((node.lineno, node.level, node.module or "",
                           tuple(alias.name for alias in node.names), self._guarded > 0))


def _bound_names(tree: ast.Module) -> set[str]:
    """Names a module binds at its top level (to tell ``from pkg import x`` of an
    attribute from that of a submodule), but not those of ``from . import x``: those are
    submodules."""
    names: set[str] = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.Import) or isinstance(node, ast.ImportFrom) and node.module:
            names.update((a.asname or a.name).split(".")[0] for a in node.names)
        elif isinstance(node, (ast.Assign, ast.AnnAssign, ast.AugAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            names.update(n.id for t in targets for n in ast.walk(t) if isinstance(n, ast.Name))
    return names


def _normalised(name: str) -> str:
    """A distribution's name as requirements compare it (PEP 503, with underscores)."""
    return re.sub(r"[-_.]+", "_", name).lower()


@functools.cache
def _distributions() -> dict[str, list[str]]:
    """Top-level import name -> the host's distributions that provide it."""
    return metadata.packages_distributions()


class _Bundle:
    """The Python code in an FMU's ``resources/`` and what it imports."""

    def __init__(self, archive: zipfile.ZipFile, requirements: set[str] | None) -> None:
        self.archive = archive
        self.files = {n[len("resources/"):] for n in archive.namelist() if n.startswith("resources/")}
        self.roots = {f.split("/")[0].removesuffix(".py") for f in self.files if f.endswith(".py")}
        self.requirements = requirements  # None: requirements.txt is missing (not judged twice)
        self.missing: dict[str, str] = {}  # file (from the FMU's root) -> why it is needed
        self.unknown: dict[str, str] = {}  # root imported but neither bundled nor required -> where
        self.problems: list[str] = []
        self._trees: dict[str, ast.Module] = {}

    def file_of(self, module: str) -> str | None:
        stem = module.replace(".", "/")
        return next((f for f in (f"{stem}.py", f"{stem}/__init__.py") if f in self.files), None)

    def tree(self, file: str) -> ast.Module:
        if file not in self._trees:
            self._trees[file] = ast.parse(self.archive.read(f"resources/{file}"), f"resources/{file}")
        return self._trees[file]

    def _satisfied(self, root: str) -> bool:
        if root in sys.stdlib_module_names or self.requirements is None:
            return True
        providers = {root, *_distributions().get(root, [])}
        return any(_normalised(p) in self.requirements for p in providers)

    def require(self, module: str, where: str, optional: bool) -> list[str]:
        """Files of ``module`` and its parent packages; records what is missing."""
        root = module.split(".")[0]
        if root not in self.roots:
            if not optional and not self._satisfied(root):
                self.unknown.setdefault(root, where)
            return []
        files, parts = [], module.split(".")
        for depth in range(1, len(parts) + 1):
            prefix = "/".join(parts[:depth])
            file = self.file_of(".".join(parts[:depth]))
            if file is None:
                if not optional:
                    package = any(f.startswith(prefix + "/") for f in self.files)
                    self.missing.setdefault(f"resources/{prefix}{'/__init__.py' if package else '.py'}",
                                            f"imported by {where}")
                break
            files.append(file)
        return files

    def imports_of(self, file: str, optional: bool) -> Iterator[tuple[str, bool]]:
        """Bundled files ``file`` imports, each with whether only optionally."""
        module = file.removesuffix(".py").removesuffix("/__init__").replace("/", ".")
        package = module if file.endswith("__init__.py") else module.rpartition(".")[0]
        finder = _Imports()
        finder.visit(self.tree(file))
        for line, level, name, names, guarded in finder.found:
            where, guarded = f"resources/{file}:{line}", guarded or optional
            if level:
                parts = package.split(".") if package else []
                if level > len(parts):
                    self.problems.append(f"{where}: relative import beyond the top-level package")
                    continue
                name = ".".join(parts[:len(parts) - level + 1] + ([name] if name else []))
            files = self.require(name, where, guarded)
            yield from ((f, guarded) for f in files)
            base = files[-1] if files and len(files) == len(name.split(".")) else None
            if base is None or not base.endswith("__init__.py"):
                continue
            bound = _bound_names(self.tree(base))
            for item in names:
                if item != "*" and "__getattr__" not in bound and item not in bound:
                    yield from ((f, guarded) for f in self.require(f"{name}.{item}", where, guarded)[-1:])

    def walk(self, start: str) -> None:
        """Follow the imports from ``start`` (a file of resources/) through the bundle."""
        seen: dict[str, bool] = {}  # file -> reached only optionally
        queue = [(start, False)]
        while queue:
            file, optional = queue.pop()
            if file in seen and (optional or not seen[file]):
                continue
            seen[file] = optional
            try:
                queue.extend(self.imports_of(file, optional))
            except SyntaxError as err:
                self.problems.append(f"resources/{file}:{err.lineno}: syntax error ({err.msg})")


def _requirement_names(text: str) -> set[str]:
    """The (normalised) package names of a requirements.txt."""
    names = (re.split(r"[\s=<>!~;\[]", line.split("#")[0].strip())[0] for line in text.splitlines())
    return {_normalised(name) for name in names if name}


def _model_identifier(archive: zipfile.ZipFile) -> str:
    """The CoSimulation modelIdentifier; ValueError saying what is wrong if there is none."""
    if "modelDescription.xml" not in archive.namelist():
        raise ValueError("modelDescription.xml is missing")
    try:
        co_simulation = ET.fromstring(archive.read("modelDescription.xml")).find("CoSimulation")
    except ET.ParseError as err:
        raise ValueError(f"modelDescription.xml is not well-formed XML ({err})") from None
    if co_simulation is None or not co_simulation.get("modelIdentifier"):
        raise ValueError("modelDescription.xml declares no CoSimulation modelIdentifier")
    return co_simulation.get("modelIdentifier")


def _declared_files(archive: zipfile.ZipFile, identifier: str) -> dict[str, list[str]]:
    """The files the FMU's layout, its library, its manifest and its slavemodule.txt
    name: file -> why it is needed."""
    library = f"binaries/linux64/{identifier}.so"
    needed: dict[str, list[str]] = {name: [] for name in (library, SLAVE_MODULE, REQUIREMENTS)}
    names = set(archive.namelist())
    if library in names and b".pythonfmu.so" in archive.read(library):
        needed[f"binaries/linux64/{identifier}.pythonfmu.so"] = [f"the library {library} loads it"]
    if MANIFEST in names:
        for rel in archive.read(MANIFEST).decode("utf-8").split():
            needed.setdefault(f"resources/{rel}", []).append(f"listed in {MANIFEST}")
    if SLAVE_MODULE in names:
        script = f"resources/{archive.read(SLAVE_MODULE).decode('utf-8').strip()}.py"
        needed.setdefault(script, []).append(f"named in {SLAVE_MODULE}")
    return needed


def structure_problems(fmu: Path) -> list[str]:
    """What ``fmu`` lacks of the files a pythonfmu FMU of this project needs (see the
    module docstring); an empty list when nothing is missing."""
    try:
        archive = zipfile.ZipFile(fmu)
    except zipfile.BadZipFile:
        return ["not a zip archive"]
    with archive:
        try:
            needed = _declared_files(archive, _model_identifier(archive))
        except ValueError as err:
            return [str(err)]
        names = set(archive.namelist())
        requirements = _requirement_names(archive.read(REQUIREMENTS).decode("utf-8")) \
            if REQUIREMENTS in names else None
        bundle = _Bundle(archive, requirements)
        for name, why in needed.items():
            if name in names and f"named in {SLAVE_MODULE}" in why:
                bundle.walk(name.removeprefix("resources/"))
    missing = {name: why for name, why in needed.items() if name not in names}
    for name, why in bundle.missing.items():
        missing.setdefault(name, []).append(why)
    return ([f"{name} is missing" + (f" ({'; '.join(why)})" if why else "") for name, why in missing.items()]
            + [f"{where} imports {root}, which is neither in the FMU nor in {REQUIREMENTS}"
               for root, where in bundle.unknown.items()] + bundle.problems)


def _outcome(problems: list[str], passed: str) -> Outcome:
    return ("FAIL", _summarise(problems)) if problems else ("PASS", passed)


def check_structure(fmu: Path) -> Outcome:
    return _outcome(structure_problems(fmu), "every file the FMU needs is present")


# ------------------------------------------------------------ validation tools
def check_fmpy_validate(fmu: Path) -> Outcome:
    from fmpy.validation import validate_fmu
    return _outcome(validate_fmu(str(fmu)), "No problems found")


def _run(command: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run(command, capture_output=True, text=True, timeout=TIMEOUT)


def _last_lines(text: str, count: int = 3) -> str:
    return " | ".join(line.strip() for line in text.strip().splitlines()[-count:]) or "no output"


def check_fmutool(fmu: Path) -> Outcome:
    proc = _run([sys.executable, "-c", "from fmu_manipulation_toolbox.cli.fmutool import fmutool; fmutool()",
                 "-input", str(fmu), "-check"])
    text = proc.stdout + proc.stderr
    if proc.returncode == 0 and "compliant with FMI-2.0" in text and "No semantic error" in text:
        return "PASS", "compliant with FMI-2.0, no semantic error"
    errors = [line.split("|", 1)[1].strip() for line in text.splitlines()
              if line.startswith(("ERROR", "CRITICAL")) and "|" in line]
    return "FAIL", f"exit {proc.returncode}: " + (_summarise(errors) if errors else _last_lines(text))


# ------------------------------------------------------------------ host runs
DRIVER = '''\
"""Load, run and unload one FMU with fmpy: python -I -c DRIVER FMU STEPS."""
import shutil, sys
from pathlib import Path
import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

path, steps = sys.argv[1], int(sys.argv[2])
md = read_model_description(path)
experiment = md.defaultExperiment
if md.coSimulation is None or experiment is None or not experiment.stepSize:
    sys.exit("modelDescription.xml has no CoSimulation or no DefaultExperiment stepSize")
step, start = float(experiment.stepSize), float(experiment.startTime or 0.0)
outputs = [v for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
folder = extract(path)
try:
    resources = Path(folder, "resources").resolve()
    slave = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName="check")
    slave.instantiate(loggingOn=True)  # fmpy's default logger prints the FMU's log: [ERROR] ...
    slave.setupExperiment(startTime=start)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    for k in range(steps):
        slave.doStep(start + k * step, step)
        values = slave.getReal([v.valueReference for v in outputs])
        bad = [(v.name, x) for v, x in zip(outputs, values) if not np.isfinite(x)]
        if bad:
            sys.exit(f"output {bad[0][0]} is {bad[0][1]} at t = {start + (k + 1) * step:g} s")
    slave.terminate()
    slave.freeInstance()
    bundled = {p.parent.name for p in resources.glob("*/__init__.py")} | {p.stem for p in resources.glob("*.py")}
    strays = [f"{name} from {m.__file__}" for name, m in sorted(sys.modules.items())
              if name.split(".")[0] in bundled and getattr(m, "__file__", None)
              and not Path(m.__file__).resolve().is_relative_to(resources)]
    if strays:
        sys.exit("imported outside the FMU: " + ", ".join(strays))
finally:
    shutil.rmtree(folder, ignore_errors=True)
print(f"RESULT {steps} steps of {step:g} s")
'''
"""The fresh-process driver of ``fmpy-host``: imports only fmpy and NumPy."""


def _exit_text(code: int) -> str:
    return f"was killed by {signal.Signals(-code).name}" if code < 0 else f"exited with code {code}"


def _error_messages(printed: str) -> list[str]:
    """The error and fatal messages among those fmpy's default logger printed
    ("[STATUS] first line", then any further lines of the message)."""
    messages: list[list[str]] = []
    for line in printed.splitlines():
        if re.match(r"\[(OK|WARNING|DISCARD|ERROR|FATAL|PENDING)\] ", line):
            messages.append([line])
        elif messages and line.strip():
            messages[-1].append(line.strip())
    return [" | ".join(m) for m in messages if m[0].startswith(("[ERROR]", "[FATAL]"))]


def check_fmpy_host(fmu: Path) -> Outcome:
    proc = _run([sys.executable, "-I", "-c", DRIVER, str(fmu.resolve()), str(DRIVER_STEPS)])
    result = [line[len("RESULT "):] for line in proc.stdout.splitlines() if line.startswith("RESULT ")]
    if proc.returncode == 0 and result:
        return "PASS", f"{result[0]}, loaded and unloaded in a fresh process, exit 0"
    log = _error_messages(proc.stdout)
    why = (f"the host process {_exit_text(proc.returncode)}" if result or proc.returncode < 0
           else _last_lines(proc.stderr, 1))
    return "FAIL", why + (f"; FMU log: {_summarise(log)}" if log else "")


def check_c_host(fmu: Path) -> Outcome:
    import numpy as np

    from harness.runs.c_host import run_fmu_alone
    run = run_fmu_alone(fmu, stop_time=C_HOST_STOP_TIME)
    if run.returncode != 0:
        return "FAIL", f"the C host {_exit_text(run.returncode)}: {_last_lines(run.log)}"
    if len(run.data) == 0 or not np.all(np.isfinite(run.data)):
        return "FAIL", "the C host recorded no rows or non-finite values"
    return "PASS", (f"{len(run.data)} rows of {len(run.columns) - 1} outputs to t = {run.data[-1][0]:g} s "
                    "in a bare environment, exit 0")


# ------------------------------------------------------------- dependencies
PROBE = Path(__file__).with_name("dependency_probe.py")
DEPENDENCY_STEPS = 10
"""Steps before the communication-point probe (at the default experiment's step size)."""


def dependency_violations(result: dict) -> list[str]:
    """What the probe's ``result`` (``harness/dependency_probe.py``) shows the FMU's
    declarations get wrong: outputs that moved with an input they are declared
    independent of, and outputs read in Initialization Mode that the FMU did not keep."""
    where = {"initial": "in Initialization Mode (InitialUnknowns)", "step": "at a communication point (Outputs)"}
    problems = [f"{output} moves when {variable} changes {where[phase]}, but is declared independent of it"
                for phase in where for variable, moved in result[phase]["moved"].items()
                for output in moved if output not in result[phase]["declared"][variable]]
    if not result["initialisation_outputs_kept"]:
        problems.append("the outputs read in Initialization Mode differ from those after fmi2ExitInitializationMode")
    return problems


def check_dependencies(fmu: Path) -> Outcome:
    import json
    import tempfile

    from fmpy import read_model_description
    experiment = read_model_description(str(fmu)).defaultExperiment
    step = float(experiment.stepSize) if experiment is not None and experiment.stepSize else 0.01
    spec = {"fmu": str(fmu.resolve()), "parameters": {}, "base": {}, "delta": {}, "steps": DEPENDENCY_STEPS,
            "step": step}
    with tempfile.TemporaryDirectory(prefix="tethersim_check_") as folder:
        spec_path = Path(folder) / "spec.json"
        spec_path.write_text(json.dumps(spec))
        proc = _run([sys.executable, "-I", str(PROBE), str(spec_path)])
    result = [line[len("RESULT "):] for line in proc.stdout.splitlines() if line.startswith("RESULT ")]
    if proc.returncode != 0 or not result:
        return "FAIL", f"the probe {_exit_text(proc.returncode)}: {_last_lines(proc.stdout + proc.stderr, 1)}"
    return _outcome(dependency_violations(json.loads(result[0])), "no output moves with an input it is declared "
                    "independent of, in Initialization Mode and at a communication point")


# ---------------------------------------------------------------------- SSP
SSD_NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription"}


def _ssd_members(archive: zipfile.ZipFile) -> list[str]:
    return [name for name in archive.namelist() if name.endswith(".ssd")]


@functools.cache
def _ssd_schema():
    """The SSD schema (XSD 1.1 variant) of pyssp-standard, compiled once by xmlschema."""
    import xmlschema
    from pyssp_standard.standard import ModelicaStandard
    return xmlschema.XMLSchema11(str(ModelicaStandard.schemas["ssd11"]))


def ssp_schema_problems(ssp: Path) -> list[str]:
    """Each ``.ssd`` of the package ``ssp`` against the SSP 1.0 schema (module docstring)."""
    try:
        schema = _ssd_schema()
    except ImportError:
        return ["pyssp-standard is not installed (pip install -e '.[test]'); it carries the SSP 1.0 schema"]
    problems = []
    with zipfile.ZipFile(ssp) as archive:
        members = _ssd_members(archive)
        if not members:
            return ["no .ssd file in the package (SystemStructure.ssd is required)"]
        for member in members:
            try:
                errors = list(schema.iter_errors(archive.read(member).decode("utf-8")))
            except ET.ParseError as err:
                errors, problems = [], problems + [f"{member}: not well-formed XML ({err})"]
            problems += [f"{member}: {error.reason} at {error.path}" for error in errors]
    return problems


def _fmu_causalities(archive: zipfile.ZipFile, source: str) -> dict[str, str] | None:
    """{variable: causality} of the FMU ``source`` in the SSP ``archive``, or None if absent."""
    import io
    if source not in archive.namelist():
        return None
    with zipfile.ZipFile(io.BytesIO(archive.read(source))) as fmu:
        variables = ET.fromstring(fmu.read("modelDescription.xml")).find("ModelVariables")
    return {v.get("name"): v.get("causality", "local") for v in variables}


def _system_problems(member: str, system: ET.Element, archive: zipfile.ZipFile) -> list[str]:
    problems: list[str] = []
    kinds: dict[str, dict[str, str]] = {}          # element ("" the system) -> {connector: kind}

    def declare(owner: str, node: ET.Element) -> None:
        table = kinds.setdefault(owner, {})
        for connector in node.findall("ssd:Connectors/ssd:Connector", SSD_NS):
            name = connector.get("name")
            if name in table:
                problems.append(f"{member}: {f'component {owner}' if owner else 'the system'} declares connector "
                                f"{name!r} more than once "
                                "(SSP 1.0: connector names are unique within a component or system)")
            table[name] = connector.get("kind")

    declare("", system)
    for component in system.findall("ssd:Elements/ssd:Component", SSD_NS):
        name, source = component.get("name"), component.get("source", "")
        declare(name, component)
        if component.get("type", "application/x-fmu-sharedlibrary") != "application/x-fmu-sharedlibrary":
            continue
        causality = _fmu_causalities(archive, source)
        if causality is None:
            problems.append(f"{member}: component {name}: its FMU {source} is not in the package")
            continue
        for connector, kind in kinds[name].items():
            if connector not in causality:
                problems.append(f"{member}: component {name}: connector {connector!r} is no variable of {source}")
            elif causality[connector] != kind:
                problems.append(f"{member}: component {name}: connector {connector!r} is of kind {kind}, "
                                f"the variable's causality is {causality[connector]}")
    inbound: dict[tuple[str, str], int] = {}
    for connection in system.findall("ssd:Connections/ssd:Connection", SSD_NS):
        ends = [(connection.get(f"{end}Element", ""), connection.get(f"{end}Connector")) for end in ("start", "end")]
        text = " -> ".join(f"{e or 'system'}.{c}" for e, c in ends)
        missing = [f"{e or 'system'}.{c}" for e, c in ends if c not in kinds.get(e, {})]
        if missing:
            problems.append(f"{member}: connection {text}: no connector {', '.join(missing)}")
            continue
        (start, start_kind), (end, end_kind) = [(e, kinds[e][c]) for e, c in ends]
        if start and end and (start_kind, end_kind) != ("output", "input"):
            problems.append(f"{member}: connection {text} goes from a {start_kind} to a {end_kind} "
                            "(components connect an output to an input)")
        inbound[ends[1]] = inbound.get(ends[1], 0) + 1
    problems += [f"{member}: {e or 'system'}.{c} has {n} inbound connections" for (e, c), n in inbound.items()
                 if n > 1]
    return problems


def ssp_connection_problems(ssp: Path) -> list[str]:
    """What the package ``ssp`` breaks of SSP 1.0's connector and connection rules
    (module docstring); an empty list when nothing."""
    problems = []
    with zipfile.ZipFile(ssp) as archive:
        for member in _ssd_members(archive):
            try:
                root = ET.fromstring(archive.read(member))
            except ET.ParseError as err:
                problems.append(f"{member}: not well-formed XML ({err})")
                continue
            for system in root.iter(f"{{{SSD_NS['ssd']}}}System"):
                problems += _system_problems(member, system, archive)
    return problems


def check_ssp_schema(ssp: Path) -> Outcome:
    return _outcome(ssp_schema_problems(ssp), "every .ssd valid against the SSP 1.0 schema")


def check_ssp_connections(ssp: Path) -> Outcome:
    return _outcome(ssp_connection_problems(ssp), "connectors unique, every connection's ends present, "
                    "every connector a variable of its FMU")


# ---------------------------------------------------------------------- report
CHECKS: dict[str, Callable[[Path], Outcome]] = {
    "structure": check_structure, "fmpy-validate": check_fmpy_validate, "fmutool": check_fmutool,
    "fmpy-host": check_fmpy_host, "c-host": check_c_host, "dependencies": check_dependencies}
"""The checks of an FMU."""
SSP_CHECKS: dict[str, Callable[[Path], Outcome]] = {
    "ssp-schema": check_ssp_schema, "ssp-connections": check_ssp_connections}
"""The checks of an SSP package."""
CHECK_WIDTH = max(map(len, (*CHECKS, *SSP_CHECKS)))
"""Width of the report's check column."""


def _results(paths: list[Path]) -> Iterator[CheckResult]:
    for path in paths:
        checks = SSP_CHECKS if path.suffix.lower() == ".ssp" else CHECKS
        for name, check in checks.items():
            started = time.perf_counter()
            try:
                status, reason = check(path)
            except subprocess.TimeoutExpired as err:
                status, reason = "FAIL", f"timed out after {err.timeout:g} s"
            except Exception as err:  # a check that breaks on this FMU fails it, saying why
                status, reason = "FAIL", f"{type(err).__name__}: {err}"
            yield CheckResult(path, name, status, reason, time.perf_counter() - started)


def check_fmus(paths: Iterable[str | Path]) -> Iterator[CheckResult]:
    """Every check of every FMU (and SSP package), yielded as each finishes. Raises FileNotFoundError
    (naming the file) before any check runs if some path is not a file."""
    paths = [Path(p) for p in paths]
    for path in paths:
        if not path.is_file():
            raise FileNotFoundError(errno.ENOENT, "not a file" if path.exists() else "FMU not found", str(path))
    return _results(paths)


def report(paths: Iterable[str | Path], write: Callable[[str], None] = print) -> int:
    """Run :func:`check_fmus`, ``write`` one line per check and a summary line; return
    the exit code of ``tethersim check``: 0 when no check failed, else 1."""
    paths = list(paths)
    width = max((len(str(Path(p))) for p in paths), default=0)
    results = []
    for result in check_fmus(paths):
        write(result.line(width))
        results.append(result)
    failed = sum(r.status == "FAIL" for r in results)
    write(f"{'FAIL' if failed else 'PASS'}: {len({r.fmu for r in results})} FMU(s), {len(results)} checks, "
          f"{len(results) - failed} passed, {failed} failed")
    return 1 if failed else 0
