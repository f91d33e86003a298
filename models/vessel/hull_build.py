"""Build time: a hull description → its mesh, its hydrodynamic database (cached) and
the hull-specific parameter defaults that Vessel.fmu bundles as resources.

A :class:`HullSpec` names a parametric hull (``wigley``, ``cylinder``, ``box``,
``semisub``, with the keyword arguments of :mod:`models.vessel.hulls` /
:mod:`models.vessel.semisub`) or a mesh file (``mesh``: any format of
:mod:`models.vessel.mesh_io`), its mass properties (G, radii of gyration; mass
None = ρV, floating at the design waterline), the A-frame sheave, and the capytaine
frequencies and wave directions. The database is solved by capytaine
(:mod:`models.vessel.hydrodb_build`, imported only on a cache miss) and cached as
``<cache>/vessel_db_<sha256>.npz`` keyed by everything that determines it (the hull
settings, the mesh file's bytes, G, frequencies, directions, and the source of the
modules that make the mesh and the database), so rebuilds of an FMU skip the BEM and a
change of the BEM code does not reuse a stale database. Body frame, SI units.
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from . import hulls, semisub
from .hydrodb import FORMAT_VERSION, HydroDatabase
from .mesh import Mesh
from .mesh_io import load_mesh
from .vessel_params import DATABASE_FILE, DEFAULTS_FILE
_MAKERS = {"wigley": hulls.wigley, "cylinder": hulls.cylinder, "box": hulls.box, "semisub": semisub.semisub}
_SOURCES = ("hydrodb_build.py", "hydrodb.py", "froude_krylov.py", "wetted.py", "hydrostatics.py", "mesh.py",
            "mesh_io.py", "hulls.py", "semisub.py", "patches.py", "kinematics.py")


@dataclass(frozen=True)
class HullSpec:
    """What a Vessel FMU's hull is made of (module doc).

    kind: "wigley", "cylinder", "box", "semisub" or "mesh"; shape: keyword arguments
    of the parametric hull, or {"path": FILE} for "mesh"; cog, gyration (roll, pitch,
    yaw radii), aframe: m, body frame; omega: (first, last, count) rad/s;
    directions: count of wave directions β evenly spread over [0, 2π) from π."""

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

    def __post_init__(self):
        if self.kind not in (*_MAKERS, "mesh"):
            raise ValueError(f"hull kind must be one of {', '.join([*_MAKERS, 'mesh'])}, got {self.kind!r}")
        if self.kind == "mesh" and "path" not in self.shape:
            raise ValueError("a 'mesh' hull needs shape={'path': FILE}")
        for name in ("cog", "gyration", "aframe"):
            if len(getattr(self, name)) != 3:
                raise ValueError(f"{name} must have 3 components, got {getattr(self, name)!r}")

    def mesh(self) -> Mesh:
        """The closed hull mesh (body frame)."""
        if self.kind == "mesh":
            return load_mesh(self.shape["path"])
        return _MAKERS[self.kind](**self.shape)

    def frequencies(self) -> np.ndarray:
        lo, hi, n = self.omega
        return np.linspace(lo, hi, int(n))

    def wave_directions(self) -> np.ndarray:
        return np.mod(np.pi + 2 * np.pi * np.arange(self.directions) / self.directions, 2 * np.pi)

    def cache_key(self) -> str:
        """sha256 of everything the database depends on (settings, mesh file, code)."""
        settings = dict(kind=self.kind, shape={k: v for k, v in self.shape.items() if k != "path"},
                        cog=list(map(float, self.cog)), omega=list(map(float, self.omega)),
                        directions=self.directions, rho=self.rho, g=self.g, format=FORMAT_VERSION)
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
    db = build_database(spec.mesh(), spec.cog, spec.frequencies(), spec.wave_directions(), rho=spec.rho, g=spec.g)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    db.save(tmp)
    tmp.replace(path)
    return db


def parameter_defaults(spec: HullSpec, db: HydroDatabase) -> dict:
    """VesselParameters field values specific to the hull (mass, G, radii, A-frame)."""
    names = ("x", "y", "z")
    values = {"mass": float(spec.mass) if spec.mass is not None else float(db.rho * db.volume)}
    values.update({f"cog_{n}": float(v) for n, v in zip(names, spec.cog)})
    values.update({f"gyration_{n}": float(v) for n, v in zip(("roll", "pitch", "yaw"), spec.gyration)})
    values.update({f"aframe_{n}": float(v) for n, v in zip(names, spec.aframe)})
    return values


def write_resources(spec: HullSpec, folder: Path, cache_dir: Path) -> list[Path]:
    """Write the database and the parameter defaults into ``folder``; returns their paths."""
    db = database(spec, cache_dir)
    folder = Path(folder)
    db.save(folder / DATABASE_FILE)
    (folder / DEFAULTS_FILE).write_text(json.dumps({"hull": asdict(spec), "parameters": parameter_defaults(spec, db)},
                                                   indent=1, default=str))
    return [folder / DATABASE_FILE, folder / DEFAULTS_FILE]


DEFAULT_SHIP = HullSpec(
    kind="wigley", shape=dict(length=69.0, beam=14.5, draft=4.9, freeboard=3.0, panel_size=2.0, draft_divisions=10),
    cog=(0.0, 0.0, 0.6), gyration=(5.1, 17.25, 17.25), aframe=(-34.5, 0.0, 6.0))
"""The ROPOS support ship: Wigley L = 69 m, B = 14.5 m, T = 4.9 m (≈ 2 230 t), G 0.6 m
above the waterline (GM_T ≈ 1 m), radii 0.35 B, 0.25 L, 0.25 L, sheave on the centreline
at the stern, 6 m above the waterline. Panels of 2 m: λ/8 resolved to ω = 2.5 rad/s."""
