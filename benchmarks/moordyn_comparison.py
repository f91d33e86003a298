"""TetherCage against MoorDyn, the free lumped-mass line code users compare it with: the same
vertical ROPOS line and cage, each stepped from a Python loop at 10 ms for 1000 s, each run
a whole fresh process.

The problem: ROPOS's tether (Driscoll, Lueck & Nahon 2000, Table 1; TetherCage's
defaults): 1730 m in 50 segments, EA 45.5e6 N, mass 3.01 kg/m, in-water weight 25.4 N/m,
tangential drag coefficient 0.02 on a 0.03 m diameter, no internal damping; the cage at the
bottom: virtual mass 7750 kg, in-water weight 43 200 N, quadratic drag 8150 kg/m; the top
end moved with the sheave: a 1 m, 0.15 Hz heave faded in over 20 s (½(1 − cos)), with its
exact velocity.

MoorDyn (MoorDyn-C through its Python wrapper, ``moordyn`` 2.7.2, the ``bench`` optional
dependencies), input file written by :func:`moordyn_input`:

* line type: diameter d = √(4(m − w/g)/(πρ)) = 0.02286 m, the volume-equivalent diameter
  that makes MoorDyn's in-water weight (m − ρπd²/4)·g equal to 25.4 N/m (MoorDyn derives
  buoyancy from d; TetherCage takes the weight as given and uses its 0.03 m only for drag);
  tangential drag CdAx = 0.02·0.03/(π·d) = 0.00835, because MoorDyn's tangential drag acts
  on the surface πd per metre and TetherCage's ½ρ·D·C_DT on D: the same force per metre
  (MoorDyn lumps it at the nodes, TetherCage integrates it over each element, the paper's
  eq. 9); no tangential added mass (CaAx 0: the 3.01 kg/m holds any entrained water);
  BA 0 (no internal damping, as ``tether.damping_ratio`` 0); transverse Cd 1.2, Ca 1 and
  EI 0 do not act in a vertical line moved vertically.
* points: the top a Coupled point at z = 0 (position and velocity given every step); the
  cage a Free point of mass 7750 kg (the virtual mass itself: Ca 0), volume
  V = (M − W/g)/ρ = 3.265 m³ so that (M − ρV)·g = 43 200 N, and CdA = 2·8150/ρ = 15.90 m²
  (½ρ·CdA·|v|v = 8150|v|v, either direction). Water depth 3000 m (no seabed contact).
* time integration: RK4 at dtM = 10 ms, one MoorDyn step per call (``--moordyn-dt``,
  ``--moordyn-scheme``); MoorDyn's CFL (its step over a segment's natural period
  2π√(m·l / (EA/l))) is then 0.179, and the highest axial mode of the discrete line has
  ω·dt = 2·dt·√(EA/m)/l = 2.25, inside RK4's stability limit 2√2 on the imaginary axis.
  MoorDyn's default RK2 has no stability on that axis: without internal damping its
  tension oscillations grew to ±80 kN at 1 ms and ±170 kN at 2 ms (300 s runs); RK4 at
  5 ms changed the dynamic amplitude by 0.03 % from 10 ms.
* initial condition: MoorDyn's stationary solver with TmaxIC 1000 s, threshIC 1e-6 (with
  200 s it stopped 4 % short of the static tension).
* top tension: −F_z of the coupled point (what ``moordyn.Step`` returns: the tension,
  weight and drag of the line's end node) plus that node's mass (``GetPointM``, 52.07 kg)
  times the sheave's acceleration at the end of the step: MoorDyn leaves the inertia of a
  coupled node to the host, TetherCage's ``tension.top`` includes it.

TetherCage: each FMU (``--fmu``) through fmpy's ``FMU2Slave``, ``wake.enabled`` false (MoorDyn
has no wake) and ``ship.use_acceleration_input`` true; per step one setReal of ``ship.heave``,
``ship.heave_velocity`` and ``ship.heave_acceleration`` (the step's mean acceleration
(V(t+H) − V(t))/H, which makes TetherCage second order in H), doStep, getReal of
``tension.top``. For the cost only, the same FMU at its defaults (wake on, acceleration
estimated from the velocity samples, setReal of heave and velocity).

Timed: each run is ``benchmarks/moordyn_worker.py`` in a new process; the whole process
(start to exit: interpreter, imports, loading, initial conditions, loop) and the stepping
loop alone, best of ``--repeat`` in interleaved rounds; speed as a real-time factor
(simulated time over wall time) and TetherCage's over MoorDyn's; the process's CPU time
(user + system: less moved by other load on the machine than the wall time); and the
start-up and exit phase by phase (``PHASES``, from the worker's wall-clock marks).

Physics: static top tension (before the first step) against W·L + W_CG, and the top
tension's mean and first harmonic at 0.15 Hz over t ≥ ``FIT_START`` (least squares, a whole
number of periods), with the rms difference of the two series there. The run fails (exit 1)
when they disagree beyond ``STATIC_TOLERANCE``, ``AMPLITUDE_TOLERANCE`` or
``PHASE_TOLERANCE``: then the comparison would not be of like with like. (Measured against
runs at 2 ms: MoorDyn's amplitude at 10 ms is 0.11 % low, TetherCage's within 0.004 %.)

    .venv/bin/python benchmarks/moordyn_comparison.py [--fmu [LABEL=]PATH ...] [--duration 1000]
        [--repeat 3] [--moordyn-dt 0.01] [--moordyn-scheme RK4]
"""
from __future__ import annotations

import argparse
import itertools
import json
import math
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from fmpy_subjects import DT, ROOT, WAVE_AMPLITUDE, WAVE_PERIOD, best_of, fmu_argument  # noqa: E402

from models.tether.tether_params import TetherCageParameters  # noqa: E402

WORKER = Path(__file__).resolve().with_name("moordyn_worker.py")
FADE_IN = 20.0
"""Fade-in of the sheave heave [s]."""
FIT_START = 100.0
"""Start of the window of the first-harmonic fit [s]."""
STATIC_TOLERANCE = 1e-4
AMPLITUDE_TOLERANCE = 0.01
PHASE_TOLERANCE = 0.01
"""Largest relative difference of static tension and dynamic amplitude, and of phase [rad]."""
WATER_DEPTH = 3000.0
MOORDYN_TMAX_IC, MOORDYN_THRESH_IC = 1000.0, 1e-6
TRANSVERSE_CD, TRANSVERSE_CA = 1.2, 1.0
EQUIVALENT = {"wake.enabled": False, "ship.use_acceleration_input": True}
"""TetherCage's parameters for MoorDyn's problem."""


def moordyn_input(dt: float, scheme: str) -> str:
    """MoorDyn's input file of the problem (module docstring)."""
    p = TetherCageParameters()
    rho, g = p.water_density, p.gravity
    d = math.sqrt(4.0 * (p.mass_per_length - p.weight_per_length / g) / (math.pi * rho))
    cd_axial = p.drag_coefficient * p.diameter / (math.pi * d)
    volume = (p.cage_mass - p.cage_weight / g) / rho
    cda = 2.0 * p.cage_drag / rho
    return f"""--------------------- MoorDyn Input File ------------------------------------
ROPOS tether and cage, vertical (benchmarks/moordyn_comparison.py)
---------------------- LINE TYPES ----------------------------------------------------------
TypeName  Diam     Mass/m   EA      BA/-zeta  EI   Cd   Ca   CdAx      CaAx
(name)    (m)      (kg/m)   (N)     (N-s/-)   (N-m^2) (-) (-) (-)     (-)
tether    {d:.9g} {p.mass_per_length!r} {p.axial_stiffness!r} 0.0  0.0  {TRANSVERSE_CD} {TRANSVERSE_CA} {cd_axial:.9g} 0.0
---------------------- POINTS ---------------------------------------
ID  Attachment  X    Y    Z        Mass     Volume        CdA         Ca
(#) (word/ID)   (m)  (m)  (m)      (kg)     (m^3)         (m^2)       (-)
1   Coupled     0    0    0        0        0             0           0
2   Free        0    0    {-p.length!r}  {p.cage_mass!r}  {volume:.12g}  {cda:.12g}  0
---------------------- LINES ----------------------------------------
ID  LineType  AttachA  AttachB  UnstrLen  NumSegs  LineOutputs
(#) (name)    (ID)     (ID)     (m)       (-)      (-)
1   tether    2        1        {p.length!r}  {p.elements}  -
---------------------- OPTIONS -----------------------------------------
0        writeLog
{dt!r}   dtM
{scheme} tScheme
{g!r}    g
{rho!r}  rho
{WATER_DEPTH!r} WtrDpth
{MOORDYN_TMAX_IC!r} TmaxIC
{MOORDYN_THRESH_IC!r} threshIC
1        disableOutput
1        disableOutTime
------------------------- need this line --------------------------------------
"""


# ------------------------------------------------------------------------- the parent

PHASES = (("interpreter", "launched", "started"), ("imports", "started", "imported"),
          ("unpack", "imported", "unpacked"), ("instantiate", "unpacked", "instantiated"),
          ("initialise", "instantiated", "ready"), ("exit", "finished", "exited"))
"""The start-up and exit phases of a worker run (name, first mark, last mark;
``moordyn_worker.py``'s marks, ``launched`` and ``exited`` the parent's): the interpreter's
start, the code's imports, for TetherCage fmpy's reading and extracting of the FMU and
fmi2Instantiate, then the set-up to the initial conditions (MoorDyn: Create, Init and its
stationary solve; TetherCage: set-up, parameters, initialisation), and the interpreter's
exit after the result is written."""

class Case:
    """One kind of worker run (``moordyn_worker.py``): its spec, timed as a whole process,
    the last run's results kept."""
    _numbers = itertools.count()

    def __init__(self, label: str, spec: dict, steps: int, folder: Path):
        self.label = label
        number = next(self._numbers)
        self.spec = {**spec, "steps": steps, "dt": DT, "amplitude": WAVE_AMPLITUDE, "frequency": 1.0 / WAVE_PERIOD,
                     "fade_in": FADE_IN, "out": str(folder / f"result_{number}.json")}
        self.file = folder / f"spec_{number}.json"
        self.file.write_text(json.dumps(self.spec))
        self.result: dict = {}

    def run(self) -> tuple[float, ...]:
        """Times [s] of one fresh process: the whole process (wall), the loop alone (wall),
        the process's CPU time (user + system) and the wall times of the ``PHASES``."""
        cpu = resource.getrusage(resource.RUSAGE_CHILDREN)
        launched = time.time()
        start = time.perf_counter()
        proc = subprocess.run([sys.executable, str(WORKER), str(self.file)], capture_output=True, text=True,
                              cwd=self.file.parent)
        whole = time.perf_counter() - start
        exited = time.time()
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if proc.returncode != 0:
            raise RuntimeError(f"{self.label}: worker exit {proc.returncode}:\n{proc.stderr[-3000:]}")
        out = Path(self.spec["out"])
        self.result = json.loads(out.read_text())
        marks = {**self.result["marks"], "launched": launched, "exited": exited,
                 "finished": float(out.with_suffix(".finished").read_text())}
        marks.setdefault("unpacked", marks["imported"])
        marks.setdefault("instantiated", marks["unpacked"])
        phases = [marks[end] - marks[begin] for _, begin, end in PHASES]
        return (whole, self.result["loop"], after.ru_utime + after.ru_stime - cpu.ru_utime - cpu.ru_stime,
                *phases)


def first_harmonic(t: np.ndarray, y: np.ndarray) -> tuple[float, float, float]:
    """Mean, amplitude and phase [rad] of the least-squares fit y ≈ m + a·cos(ωt − φ)."""
    omega = 2.0 * math.pi / WAVE_PERIOD
    basis = np.column_stack([np.ones_like(t), np.cos(omega * t), np.sin(omega * t)])
    (mean, c, s), *_ = np.linalg.lstsq(basis, y, rcond=None)
    return mean, math.hypot(c, s), math.atan2(s, c)


def agreement(moordyn_case: Case, cage: Case, steps: int) -> bool:
    """Print the physics of the two runs side by side; True when they agree (module docstring)."""
    p = TetherCageParameters()
    closed_form = p.weight_per_length * p.length + p.cage_weight
    t_end = DT * np.arange(1, steps + 1)
    periods = math.floor((t_end[-1] - FIT_START) / WAVE_PERIOD)
    window = (t_end > t_end[-1] - periods * WAVE_PERIOD) if periods >= 1 else t_end > FIT_START
    series = {c.label: np.array(c.result["tension"]) for c in (moordyn_case, cage)}
    fits = {label: first_harmonic(t_end[window], y[window]) for label, y in series.items()}
    print(f"physics: static top tension (closed form W L + W_CG = {closed_form:.1f} N); top tension over the last "
          f"{t_end[window][-1] - t_end[window][0] + DT:.0f} s: mean and first harmonic at {1 / WAVE_PERIOD:g} Hz")
    for c in (moordyn_case, cage):
        mean, amplitude, phase = fits[c.label]
        print(f"    {c.label:<44s} static {c.result['static']:10.2f} N   mean {mean:10.2f} N   "
              f"amplitude {amplitude:9.2f} N   phase {phase:+.5f} rad")
    (_, a_md, ph_md), (_, a_tc, ph_tc) = fits[moordyn_case.label], fits[cage.label]
    static_diff = (cage.result["static"] - moordyn_case.result["static"]) / closed_form
    amplitude_diff = (a_tc - a_md) / a_md
    rms = math.sqrt(np.mean((series[cage.label][window] - series[moordyn_case.label][window]) ** 2))
    ok = abs(static_diff) <= STATIC_TOLERANCE and abs(amplitude_diff) <= AMPLITUDE_TOLERANCE \
        and abs(ph_tc - ph_md) <= PHASE_TOLERANCE
    print(f"    TetherCage - MoorDyn: static {100 * static_diff:+.4f} % (tolerance {100 * STATIC_TOLERANCE:g} %), "
          f"amplitude {100 * amplitude_diff:+.3f} % ({100 * AMPLITUDE_TOLERANCE:g} %), phase "
          f"{ph_tc - ph_md:+.5f} rad ({PHASE_TOLERANCE:g}); rms difference {rms:.1f} N "
          f"({100 * rms / a_md:.2f} % of the amplitude): {'agree' if ok else 'DISAGREE'}")
    return ok


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", action="append", type=fmu_argument,
                        help="[LABEL=]PATH of a TetherCage FMU (repeatable; default build/fmu/TetherCage.fmu)")
    parser.add_argument("--duration", type=float, default=1000.0, help="simulated s of every run")
    parser.add_argument("--repeat", type=int, default=3, help="runs of each (best taken)")
    parser.add_argument("--moordyn-dt", type=float, default=0.01, help="MoorDyn's internal step dtM [s]")
    parser.add_argument("--moordyn-scheme", default="RK4", help="MoorDyn's tScheme")
    args = parser.parse_args(argv)
    fmus = args.fmu or [fmu_argument(str(ROOT / "build" / "fmu" / "TetherCage.fmu"))]
    steps = int(round(args.duration / DT))
    with tempfile.TemporaryDirectory(prefix="moordyn_comparison_") as tmp:
        folder = Path(tmp)
        (folder / "ropos.txt").write_text(moordyn_input(args.moordyn_dt, args.moordyn_scheme))
        moordyn_case = Case(f"MoorDyn ({args.moordyn_scheme}, dtM {1e3 * args.moordyn_dt:g} ms)",
                            {"kind": "moordyn", "input": str(folder / "ropos.txt")}, steps, folder)
        cages, defaults = [], []
        for label, path in fmus:
            spec = {"kind": "tethercage", "fmu": str(path.resolve())}
            cages.append(Case(f"TetherCage [{label}], MoorDyn's problem", {**spec, "parameters": EQUIVALENT},
                              steps, folder))
            defaults.append(Case(f"TetherCage [{label}], defaults (wake on)", {**spec, "parameters": {}}, steps,
                                 folder))
        cases = [moordyn_case, *cages, *defaults]
        best = best_of({c: c.run for c in cases}, args.repeat)

        print(f"{args.duration:g} s at 10 ms ({steps} steps) from a Python loop, each run a fresh process, "
              f"best of {args.repeat}, interleaved rounds")
        md_whole, md_loop, md_cpu = best[moordyn_case][:3]
        for c in cases:
            whole, loop, cpu = best[c][:3]
            print(f"    {c.label:<44s} whole process {whole:7.2f} s ({args.duration / whole:6.0f}x real time, "
                  f"{md_whole / whole:4.2f}x MoorDyn's speed; CPU {cpu:.2f} s, {md_cpu / cpu:4.2f}x)   loop alone "
                  f"{loop:7.2f} s ({1e6 * loop / steps:6.1f} us/step, {args.duration / loop:6.0f}x, "
                  f"{md_loop / loop:4.2f}x MoorDyn's)")
        print("start-up and exit (wall s, each phase the least of its runs; 'rest': the whole process less "
              "these and the loop: the inputs, the results):")
        for c in cases:
            whole, loop, _, *phases = best[c]
            parts = "  ".join(f"{name} {value:.3f}" for (name, _, _), value in zip(PHASES, phases))
            print(f"    {c.label:<44s} {parts}  rest {whole - loop - sum(phases):.3f}")
        agree = all([agreement(moordyn_case, c, steps) for c in cages])
    return 0 if agree else 1


if __name__ == "__main__":
    raise SystemExit(main())
