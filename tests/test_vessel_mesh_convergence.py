"""The panel rule of the parametric hulls, the mesh convergence
report every Vessel FMU build bundles, and the diffraction tail that lets the default ship
run JONSWAP seas down to Tp = 4 s (and the main job's Tp = 6.67 s).

Run time with a warm build/cache: ~20 s (the four 400 s linear ship runs, the coarse
cylinder's BEM). Cold, CPU time on one thread: the cylinder FMU's database and report
(shared with test_vessel_fmu.py's cylinder), the two head-sea ship databases and the
default Vessel.fmu's database (9 s) and report (18 s, shared with every test of
Vessel.fmu), solved with the meshes' mirror symmetries.
"""
from __future__ import annotations

import argparse
import json
import math
import zipfile
from dataclasses import replace

import numpy as np
import pytest

from conftest import ROOT
from models.errors import ParameterError
from models.vessel import hulls, panel_rule
from models.vessel.hull_build import CONVERGENCE_JSON, CONVERGENCE_TEXT, DEFAULT_SHIP, database, parameter_defaults
from models.vessel.hydrodb import HydroDatabase
from models.vessel.hydrostatics import hydrostatics
from models.vessel.vessel_model import VesselModel
from models.vessel.vessel_params import VesselParameters

CACHE = ROOT / "build" / "cache"
G = 9.81


# ---------------------------------------------------------------------------- panel rule
def test_panel_rule_is_the_smaller_of_the_wave_and_the_shape_limits():
    """min(λ_min/5, a/n) with λ_min = 2πg/ω_max², n = 10 for the cylinder and the box, 6 for
    the Wigley, rounded down to mm (models/vessel/panel_rule.py)."""
    lam = 2 * math.pi * G / 2.5 ** 2                                         # 9.865 m
    assert panel_rule.shortest_wavelength(2.5) == pytest.approx(lam, rel=1e-12)
    assert panel_rule.panel_size("cylinder", dict(radius=5.0), 2.5) == 0.5            # R/10 < λ/5
    assert panel_rule.panel_size("box", dict(length=12.0, beam=5.0), 2.5) == 0.5       # B/10
    assert panel_rule.panel_size("wigley", dict(length=69.0), 2.5) == math.floor(lam / 5 * 1000) / 1000
    assert panel_rule.panel_size("wigley", dict(length=40.0), 2.5) == 1.666            # L/4/6 < λ/5
    assert panel_rule.panel_size("cylinder", dict(radius=50.0), 2.0) == math.floor(2 * math.pi * G / 4 / 5 * 1e3) / 1e3
    with pytest.raises(ValueError, match="omega_max"):
        panel_rule.panel_size("cylinder", dict(radius=5.0), 0.0)
    with pytest.raises(ValueError, match="no panel rule for hull kind 'semisub'"):
        panel_rule.feature_size("semisub", {})


def test_the_default_ship_is_meshed_by_the_rule():
    """DEFAULT_SHIP's 2 m panels make the same mesh as the rule's 1.972 m."""
    ruled = replace(DEFAULT_SHIP, shape={k: v for k, v in DEFAULT_SHIP.shape.items() if k != "panel_size"})
    assert ruled.panel_size() == 1.972
    a, b = ruled.mesh(), DEFAULT_SHIP.mesh()
    np.testing.assert_array_equal(a.faces, b.faces)
    np.testing.assert_array_equal(a.vertices, b.vertices)
    (fine, how_fine), (coarse, how_coarse) = DEFAULT_SHIP.comparison_meshes()
    assert (how_fine, how_coarse) == ("panel size 1.414 m, 17 rows", "panel size 2.828 m, 8 rows")
    assert (len(fine.wetted), len(a.wetted), len(coarse.wetted)) == (2244, 1152, 544)


def test_vessel_fmu_options_use_the_rule_unless_a_panel_size_is_given():
    from harness.vessel_fmu import add_arguments, hull_spec
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    cylinder = ["--hull", "cylinder", "--radius", "5", "--draft", "10", "--output", "x.fmu"]
    assert hull_spec(parser.parse_args(cylinder)).panel_size() == 0.5
    assert hull_spec(parser.parse_args([*cylinder, "--panel-size", "2"])).panel_size() == 2.0
    assert hull_spec(parser.parse_args(["--output", "x.fmu"])).panel_size() == 1.972
    assert hull_spec(parser.parse_args(cylinder)).tail_omega == 5.0
    assert hull_spec(parser.parse_args(["--hull", "semisub", "--output", "x.fmu"])).panel_size() == 2.5


def test_subdivided_mesh_has_four_times_the_panels_on_the_same_surface():
    """A user mesh's refinement: each panel split in 4 (quads and triangles), still closed;
    on a hull of planar panels the volume and area are unchanged."""
    for mesh in (hulls.box(10.0, 4.0, 2.0, freeboard=1.0, panel_size=1.0),
                 hulls.cylinder(5.0, 10.0, freeboard=2.0, panel_size=2.0)):
        fine = mesh.subdivided()
        fine.check_closed()
        assert len(fine.faces) == 4 * len(mesh.faces)
        assert fine.is_triangle.sum() == 4 * mesh.is_triangle.sum()
        assert fine.enclosed_volume == pytest.approx(mesh.enclosed_volume, rel=1e-12)
        assert fine.areas.sum() == pytest.approx(mesh.areas.sum(), rel=1e-12)


# ---------------------------------------------------------------------------- convergence report
def test_the_first_order_fit_and_the_observed_order():
    """estimate() on meshes of unequal ratios (h = 0.311, 0.445, 0.597 m, as the cylinder's):
    f₀ + c·h gives f₀ and its error exactly and the order 1; f₀ + c·h^1.8 the order 1.8 and a
    first-order error estimate above the true one (the fit is conservative where the
    convergence is faster); an oscillating sequence no order
    and the flag; a zero of the coefficient (round-off values) no order and no flag. With two
    meshes the fit is the line through them (Richardson's at first order), without an order."""
    from models.vessel.mesh_convergence import estimate
    h = np.array([0.311, 0.445, 0.597])
    values = np.column_stack([2.0 + 0.3 * h, 1.0 - 0.2 * h ** 1.8, 1.0 + 0.01 * np.array([1.0, -1.0, 1.0]),
                              1e-12 * np.array([1.0, -2.0, 3.0])])
    est = estimate(h, values, own=1, floor=1e-9)
    assert est["converged"][0] == pytest.approx(2.0, rel=1e-12) and est["error"][0] == pytest.approx(0.3 * 0.445)
    assert est["order"][0] == pytest.approx(1.0, abs=1e-9) and est["order"][1] == pytest.approx(1.8, abs=1e-9)
    assert 0.2 * 0.445 ** 1.8 < est["error"][1] < 2.5 * 0.2 * 0.445 ** 1.8
    assert est["regular"] == [True, True, False, True] and est["order"][2:] == [None, None]
    two = estimate(h[:2], values[:2, :2], own=0)                    # a mesh file and its subdivision
    assert two["converged"][0] == pytest.approx(2.0, rel=1e-12) and two["order"] == [None, None]
    line = 1.0 - 0.2 * 0.311 ** 1.8 + 0.311 * 0.2 * (0.445 ** 1.8 - 0.311 ** 1.8) / (0.445 - 0.311)
    assert two["converged"][1] == pytest.approx(line, rel=1e-12)


def _cylinder_rao(panel_size: float, omega, params, spec):
    """|heave| and |pitch| RAO (head seas) of the cylinder R 5 m, T 10 m meshed with
    ``panel_size`` at exactly ``omega``, with its own mass ρV."""
    from models.vessel.hydrodb_build import build_database
    from models.vessel.rao import frequency_domain_rao
    from models.vessel.vessel_model import LinearHydrodynamics
    solved = build_database(hulls.cylinder(5.0, 10.0, panel_size=panel_size), spec.cog, omega, [np.pi])
    linear = LinearHydrodynamics(solved, replace(params, mass=solved.rho * solved.volume))
    return np.abs(frequency_domain_rao(linear, omega, np.pi)[:, [2, 4]])


def test_built_cylinder_fmu_estimates_its_rao_error_as_an_independent_extrapolation_does(tmp_path, capsys):
    """``tethersim vessel-fmu --hull cylinder --radius 5 --draft 10``: the rule's 0.5 m
    panels (1984 wetted panels), its error estimated from 0.3536 m (4048) and 0.7071 m
    (1104), bundled as JSON and text and printed by the build. Against an independent
    estimate: the heave and pitch RAO at the report's flank frequencies on two other
    meshes, 0.833 m and 0.4165 m, extrapolated to zero panel size at first order
    (R₀ = 2R(h/2) − R(h); at 6 s this agrees with a separately meshed capytaine solution
    to 0.05 %, docs/vessel.md). The flanks: heave at ω = 0.8 and 0.9 rad/s (its resonance
    7.22 s, 0.87 rad/s, 1.4 % of critical), pitch (and roll) at 0.5 and 0.6 rad/s (11.88 s,
    0.03 %). Measured, the database's error against the independent extrapolation (the
    report's estimate): heave +1.56 % (+1.66 %) and −4.64 % (−5.02 %), pitch +3.54 %
    (+3.84 %) and −1.74 % (−1.92 %): the estimate is 7–9 % above the independent one. So
    the report's largest error is the heave RAO's at 0.9 rad/s, 5.0 %, above the target
    (the report says so; R/10 meets 2 % at 5, 6, 9, 12 and 16 s, benchmarks/
    vessel_rao_convergence.py); of the coefficients A44 = A55 at 2.5 rad/s, 2.6 %."""
    from harness.cli import main
    from harness.vessel_fmu import add_arguments, hull_spec
    out = tmp_path / "Cylinder.fmu"
    cli = ["vessel-fmu", "--hull", "cylinder", "--radius", "5", "--draft", "10", "--output", str(out)]
    assert main(cli) == 0
    printed = capsys.readouterr().out
    with zipfile.ZipFile(out) as z:
        report = json.loads(z.read(f"resources/{CONVERGENCE_JSON}"))
        text = z.read(f"resources/{CONVERGENCE_TEXT}").decode()
    assert "panel size 0.5 m (panel rule)" in printed and text.splitlines()[0] in printed
    assert [m["wetted"] for m in report["meshes"]] == [4048, 1984, 1104] and report["own"] == 1
    rows = {r["quantity"]: r for r in report["rows"]}
    assert {"A66", "|X6|"}.isdisjoint(rows)                                  # axisymmetric: no yaw
    assert report["worst"] == "|RAO heave|" and 0.04 < report["worst_error"] < 0.06 and not report["converged"]
    coefficients = max((r for r in report["rows"] if not r["quantity"].startswith("|RAO")),
                       key=lambda r: r["relative_error"])
    assert coefficients["quantity"] in ("A44", "A55") and 0.02 < coefficients["relative_error"] < 0.03
    assert "NOT within the 2 % target" in text.splitlines()[0]
    assert [r["dof"] for r in report["resonances"]] == ["heave", "roll", "pitch"]

    parser = argparse.ArgumentParser()
    add_arguments(parser)
    spec = hull_spec(parser.parse_args(cli[1:]))
    params = VesselParameters(**parameter_defaults(spec, database(spec, CACHE)))
    heave, pitch = rows["|RAO heave|"], rows["|RAO pitch|"]
    omega = np.unique(heave["omega"] + pitch["omega"])
    coarse, fine = _cylinder_rao(0.833, omega, params, spec), _cylinder_rao(0.4165, omega, params, spec)
    independent = 2 * fine - coarse
    for row, dof in ((heave, 0), (pitch, 1)):
        at = np.searchsorted(omega, row["omega"])
        mine = np.array(row["values"][report["own"]])
        actual = mine / independent[at, dof] - 1
        estimated = mine / np.array(row["converged"]) - 1
        assert np.abs(actual).max() > 0.015 and np.all(np.sign(estimated) == np.sign(actual))
        np.testing.assert_allclose(estimated, actual, atol=0.15 * np.abs(actual).max())


def test_default_vessel_fmu_states_its_convergence(vessel_fmu):
    """Vessel.fmu (the default ship, 1152 graded wetted BEM panels; the same law at 1.414 m
    (2244) and 2.828 m (544)): the report estimates the roll RAO on its resonance's flanks
    (ω = 0.5, 0.8 rad/s, beam seas) within 1.9 % and the pitch RAO's (0.5, 1.2 rad/s) within
    0.25 % (the heave RAO has no resonance peak), A33 0.11 %; the yaw and roll coefficients
    above the target (|X4| 3.9 % in beam seas at 2.5 rad/s, A66 3.6 %, B66 3.3 %, B44
    2.9 %), and the report says so: the 4× mesh's "within 2 %"
    of these (largest 1.70 %, A66) was the difference from a mesh whose own error is half
    the database's at first order, not the error."""
    with zipfile.ZipFile(vessel_fmu) as z:
        report = json.loads(z.read(f"resources/{CONVERGENCE_JSON}"))
        text = z.read(f"resources/{CONVERGENCE_TEXT}").decode()
    rows = {r["quantity"]: r["relative_error"] for r in report["rows"]}
    assert [m["wetted"] for m in report["meshes"]] == [2244, 1152, 544]
    assert {q[1] if q[0] != "|" else q[2] for q in rows if not q.startswith("|RAO")} == set("123456")
    assert rows["|RAO roll|"] < 0.02 and rows["|RAO pitch|"] < 0.005 and "|RAO heave|" not in rows
    assert max(rows[q] for q in ("A33", "A55", "B55", "|X3|", "|X5|")) < 0.015
    assert report["worst"] == "|X4|" and 0.03 < report["worst_error"] < 0.05 and 0.03 < rows["A66"] < 0.045
    assert "NOT within the 2 % target" in text.splitlines()[0]


def test_graded_wigley_keeps_every_panel_within_the_panel_size():
    """The default ship's grading (0.6 in x and z) packs the stations towards the stem
    (sine law) and the rows towards the keel and the waterline (cosine law), with the
    fewest stations and rows whose largest spacing is within the 2 m panel size:
    34.5·(1 − 0.6 + 0.3π)/2 → 24 stations per half length, 12 rows (DEFAULT_SHIP's
    minimum). Ends (stem, keel, waterline) stay, the hull stays exactly mirror-symmetric,
    and the displacement is within 0.5 % of the Wigley's closed form 4/9·L·B·T (faceting;
    measured −0.20 % graded, −0.22 % for the uniform 18 × 10 mesh)."""
    graded = DEFAULT_SHIP.mesh()
    g, n = 0.6, 24
    x = np.unique(np.round(graded.vertices[:, 0], 9))
    x = x[x >= 0]
    assert len(x) == n + 1 and x[-1] == pytest.approx(34.5, abs=1e-12)
    assert x[1] == pytest.approx(34.5 * ((1 - g) / n + g * math.sin(math.pi / (2 * n))), rel=1e-9)
    assert x[-1] - x[-2] == pytest.approx(34.5 * ((1 - g) / n + g * (1 - math.cos(math.pi / (2 * n)))), rel=1e-7)
    assert 34.5 * hulls.graded_stretch(g) / (n - 1) > 2.0 >= np.diff(x).max()   # 23 stations would not do
    z = np.unique(np.round(graded.vertices[:, 2], 9))
    assert z[0] == pytest.approx(-4.9, abs=1e-12) and np.any(z == 0.0) and np.sum(z < 0) == 12
    rows = np.diff(z[z <= 0])
    end = 4.9 * ((1 - g) / 12 + g * (1 - math.cos(math.pi / 12)) / 2)
    np.testing.assert_allclose([rows.min(), rows[0], rows[-1]], end, rtol=1e-7)
    assert rows.max() == pytest.approx(4.9 * ((1 - g) / 12 + g * math.sin(math.pi / 12) / 2), rel=1e-7)   # mid-draft
    mirrored = graded.vertices * [1.0, -1.0, 1.0]
    assert np.abs(mirrored[:, None, :] - graded.vertices[None, :, :]).sum(-1).min(1).max() < 1e-9
    exact = 4 / 9 * 69.0 * 14.5 * 4.9
    uniform = hulls.wigley(**{**DEFAULT_SHIP.shape, "x_grading": 0.0, "z_grading": 0.0, "draft_divisions": 10})
    for mesh in (uniform, graded):
        assert abs(hydrostatics(mesh, np.zeros(3)).volume / exact - 1) < 0.005
    with pytest.raises(ParameterError, match="z_grading"):
        hulls.wigley(z_grading=1.5)


def test_a_comparison_mesh_too_large_to_solve_is_reported_unchecked(monkeypatch, ship):
    """Above MAX_PANELS wetted panels a comparison mesh is not solved, and the report says so."""
    from models.vessel import mesh_convergence
    monkeypatch.setattr(mesh_convergence, "MAX_PANELS", 2000)
    params = VesselParameters(**parameter_defaults(DEFAULT_SHIP, ship[0]))
    report = mesh_convergence.convergence_report(ship[0], params, DEFAULT_SHIP.comparison_meshes())
    assert report["converged"] is None and report["rows"] == []
    assert mesh_convergence.table(report).startswith(
        "mesh convergence: not checked: a comparison mesh has more than the 2000 wetted panels solved here: 1152 "
        "(the database's, h = 0.944 m), 2244 (panel size 1.414 m, 17 rows, h = 0.677 m)")


def test_the_semisub_reports_its_convergence(tmp_path):
    """A small semisub (--panel-size 4: 1011 wetted panels, solved whole; head seas, 30
    frequencies to 1.5 rad/s) gets a report from its two coarser meshes (5.66 m and 8 m:
    657 and 426 panels), with its heave and pitch RAO on their peaks' flanks (heave at
    0.2 and 0.35 rad/s, either side of its heave resonance). Measured: heave RAO 6.1 %,
    pitch 7.1 %, coefficients up to 35 % (B44 at 1.5 rad/s, where 8 m panels are λ/3.4);
    the 8 m mesh is far from the others (most values not monotone): panels this size do
    not resolve this hull, and the report says so."""
    from harness.cli import main
    out = tmp_path / "Semisub.fmu"
    assert main(["vessel-fmu", "--hull", "semisub", "--panel-size", "4", "--omega", "0.05", "1.5", "30",
                 "--directions", "1", "--output", str(out)]) == 0
    with zipfile.ZipFile(out) as z:
        report = json.loads(z.read(f"resources/{CONVERGENCE_JSON}"))
    rows = {r["quantity"]: r for r in report["rows"]}
    assert [m["wetted"] for m in report["meshes"]] == [1011, 657, 426] and report["own"] == 0
    assert [r["dof"] for r in report["resonances"]] == ["heave", "pitch"]
    assert rows["|RAO heave|"]["omega"] == pytest.approx([0.2, 0.35])
    assert 0.04 < rows["|RAO heave|"]["relative_error"] < 0.08 and 0.05 < rows["|RAO pitch|"]["relative_error"] < 0.09
    assert report["worst"] == "B44" and 0.3 < report["worst_error"] < 0.4 and not report["converged"]
    assert report["irregular"] > report["values_checked"] / 2


# ---------------------------------------------------------------------------- short seas
@pytest.fixture(scope="module")
def ship():
    """(database with the tail, database solved to 4.8 rad/s, FMU defaults): the default
    ship in head seas only (the same mesh and BEM, 1 direction to keep the test cheap)."""
    with_tail = database(replace(DEFAULT_SHIP, directions=1), CACHE)
    solved = database(replace(DEFAULT_SHIP, omega=(0.1, 4.8, 48), directions=1), CACHE)
    return with_tail, solved, VesselParameters(**parameter_defaults(DEFAULT_SHIP, with_tail))


def _record(db, params, duration: float, dt: float = 0.05) -> np.ndarray:
    """(steps, 3) heave, pitch and sheave heave after a 100 s start."""
    model = VesselModel(db, params)
    rows = []
    for _ in range(int(round(duration / dt))):
        model.step(dt, 0.0)
        rows.append((model.pose[2], model.pose[4], model.aframe[0]))
    return np.array(rows)[int(round(100.0 / dt)):]


@pytest.mark.parametrize("period, height, tolerance", [(4.0, 1.0, 0.01), (6.67, 2.0, 0.005)])
def test_short_jonswap_runs_and_matches_the_database_solved_higher(ship, period, height, tolerance):
    """JONSWAP head seas Tp 4 s (components to 4.7 rad/s) and 6.67 s (to 2.8 rad/s), linear
    hydrodynamics, one realisation: refused without the tail (the old behaviour), accepted
    with it, and the rms heave, pitch and sheave heave over 300 s within ``tolerance`` of
    the same run on the database solved to 4.8 rad/s (same mesh), the rms of the
    difference of the time series within 2 × ``tolerance``. Measured on the graded
    1152-panel mesh: rms 0.44 % (Tp 4 s) and 0.16 % (6.67 s), differences 0.73 % and 0.49 %
    of the rms (the uniform 720-panel mesh: 0.17 %, 0.09 %; 0.5 %, 0.24 %); the tail's form
    does not show in them (X_D = 0 above 2.5 rad/s moves the rms by ≤ 4e-6: this 69 m ship
    hardly answers waves shorter than 10 m), the rest is the radiation memory fitted to
    B(ω) up to 2.5 instead of 4.8 rad/s and the solution above 2.5 rad/s itself, on panels
    (up to 1.93 m) short of the rule there."""
    with_tail, solved, base = ship
    params = replace(base, wave_kind=2, wave_height=height, wave_period=period, nonlinear=False, wave_ramp=20.0)
    no_tail = HydroDatabase({**with_tail.as_dict(), "tail_omega": with_tail.omega[-1]})
    with pytest.raises(ParameterError, match="wave.period.*the waves span"):
        VesselModel(no_tail, params)
    assert VesselModel(with_tail, params).waves.omega.max() > with_tail.omega[-1]       # the tail is used
    a, b = _record(with_tail, params, 400.0), _record(solved, params, 400.0)
    rms = b.std(axis=0)
    np.testing.assert_allclose(a.std(axis=0), rms, rtol=tolerance)
    assert np.all((a - b).std(axis=0) < 2 * tolerance * rms)


def test_the_default_ship_database_reaches_tp_4_s():
    db = database(DEFAULT_SHIP, CACHE)
    assert db.omega[-1] == 2.5 and db.excitation_band == (0.1, 5.0)
    assert 3.0 * 2 * math.pi / 4.0 < db.tail_omega
