"""Build time: a hull description → its mesh, its hydrodynamic database (cached) and
the hull-specific parameter defaults that Vessel.fmu bundles as resources.

A :class:`HullSpec` names a parametric hull (``wigley``, ``cylinder``, ``box``,
``semisub``, with the keyword arguments of :mod:`models.vessel.hulls` /
:mod:`models.vessel.semisub`) or a mesh file (``mesh``: any format of
:mod:`models.vessel.mesh_io`), its mass properties (G, radii of gyration; mass
None = ρV, floating at the design waterline), the A-frame sheave, and the capytaine
frequencies and wave directions, and the slender members that get Morison drag
(:mod:`models.vessel.morison`; rows x1, y1, z1, x2, y2, z2, D, C_D, or by default the
hull's own: the semisub's columns and pontoons, none for the others). The database is solved by capytaine
(:mod:`models.vessel.hydrodb_build`, imported only on a cache miss) and cached as
``<cache>/vessel_db_<sha256>.npz`` keyed by everything that determines it (the hull
settings with the resolved panel size, the mesh file's bytes, G, frequencies, directions,
the tail, and the source of the modules that make the mesh and the database), so rebuilds
of an FMU skip the BEM and a change of the BEM code does not reuse a stale database. Body
frame, SI units.

A parametric hull without a ``panel_size`` gets the panel rule's
(:mod:`models.vessel.panel_rule`, from the hull and the last frequency). Every FMU build
also estimates the error of its mesh from two more meshes (:mod:`models.vessel.mesh_convergence`:
:meth:`HullSpec.comparison_meshes`), prints the report and bundles it (``mesh_convergence.json``
and ``.txt``); the report is cached beside the database (``vessel_conv_<sha256>.json``).
The diffraction force is extended above the last frequency to ``tail_omega``
(:mod:`models.vessel.hydrodb`'s tail), so that short seas run.
"""
from __future__ import annotations

import hashlib
import inspect
import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from . import hulls, panel_rule, semisub
from .hydrodb import FORMAT_VERSION, HydroDatabase
from .hydrostatics import hydrostatics
from .mesh import Mesh
from .mesh_io import load_mesh
from .morison import Member
from .vessel_params import DATABASE_FILE, DEFAULTS_FILE, VesselParameters
_MAKERS = {"wigley": hulls.wigley, "cylinder": hulls.cylinder, "box": hulls.box, "semisub": semisub.semisub}
_SOURCES = ("hydrodb_build.py", "hydrodb.py", "froude_krylov.py", "wetted.py", "hydrostatics.py", "mesh.py",
            "mesh_io.py", "hulls.py", "semisub.py", "patches.py", "kinematics.py", "waterplane_lid.py")
CONVERGENCE_JSON, CONVERGENCE_TEXT = "mesh_convergence.json", "mesh_convergence.txt"
REFINEMENT = {"symmetric": (2.0 ** -0.5, 2.0 ** 0.5), "other": (2.0 ** 0.5, 2.0)}
"""Panel size factors of the convergence report's other meshes of a parametric hull: one
finer and one coarser for the hulls the BEM solves with both mirror symmetries (the
cylinder, the box, the Wigley: the finer, 2× the panels, costs about what the database
does), two coarser for the semi-submersible (solved whole: 2× its panels would cost 8×)."""


def keyword_defaults(function) -> dict:
    """The default values of ``function``'s keyword arguments."""
    return {name: p.default for name, p in inspect.signature(function).parameters.items()
            if p.default is not inspect.Parameter.empty}


@dataclass(frozen=True)
class HullSpec:
    """What a Vessel FMU's hull is made of (module doc).

    kind: "wigley", "cylinder", "box", "semisub" or "mesh"; shape: keyword arguments
    of the parametric hull, or {"path": FILE} for "mesh"; cog, gyration (roll, pitch,
    yaw radii), aframe: m, body frame; omega: (first, last, count) rad/s;
    directions: count of wave directions β evenly spread over [0, 2π) from π;
    tail_omega: rad/s, the diffraction tail's end (:mod:`models.vessel.hydrodb`; 5 rad/s
    covers JONSWAP, whose components reach 3 ω_p, down to Tp = 3.8 s);
    members: Morison members as rows (x1, y1, z1, x2, y2, z2, D, C_D) (m, body frame),
    None for the hull's default (:meth:`drag_members`). The members do not enter the
    database or its cache key: they are stored with the parameter defaults.
    roll_damping_ratio: the default linear roll damping ``damping.roll_linear`` as a
    fraction of critical at the roll natural frequency (:func:`roll_damping`)."""

    kind: str
    shape: dict
    cog: tuple
    gyration: tuple
    aframe: tuple
    mass: float | None = None
    omega: tuple = (0.1, 2.5, 25)
    directions: int = 12
    rho: float = 1025.0
    g: float = 9.81
    members: tuple | None = None
    roll_damping_ratio: float = 0.0
    tail_omega: float = 5.0

    def __post_init__(self):
        if self.kind not in (*_MAKERS, "mesh"):
            raise ValueError(f"hull kind must be one of {', '.join([*_MAKERS, 'mesh'])}, got {self.kind!r}")
        if self.kind == "mesh" and "path" not in self.shape:
            raise ValueError("a 'mesh' hull needs shape={'path': FILE}")
        for name in ("cog", "gyration", "aframe"):
            if len(getattr(self, name)) != 3:
                raise ValueError(f"{name} must have 3 components, got {getattr(self, name)!r}")
        if self.members is not None:
            object.__setattr__(self, "members", tuple(tuple(row) for row in self.members))
            self.drag_members()

    def drag_members(self) -> tuple[Member, ...]:
        """The members for Morison drag: the ``members`` rows (named "member 1", …; a bad
        row raises ParameterError naming it), else the hull's default."""
        if self.members is not None:
            return tuple(Member.from_row(row, f"member {i + 1}") for i, row in enumerate(self.members))
        return semisub.members(**self.shape) if self.kind == "semisub" else ()

    def panel_size(self) -> float | None:
        """The parametric hull's panel size (m): ``shape["panel_size"]`` if given, else the
        panel rule's (:mod:`models.vessel.panel_rule`; the semisub: its maker's default);
        None for a mesh file."""
        if self.kind == "mesh":
            return None
        if self.shape.get("panel_size") is not None:
            return float(self.shape["panel_size"])
        full = {**keyword_defaults(_MAKERS[self.kind]), **{k: v for k, v in self.shape.items() if v is not None}}
        if self.kind not in panel_rule.KINDS:
            return float(full["panel_size"])
        return panel_rule.panel_size(self.kind, full, self.frequencies()[-1], self.g)

    def _shape(self, scale: float = 1.0) -> dict:
        """The maker's keyword arguments (panel size resolved; ``scale``: the panel size
        multiplied by it, and the Wigley's draft rows divided by it, rounded: about
        1/scale² the panels)."""
        shape = {**self.shape, "panel_size": self.panel_size() * scale}
        if scale != 1.0 and self.kind == "wigley":
            rows = shape.get("draft_divisions", keyword_defaults(hulls.wigley)["draft_divisions"])
            shape["draft_divisions"] = max(2, round(rows / scale))
        return shape

    def mesh(self) -> Mesh:
        """The closed hull mesh (body frame)."""
        if self.kind == "mesh":
            return load_mesh(self.shape["path"])
        return _MAKERS[self.kind](**self._shape())

    def comparison_meshes(self) -> list[tuple[Mesh, str]]:
        """The meshes the convergence report solves besides the database's, and how each
        was made: a parametric hull's with the panel size scaled by :data:`REFINEMENT`
        (× 1/√2 and × √2, about 2× and ½ the panels; the semisub's × √2 and × 2), a mesh
        file's every panel split in 4."""
        if self.kind == "mesh":
            return [(self.mesh().subdivided(), "every panel split in 4")]
        out = []
        for factor in REFINEMENT["other" if self.kind == "semisub" else "symmetric"]:
            shape = self._shape(scale=factor)
            how = f"panel size {shape['panel_size']:.4g} m"
            if self.kind == "wigley":
                how += f", {shape['draft_divisions']} rows"
            out.append((_MAKERS[self.kind](**shape), how))
        return out

    def tail_end(self) -> float:
        """The diffraction tail's end (rad/s): ``tail_omega``, at least the last frequency."""
        return max(float(self.tail_omega), float(self.frequencies()[-1]))

    def frequencies(self) -> np.ndarray:
        lo, hi, n = self.omega
        return np.linspace(lo, hi, int(n))

    def wave_directions(self) -> np.ndarray:
        return np.mod(np.pi + 2 * np.pi * np.arange(self.directions) / self.directions, 2 * np.pi)

    def cache_key(self) -> str:
        """sha256 of everything the database depends on (settings, mesh file, code)."""
        shape = {k: v for k, v in self.shape.items() if k != "path"}
        if self.kind != "mesh":
            shape["panel_size"] = self.panel_size()
        settings = dict(kind=self.kind, shape=shape, cog=list(map(float, self.cog)),
                        omega=list(map(float, self.omega)), directions=self.directions, rho=self.rho, g=self.g,
                        tail_omega=self.tail_end(), format=FORMAT_VERSION)
        digest = hashlib.sha256(json.dumps(settings, sort_keys=True).encode())
        for name in _SOURCES:
            digest.update((Path(__file__).parent / name).read_bytes())
        if self.kind == "mesh":
            digest.update(Path(self.shape["path"]).read_bytes())
        return digest.hexdigest()


def database(spec: HullSpec, cache_dir: Path) -> HydroDatabase:
    """The hull's database: from ``cache_dir`` if present, else solved and cached."""
    path = Path(cache_dir) / f"vessel_db_{spec.cache_key()}.npz"
    if path.exists():
        return HydroDatabase.load(path)
    from .hydrodb_build import build_database
    db = build_database(spec.mesh(), spec.cog, spec.frequencies(), spec.wave_directions(), rho=spec.rho, g=spec.g,
                        tail_omega=spec.tail_end())
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    db.save(tmp)
    tmp.replace(path)
    return db


def convergence(spec: HullSpec, db: HydroDatabase, cache_dir: Path) -> dict:
    """The mesh convergence report of ``spec``'s database ``db``
    (:func:`models.vessel.mesh_convergence.convergence_report` with
    :meth:`HullSpec.comparison_meshes` and the FMU's parameter defaults): from
    ``cache_dir`` if present, else computed and cached (keyed by the database, the
    hull's mass properties and the report's code)."""
    digest = hashlib.sha256(spec.cache_key().encode())
    digest.update(json.dumps(asdict(spec), sort_keys=True, default=str).encode())
    for name in ("hull_build.py", "mesh_convergence.py", "rao.py", "vessel_model.py", "vessel_params.py"):
        digest.update((Path(__file__).parent / name).read_bytes())
    path = Path(cache_dir) / f"vessel_conv_{digest.hexdigest()}.json"
    if path.exists():
        return json.loads(path.read_text())
    from .mesh_convergence import convergence_report
    params = VesselParameters(**parameter_defaults(spec, db))
    report = convergence_report(db, params, spec.comparison_meshes(), own_mass=spec.mass is None)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(report, indent=1))
    tmp.replace(path)
    return report


def critical_damping(db: HydroDatabase, cog, inertia: float, dof: int) -> float:
    """Critical linear damping 2√(C_ii·(I_ii + A_ii(ω_n))) of dof ``dof`` (2 heave, 3 roll,
    4 pitch; N·s/m or N·m·s/rad) at its natural frequency ω_n = √(C_ii / (I_ii + A_ii(ω_n)))
    (fixed point, A_ii interpolated in the database ``db``): C_ii the restoring of the
    free-floating hull about G at ``cog`` (m, body frame), ``inertia`` I_ii its rigid-body
    mass or moment of inertia about G (kg, kg·m²); the uncoupled one-dof oscillator, whose
    damping ratio is b / (this)."""
    c = hydrostatics(db.hull(), np.asarray(cog, float), rho=db.rho, g=db.g).restoring_matrix()[dof, dof]
    if not c > 0.0:
        raise ValueError(f"dof {dof} has no positive restoring ({c:g}): no natural frequency")
    added = db.added_mass[:, dof, dof]
    total = inertia + db.added_mass_inf[dof, dof]
    for _ in range(50):
        total = inertia + float(np.interp(np.sqrt(c / total), db.omega, added))
    return float(2.0 * np.sqrt(c * total))


def roll_damping(spec: HullSpec, db: HydroDatabase, mass: float) -> float:
    """Linear roll damping b1 (N·m·s/rad) that is ``spec.roll_damping_ratio`` of
    critical (:func:`critical_damping` with I44 = m·k_roll²)."""
    if spec.roll_damping_ratio == 0.0:
        return 0.0
    return spec.roll_damping_ratio * critical_damping(db, spec.cog, mass * spec.gyration[0] ** 2, 3)


def parameter_defaults(spec: HullSpec, db: HydroDatabase) -> dict:
    """VesselParameters field values specific to the hull (mass, G, radii, A-frame,
    linear roll damping)."""
    names = ("x", "y", "z")
    values = {"mass": float(spec.mass) if spec.mass is not None else float(db.rho * db.volume)}
    values.update({f"cog_{n}": float(v) for n, v in zip(names, spec.cog)})
    values.update({f"gyration_{n}": float(v) for n, v in zip(("roll", "pitch", "yaw"), spec.gyration)})
    values.update({f"aframe_{n}": float(v) for n, v in zip(names, spec.aframe)})
    values["roll_linear"] = roll_damping(spec, db, values["mass"])
    return values


def write_resources(spec: HullSpec, folder: Path, cache_dir: Path) -> list[Path]:
    """Write the database, the parameter defaults, the Morison members and the mesh
    convergence report (printed) into ``folder``; returns their paths."""
    from .mesh_convergence import table
    db = database(spec, cache_dir)
    report = convergence(spec, db, cache_dir)
    folder = Path(folder)
    db.save(folder / DATABASE_FILE)
    (folder / DEFAULTS_FILE).write_text(json.dumps({"hull": asdict(spec), "parameters": parameter_defaults(spec, db),
                                                    "members": [asdict(m) for m in spec.drag_members()]},
                                                   indent=1, default=str))
    (folder / CONVERGENCE_JSON).write_text(json.dumps(report, indent=1))
    (folder / CONVERGENCE_TEXT).write_text(table(report))
    print(table(report), end="")
    return [folder / name for name in (DATABASE_FILE, DEFAULTS_FILE, CONVERGENCE_JSON, CONVERGENCE_TEXT)]


DEFAULT_SHIP = HullSpec(
    kind="wigley", shape=dict(length=69.0, beam=14.5, draft=4.9, freeboard=3.0, panel_size=2.0, draft_divisions=12,
              x_grading=0.6, z_grading=0.6),
    cog=(0.0, 0.0, 0.6), gyration=(5.1, 17.25, 17.25), aframe=(-34.5, 0.0, 6.0), roll_damping_ratio=0.05)
"""The ROPOS support ship: Wigley L = 69 m, B = 14.5 m, T = 4.9 m (≈ 2 230 t), G 0.6 m
above the waterline (GM_T ≈ 1 m), radii 0.35 B, 0.25 L, 0.25 L, sheave on the centreline
at the stern, 6 m above the waterline. Panels of 2 m: the panel rule's 1.972 m (λ/5 at
ω = 2.5 rad/s) makes the very same mesh (tested). Graded (:func:`models.vessel.hulls.wigley`,
0.6 in x and z): stations packed towards bow and stern, rows over the draft towards the
keel and the waterline, with no panel beyond the 2 m (24 stations per half length, 1.93 m
amidships, 0.62 m at the stem; 12 rows): 1152 wetted BEM panels. Its mesh report
(:mod:`models.vessel.mesh_convergence`, from the same law at 1.414 m, 17 rows, 2244 panels
and 2.828 m, 8 rows, 544): the roll RAO on its resonance's flanks (0.5 and 0.8 rad/s, beam
seas) within 1.9 %, the pitch RAO's 0.25 %; surge, sway, heave and pitch coefficients
within 2 % (largest B33 1.99 %, A22 1.97 %), roll and yaw above the 2 % target (|X4| 3.9 %
in beam seas at 2.5 rad/s, A66 3.6 %, B66 3.3 %, B44 2.9 %), so it says "NOT within".
Against the same law with 4× the panels (1 m, 24 rows: 4512) every dof differed by less
than 2 % (largest 1.70 %, A66): half the error, at first order. The uniform 2 m mesh (18
stations, 10 rows, 720 panels) differed more (sway 1.8 %, roll 3.0 % A44, yaw 3.9 % B66);
graded 22 × 12 (0.4): 2.17 % (A66), 26 × 10 (0.85): 1.93 % (|X4|), 28 × 10 (1.0): 1.89 %
(|X4|). Cost with the BEM's mirror symmetries (:mod:`models.vessel.hydrodb_build`), one
thread, measured in one run (docs/vessel.md): database 12–15 s CPU, report 16 s (the
4×-panel one: 30 s). Solved to 2.5 rad/s, the diffraction tail to 5 rad/s
(JONSWAP down to Tp = 3.8 s).
Linear roll damping 5 % of critical (viscous and bilge-keel damping of a ship of this
size, which potential flow leaves out: Ikeda-type estimates give 3–10 %). Without it the
roll of this low-GM hull is only radiation-damped, and the non-linear Froude-Krylov
model shows parametric roll in head seas (JONSWAP Hs 3 m, Tp 9 s: seeded by a slightly
asymmetric triangulation, since made symmetric, roll grew to 0.4 rad within 15 min).
With it, measured in the same sea: a 3 mrad seed decays to 0.3 mrad rms and then grows
only slowly with the wave groups (0.6 mrad rms after 15 min, the same with 10 and 50 ms
internal steps: the model's parametric excitation, not the integrator); from rest the
roll stays below 4 mrad over 1 h."""
