"""Mesh convergence of the RAO itself, not only of the coefficients: the heave RAO of the
cylinder R = 5 m, draft 10 m (the defaults of ``tethersim vessel-fmu --hull cylinder
--radius 5 --draft 10``: mass ρV, G at half draft) in head seas at 16, 12, 9, 6 and 5 s,
from capytaine solutions at exactly those frequencies (no interpolation) on meshes of
0.833 m (the panel rule's R/6 before it became R/10), 0.6 m, 0.5 m (the rule's R/10: the
FMU's mesh) and 0.4165 m panels, each with its own mass ρV, with the FMU's own RAO (its
database's 0.1 rad/s grid interpolated; ``fitted``: its radiation state-space fit), and
the Richardson extrapolation of 0.833 m and 0.4165 m to zero panel size for a first-order
method (R₀ = 2R(h/2) − R(h)): the constant-panel BEM converges at first order in the panel
size (docs/vessel.md, "RAO accuracy"); the extrapolation does not use the FMU's mesh.
Every row gives its difference from the extrapolation. CPU ~1 min.

    OMP_NUM_THREADS=1 nice .venv/bin/python benchmarks/vessel_rao_convergence.py
"""
from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from benchmarks.vessel_rao_table import cylinder_spec  # noqa: E402
from models.vessel import hulls  # noqa: E402
from models.vessel.hull_build import database, parameter_defaults  # noqa: E402
from models.vessel.hydrodb_build import build_database  # noqa: E402
from models.vessel.rao import frequency_domain_rao  # noqa: E402
from models.vessel.vessel_model import LinearHydrodynamics  # noqa: E402
from models.vessel.vessel_params import VesselParameters  # noqa: E402

CACHE = ROOT / "build" / "cache"
PERIODS = np.array([16.0, 12.0, 9.0, 6.0, 5.0])
PANELS = (0.833, 0.6, 0.5, 0.4165)


def main() -> None:
    spec = cylinder_spec()
    db = database(spec, CACHE)
    params = VesselParameters(**parameter_defaults(spec, db))
    w = 2 * np.pi / PERIODS                      # increasing
    fmu = LinearHydrodynamics(db, params)
    rows = {"FMU (grid interpolated)": np.abs(frequency_domain_rao(fmu, w, np.pi)[:, 2]),
            "FMU fitted radiation": np.abs(frequency_domain_rao(fmu, w, np.pi, fitted=True)[:, 2])}
    exact = {}
    for size in PANELS:
        mesh = hulls.cylinder(5.0, 10.0, panel_size=size)
        solved = build_database(mesh, spec.cog, w, [np.pi], rho=db.rho, g=db.g)
        linear = LinearHydrodynamics(solved, replace(params, mass=solved.rho * solved.volume))
        exact[size] = np.array([abs(frequency_domain_rao(linear, wi, np.pi)[0, 2]) for wi in w])
        rows[f"exact ω, {size:g} m ({solved.bem_panels} panels)"] = exact[size]
    converged = 2 * exact[0.4165] - exact[0.833]                 # h = 0.833 m and h/2
    rows["extrapolated to 0 m"] = converged
    print(f"|heave RAO| (m/m) and its difference from the extrapolation; the FMU: {db.bem_panels} BEM panels "
          f"of {spec.panel_size():g} m")
    print(f"{'':38s}" + "".join(f"{f'T = {t:g} s':>20s}" for t in PERIODS))
    for name, values in rows.items():
        print(f"{name:38s}" + "".join(f"{v:10.4f} {v / c - 1:+7.2%} " for v, c in zip(values, converged)))


if __name__ == "__main__":
    main()
