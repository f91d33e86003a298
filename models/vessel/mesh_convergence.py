"""Mesh convergence report of a hull's database: the estimated discretisation error of the
database's own mesh (build time: capytaine, through :mod:`models.vessel.hydrodb_build`).

Method. The hull is solved again on two meshes of the same surface with other panel sizes
(the caller's, :meth:`models.vessel.hull_build.HullSpec.comparison_meshes`: the panel size
× 1/√2 and × √2 for the hulls the BEM solves with both mirror symmetries, × √2 and × 2 for
the semi-submersible; for a mesh file, which cannot be coarsened, every panel split in 4,
:meth:`~models.vessel.mesh.Mesh.subdivided`, which checks the BEM discretisation of those
facets, not how closely they follow the real hull). Each mesh's size is
h = √(wetted area / wetted panels) (m): the makers' integer counts keep the meshes from
exact ratios (the cylinder's are 1.43 and 1.34, not √2), and a maker's minimum counts can
make two sizes the same mesh (then it is solved once). Every value f (a coefficient, an
RAO) is fitted by least squares with the first-order law f = f₀ + c·h through the meshes,
and the database mesh's error is |f_db − f₀|: a Richardson extrapolation at the
constant-panel BEM's nominal order, averaged over the three meshes. The order observed
in the three (p from ε₃₂/ε₂₁ = r₂₁ᵖ (r₃₂ᵖ − 1)/(r₂₁ᵖ − 1), r = ratios of h, ε the
differences, as in Celik et al., "Procedure for estimation and reporting of uncertainty
due to discretization in CFD applications", J. Fluids Eng. 130, 2008) is reported beside
it, and a value that does not converge monotonically or at an order within
:data:`ORDER_RANGE` is flagged. Why the fixed first order and not the observed one: on the
cylinder R 5 m, T 10 m the integer counts scatter each solution by a few 0.01 % about the
first-order law, which the observed order of three meshes, from differences of 0.2–1 %,
does not survive: meshes ×1, ×√2, ×2 gave 0.04–0.5 for A44 and 0.5–0.7 for the heave RAO,
×1/√2, ×1, ×√2 gave 1.1–1.5, while six meshes from 1 m to 0.4165 m follow the first-order
law to 0.03–0.05 %; the first-order fit
through the three meshes gave the heave and pitch RAO's errors within 9 % (of the error)
of an independent extrapolation from two other meshes (tests/test_vessel_mesh_convergence.py),
where an extrapolation with the observed order missed by a factor 2. Where a hull
converges faster than first order (the graded Wigley: observed 1.5–2.5), the estimate is
conservative (up to 2× at p = 2).

What is checked: A_ii, B_ii and |X_i| (X = X_FK + X_D, the FK by the model's own
quadrature) of each dof i at :data:`POINTS` of the database's frequencies (the one nearest
a quarter and a half of its last, and the last) in head and beam seas (those of the
database's directions that exist, else its first), each as

    error = max over those ω (and β) of |f_db − f₀| / max |f_db|

which stays finite where a coefficient crosses zero (a coefficient smaller than
:data:`NEGLIGIBLE` of the largest of its kind, forces on the translations, moments on the
rotations, is left out: sway, roll and yaw in head seas, the cylinder's yaw); and the
linear RAO (:func:`models.vessel.rao.frequency_domain_rao`, the FMU's parameter defaults:
each mesh floating with its own mass ρV when the hull has no given mass, the same G,
radii and viscous damping) of heave and pitch in head seas and roll in beam seas, at the
database's frequencies on the flanks of its peak, as |RAO_db − RAO₀| / |RAO₀|. The peak is
looked for among :data:`DENSE` points per database interval (the FMU's own interpolated
coefficients: a grid of 0.1 rad/s falls on either side of a sharp resonance); on each side
the flank is the database frequency, of those where |RAO| is at most half the peak, whose
|RAO| is nearest half the peak (a dof whose |RAO| does not fall to half on both sides, or
peaks at an end of the range, has no resonance and no row). On the flank of a lightly
damped resonance the RAO's error is a multiple of the coefficients' (the natural
frequency moves with A_ii and the displacement, and the response is steep), which is why
it is checked itself. :data:`TARGET`: every error within 2 %. A comparison mesh of more than
:data:`MAX_PANELS` wetted panels (a dense BEM matrix of 6000² complex numbers takes
0.6 GB and its solution minutes per frequency) is not solved: the report then says it
was not checked (a mesh file's subdivision can be that large; a parametric hull's
comparison meshes have at most 2× the database's panels), as it does when the other panel
sizes make only the database's mesh again.
"""
from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from .hydrodb import HydroDatabase
from .mesh import Mesh
from .rao import frequency_domain_rao
from .vessel_model import LinearHydrodynamics
from .vessel_params import VesselParameters

TARGET = 0.02
POINTS = (0.25, 0.5, 1.0)
"""Where the report looks at the coefficients, as fractions of the database's last frequency."""
NEGLIGIBLE = 1e-3
MAX_PANELS = 6000
ORDER_RANGE = (0.5, 2.0)
"""A value whose observed order p lies outside this range is flagged (module doc)."""
NOMINAL_ORDER = 1.0
"""Order of the constant-panel BEM in the panel size: the fit's (module doc)."""
DENSE = 10
"""Points per database frequency interval where an RAO's peak is looked for."""
RESONANCE_DOFS = (("heave", 2, np.pi), ("roll", 3, np.pi / 2), ("pitch", 4, np.pi))
"""The RAOs checked on the flanks of their peak: name, dof index, wave direction β (rad)."""


def mesh_size(mesh: Mesh) -> float:
    """The mesh's panel size h = √(wetted area / wetted panels) (m)."""
    wetted = mesh.wetted
    return float(np.sqrt(mesh.areas[wetted].sum() / len(wetted)))


def report_points(db: HydroDatabase) -> tuple[np.ndarray, np.ndarray]:
    """Indices into ``db.omega`` and ``db.direction`` the coefficients are compared at
    (module doc)."""
    w = db.omega
    freq = np.unique([int(np.argmin(np.abs(w - f * w[-1]))) for f in POINTS])
    dirs = [_direction_index(db, b) for b in (np.pi, np.pi / 2)]
    return freq, np.array([d for d in dirs if d is not None] or [0])


def _direction_index(db: HydroDatabase, beta: float) -> int | None:
    hits = np.flatnonzero(np.isclose(np.mod(db.direction, 2 * np.pi), beta))
    return int(hits[0]) if len(hits) else None


def flanks(omega: np.ndarray, rao: np.ndarray, dense: np.ndarray, dense_rao: np.ndarray) -> list[int]:
    """Indices into ``omega`` of the flanks of the peak of an RAO (module doc), low side
    first; [] if there is no resonance. ``rao`` at ``omega``, ``dense_rao`` at the finer
    frequencies ``dense`` (where the peak is looked for: a database's grid can fall on
    either side of a sharp one)."""
    size, dense_size = np.abs(rao), np.abs(dense_rao)
    k = int(np.argmax(dense_size))
    half = 0.5 * dense_size[k]
    sides = []
    for side in (np.flatnonzero(omega < dense[k]), np.flatnonzero(omega > dense[k])):
        below = side[size[side] <= half]
        if not len(below):
            return []
        sides.append(int(below[np.argmin(np.abs(size[below] - half))]))
    return sides


def resonance_points(db: HydroDatabase, params: VesselParameters) -> list[tuple[str, int, int, list[int]]]:
    """(name, dof, direction index, frequency indices) of each RAO checked on its flanks."""
    linear = LinearHydrodynamics(db, params)
    dense = np.linspace(db.omega[0], db.omega[-1], DENSE * (len(db.omega) - 1) + 1)
    out = []
    for name, dof, direction in RESONANCE_DOFS:
        j = _direction_index(db, direction)
        if j is None:
            continue
        beta = float(db.direction[j])
        sides = flanks(db.omega, frequency_domain_rao(linear, db.omega, beta)[:, dof], dense,
                       frequency_domain_rao(linear, dense, beta)[:, dof])
        if sides:
            out.append((name, dof, j, sides))
    return out


def observed_order(h: np.ndarray, f: np.ndarray) -> tuple[float | None, bool]:
    """The order p observed in the values ``f`` on three meshes of sizes ``h`` (increasing;
    module doc), and whether they converge monotonically (p None if not)."""
    e21, e32 = f[1] - f[0], f[2] - f[1]
    if e21 == 0.0 or e32 / e21 <= 0.0:
        return None, False
    r21, r32 = h[1] / h[0], h[2] / h[1]
    ratio = math.log(abs(e32 / e21))
    p = NOMINAL_ORDER
    for _ in range(100):
        p = min(abs(ratio + math.log((r21 ** p - 1.0) / (r32 ** p - 1.0))) / math.log(r21), 10.0)
    return p, True


def estimate(h: np.ndarray, values: np.ndarray, own: int, floor: float = 0.0) -> dict:
    """The error estimate at each point of ``values`` (meshes, points) on meshes of sizes
    ``h`` (increasing), the database's mesh being ``own`` (module doc): the converged values
    f₀ of the first-order fit, the observed orders p (None with two meshes or when not
    monotone), whether p lies in :data:`ORDER_RANGE` and the values converge monotonically
    (``regular``), and the absolute error |f_db − f₀|. A point whose values are all within
    ``floor`` (a zero of the coefficient: its values are round-off) is regular, without an
    order."""
    fit = np.linalg.lstsq(np.column_stack([np.ones_like(h), h ** NOMINAL_ORDER]), values, rcond=None)[0]
    out = dict(converged=fit[0].tolist(), order=[], regular=[], error=np.abs(values[own] - fit[0]).tolist())
    for f in values.T:
        p, monotone = observed_order(h, f) if len(h) == 3 and np.abs(f).max() > floor else (None, True)
        out["order"].append(p)
        out["regular"].append(bool(monotone and (p is None or ORDER_RANGE[0] <= p <= ORDER_RANGE[1])))
    return out


def _coefficient_rows(name: str, h, values: np.ndarray, own: int) -> list[dict]:
    """Rows of one coefficient kind: ``values`` (meshes, points, 6), dofs as columns."""
    scale = np.abs(values[own]).max(axis=0)
    rows = []
    for group in (range(3), range(3, 6)):
        top = max(scale[i] for i in group)
        for i in group:
            if scale[i] > NEGLIGIBLE * top:
                est = estimate(h, values[:, :, i], own, NEGLIGIBLE * scale[i])
                rows.append(dict(quantity=f"{name}{i + 1}{i + 1}" if name != "|X|" else f"|X{i + 1}|",
                                 values=values[:, :, i].tolist(), **est,
                                 relative_error=float(max(est["error"]) / scale[i])))
    return rows


def _rao_rows(name: str, h, values: np.ndarray, own: int, omegas) -> dict:
    """The row of one RAO: ``values`` (meshes, points) of |RAO| at ``omegas`` (rad/s)."""
    est = estimate(h, values, own)
    reference = np.abs(est["converged"])
    return dict(quantity=f"|RAO {name}|", omega=list(map(float, omegas)), values=values.tolist(), **est,
                relative_error=float(np.max(np.array(est["error"]) / reference)))


def convergence_report(db: HydroDatabase, params: VesselParameters, meshes: list[tuple[Mesh, str]],
                       own_mass: bool = True) -> dict:
    """The report (module doc) of database ``db`` with the FMU's parameter defaults
    ``params`` (for the RAOs), from the comparison ``meshes`` (each with how it was made);
    ``own_mass``: each mesh floats with its own mass ρV (the hull has no given mass). A
    JSON-ready dict: the meshes, the rows, the largest relative error and the verdict."""
    from .hydrodb_build import build_database   # capytaine: only when a report is computed
    fi, di = report_points(db)
    resonances = resonance_points(db, params)
    solve_at = np.unique(np.concatenate([fi, *[r[3] for r in resonances]])).astype(int)
    omegas, directions = db.omega[solve_at], db.direction[di]
    own_mesh = db.hull()
    described = [dict(panels=int(db.bem_panels), wetted=len(own_mesh.wetted), h=mesh_size(own_mesh),
                      how="the database's")]
    kept = []
    for mesh, how in meshes:      # a maker's minimum counts can make two sizes the same mesh
        if all(len(mesh.wetted) != d["wetted"] or not np.isclose(mesh_size(mesh), d["h"]) for d in described):
            described.append(dict(wetted=len(mesh.wetted), h=mesh_size(mesh), how=how))
            kept.append((mesh, how))
    meshes = kept
    common = dict(target=TARGET, omega=db.omega[fi].tolist(), direction=directions.tolist(),
                  resonances=[dict(dof=name, direction=float(db.direction[j]), omega=db.omega[k].tolist())
                              for name, _, j, k in resonances])
    if len(described) < 2 or any(d["wetted"] > MAX_PANELS for d in described[1:]):
        return dict(converged=None, meshes=described, rows=[], **common)
    start = time.perf_counter()
    solved = [db]
    for (mesh, _), d in zip(meshes, described[1:]):
        solved.append(build_database(mesh, db.cog, omegas, directions, rho=db.rho, g=db.g))
        d["panels"] = int(solved[-1].bem_panels)
    order = np.argsort([d["h"] for d in described])
    h = np.array([described[i]["h"] for i in order])
    own = int(np.flatnonzero(order == 0)[0])
    at_points = [np.searchsorted(omegas, db.omega[fi]) if s is not db else fi for s in solved]

    def stack(get):
        return np.array([get(solved[i], at_points[i]) for i in order])

    def excitation(s, k):
        at = np.ix_(k, di if s is db else np.arange(len(di)))
        return np.abs(s.froude_krylov_force[at] + s.diffraction_force[at]).reshape(-1, 6)

    diag = np.arange(6)
    rows = (_coefficient_rows("A", h, stack(lambda s, k: s.added_mass[k][:, diag, diag]), own)
            + _coefficient_rows("B", h, stack(lambda s, k: s.radiation_damping[k][:, diag, diag]), own)
            + _coefficient_rows("|X|", h, stack(excitation), own))
    for name, dof, j, k in resonances:
        w = db.omega[k]
        values = []
        for i in order:
            s = solved[i]
            mine = replace(params, mass=s.rho * s.volume) if own_mass else params
            values.append(np.abs(frequency_domain_rao(LinearHydrodynamics(s, mine), w, float(db.direction[j]))[:, dof]))
        rows.append(_rao_rows(name, h, np.array(values), own, w))
    worst = max(rows, key=lambda r: r["relative_error"])
    return dict(converged=worst["relative_error"] <= TARGET, worst=worst["quantity"],
                worst_error=worst["relative_error"], meshes=[described[i] for i in order], own=own,
                irregular=int(sum(not m for r in rows for m in r["regular"])),
                values_checked=int(sum(len(r["regular"]) for r in rows)),
                seconds=time.perf_counter() - start, rows=rows, **common)


def _meshes_text(report: dict) -> str:
    return ", ".join(f"{m['wetted']} ({m['how']}, h = {m['h']:.3g} m)" for m in report["meshes"])


def summary(report: dict) -> str:
    """One line: the largest estimated error of the database's mesh, the meshes and the verdict."""
    if report["converged"] is None:
        why = (f"a comparison mesh has more than the {MAX_PANELS} wetted panels solved here"
               if len(report["meshes"]) > 1 else "the other panel sizes make the database's mesh again")
        return f"mesh convergence: not checked: {why}: {_meshes_text(report)}"
    verdict = "within" if report["converged"] else "NOT within"
    raos = [r for r in report["rows"] if r["quantity"].startswith("|RAO")]
    rao = max(raos, key=lambda r: r["relative_error"]) if raos else None
    flagged = (f"; {report['irregular']} of {report['values_checked']} values not converging monotonically at "
               f"an order within {ORDER_RANGE[0]:g}-{ORDER_RANGE[1]:g}" if report["irregular"] else "")
    return (f"mesh convergence: estimated error of the database's mesh ({report['meshes'][report['own']]['wetted']}"
            f" wetted panels) from {len(report['meshes'])} meshes: largest {100 * report['worst_error']:.2g} % "
            f"({report['worst']})"
            + (f", RAO on its resonances' flanks {100 * rao['relative_error']:.2g} % ({rao['quantity']})" if rao
               else ", no RAO resonance in the range")
            + f"{flagged}, {verdict} the {100 * report['target']:g} % target")


def table(report: dict) -> str:
    """The report as text: the summary line, the meshes and one line per quantity."""
    if report["converged"] is None:
        return summary(report) + "\n"
    lines = [summary(report), f"meshes (wetted panels): {_meshes_text(report)}",
             "error = |f_db - f0| / max |f_db| (coefficients) or / |f0| (RAO), f0 of the first-order fit through "
             f"the meshes; p the observed order (!: outside {ORDER_RANGE[0]:g}-{ORDER_RANGE[1]:g}, osc: not "
             f"monotone); coefficients at ω = {', '.join(f'{w:.3g}' for w in report['omega'])} rad/s, wave "
             f"directions {', '.join(f'{b:.3g}' for b in report['direction'])} rad", "",
             f"{'quantity':<16}{'error':>8}   p per point; values per mesh, finest first (SI units, per unit "
             "wave amplitude for X and the RAO)"]
    for row in report["rows"]:
        orders = " ".join(("-" if ok else "osc") if p is None else f"{p:.2g}" + ("" if ok else "!")
                          for p, ok in zip(row["order"], row["regular"]))
        at = f" at ω = {', '.join(f'{w:.3g}' for w in row['omega'])}" if "omega" in row else ""
        values = "  ".join("/".join(f"{v:.4g}" for v in point) for point in np.array(row["values"]).T)
        lines.append(f"{row['quantity']:<16}{100 * row['relative_error']:>7.2f}%   p {orders}{at}; {values}")
    return "\n".join(lines) + "\n"
