"""Run TetherCage.fmu over one scenario on the native path or the Python path, in a fresh
process: ``python native_path_driver.py SCENARIO SPEC.json`` (spec: ``fmu``, ``paths``;
``conftest.run_in_fresh_host``). Imports nothing of the project; the FMU is unpacked,
instantiated and logged through ``fmu_driver``'s ``Host`` and ``recording_callbacks``.

Paths: ``native``, ``python`` (``$TETHERSIM_NATIVE`` = 0 for the instance), ``parameter``
(``solver.native_step`` false), or
``native-python`` / ``python-native``: the first path to half time, the FMU state
serialised there, then a second instance on the other path deserialises it and runs the
second half (the first instance's second half is recorded as well).

Scenarios: ``SCENARIOS`` (TetherCage.fmu), ``WINCH_SCENARIOS`` (Winch.fmu); step k from
k·``DT`` of ``step_size`` (``DT`` but for the ``tiny_*`` scenarios' last step). Prints one line ``RESULT`` + JSON: every output after every step as hex floats (bit for bit), the
statuses, the log messages (status >= warning) and, per instance, the steps the native
path and Python took (``tethersim_native_counts`` of the entry library).
"""
from __future__ import annotations

import ctypes
import json
import math
import os
import sys

from fmu_driver import Host, recording_callbacks

DT = 0.01
OUTPUTS = {   # model identifier: the Real, Integer and Boolean outputs
    "TetherCage": (["tension.top", "tension.cage", "cage.depth", "cage.heave", "cage.heave_velocity",
                    "cage.heave_acceleration", "tether.deployed_length"], ["snap.count", "solver.newton_failures"],
                   ["tether.slack"]),
    "Winch": (["winch.payout", "winch.payout_rate", "winch.power", "winch.energy"], [], ["winch.saturated"])}
SHEAVE = ["ship.heave", "ship.heave_velocity", "ship.heave_acceleration"]
WINCH = ["winch.payout", "winch.payout_rate"]
AFRAME = ["aframe.heave", "aframe.heave_velocity", "aframe.heave_acceleration"]


def wave(amplitude, period, t, ramp=10.0):
    """Ramped sine heave (m, up), its velocity and acceleration at t (s)."""
    w = 2 * math.pi / period
    r, dr = (t / ramp, 1 / ramp) if t < ramp else (1.0, 0.0)
    return (amplitude * r * math.sin(w * t), amplitude * (r * w * math.cos(w * t) + dr * math.sin(w * t)),
            amplitude * (-r * w * w * math.sin(w * t) + 2 * dr * w * math.cos(w * t)))


def payout(t):
    """Pay out at 1 m/s from 5 s to 25 s, recover at 1 m/s from 30 s to 45 s (m, m/s)."""
    if t < 5:
        return 0.0, 0.0
    if t < 25:
        return t - 5, 1.0
    if t < 30:
        return 20.0, 0.0
    if t < 45:
        return 20.0 - (t - 30), -1.0
    return 5.0, 0.0


def ramped(t, start, duration, speed, ramp=10.0):
    """Pay-out (m) and rate (m/s) at t (s) of a move of ``duration`` s from ``start`` at
    ``speed`` m/s (+ pays out) with half-cosine ramps of ``ramp`` s at both ends (the
    position the rate's exact integral: ``speed``·(``duration`` − ``ramp``) in all)."""
    s = min(max(t - start, 0.0), duration)
    w = math.pi / ramp
    def rising(x):      # the integral of the ramp up over its first x s
        return speed * (x / 2 - math.sin(w * x) / (2 * w))
    if s < ramp:
        return rising(s), speed * (1 - math.cos(w * s)) / 2
    if s <= duration - ramp:
        return rising(ramp) + speed * (s - ramp), speed
    total = speed * (duration - ramp)
    return total - rising(duration - s), speed * (1 - math.cos(w * (duration - s))) / 2


def launch(t):
    """At the defaults (1730 m, 50 elements of 34.6 m): 80 m paid out at 1 m/s from 15 s
    (two splits), held from 105 s, 75 m recovered from 110 s (two merges), held from 195 s."""
    out, rate = ramped(t, 15.0, 90.0, 1.0)
    back, back_rate = ramped(t, 110.0, 85.0, -1.0)
    return out + back, rate + back_rate


def jump_payout(t, ramp=0.0):
    """Pay-out (m) and rate (m/s) at t (s) of 1 m/s from rest at 0, reached over a linear
    ramp of ``ramp`` s (0: at once; the position the rate's exact integral)."""
    if t < ramp:
        return 0.5 * t * t / ramp, t / ramp
    return t - 0.5 * ramp, 1.0


TINY_STEP = 1e-11
"""The last step of the ``tiny_*`` scenarios (s): a master's closing step (OMSimulator's 6.7e-12 s)."""


def tiny_last(ahead):
    """The 100 m case's inputs paying out at 1 m/s from 1 s (2 s ramps), winch.payout
    ``ahead`` m ahead of its integral at 6 s (the last step, ``TINY_STEP`` long)."""
    def inputs(t):
        out, rate = ramped(t, 1.0, 10.0, 1.0, ramp=2.0)
        return {**dict(zip(SHEAVE, wave(0.5, 6.5, t))), "winch.payout": out + (ahead if t >= 6.0 else 0.0),
                "winch.payout_rate": rate}
    return inputs


SCENARIOS = {
    # name: parameters, steps, inputs at t -> {name: value}
    "regular": ({}, 3000, lambda t: dict(zip(SHEAVE, wave(1.0, 6.5, t)))),
    "regular_acceleration": ({"ship.use_acceleration_input": True}, 2000, lambda t: dict(zip(SHEAVE, wave(1.0, 6.5, t)))),
    "irregular": ({}, 3000, lambda t: dict(zip(SHEAVE, [sum(x) for x in zip(
        wave(0.6, 6.5, t), wave(0.4, 9.1, t), wave(0.3, 4.3, t))]))),
    "wake_off": ({"wake.enabled": False}, 2000, lambda t: dict(zip(SHEAVE, wave(1.0, 6.5, t)))),
    "slack_snap": ({}, 6000, lambda t: dict(zip(SHEAVE, wave(3.0, 5.0, t, ramp=20.0)))),
    "heave_only": ({}, 1500, lambda t: {"ship.heave": wave(1.0, 6.5, t)[0]}),
    "derive_velocity": ({"ship.derive_velocity": True}, 1500, lambda t: {"ship.heave": wave(1.0, 6.5, t)[0]}),
    "short_slack_snap": ({"tether.length": 100.0, "tether.elements": 50}, 1500,
                       lambda t: dict(zip(SHEAVE, wave(2.0, 4.0, t, ramp=2.0)))),
    "payout": ({"tether.length": 100.0, "tether.elements": 50}, 5000,
               lambda t: {**dict(zip(SHEAVE, wave(0.5, 6.5, t))), **dict(zip(WINCH, payout(t)))}),
    "launch": ({}, 20000, lambda t: {**dict(zip(SHEAVE, wave(0.5, 6.5, t))), **dict(zip(WINCH, launch(t)))}),
    "payout_jump": ({"tether.length": 100.0, "tether.elements": 50}, 300,
                    lambda t: dict(zip(WINCH, jump_payout(t)))),
    "tiny_last_step": ({"tether.length": 100.0, "tether.elements": 50}, 601, tiny_last(1e-4)),
    "tiny_step_jump": ({"tether.length": 100.0, "tether.elements": 50}, 601, tiny_last(1000.0)),
    "bad_input": ({}, 300, lambda t: dict(zip(SHEAVE, wave(1.0, 6.5, t) if t < 2.0 else (math.nan, 0.0, 0.0)))),
}
WINCH_SCENARIOS = {   # Winch.fmu: heave compensation of a 2 m, 8 s heave with a swinging line pull, then a NaN
    "winch_ahc": ({}, 3000, lambda t: {**dict(zip(AFRAME, wave(2.0, 8.0, t))),
                                       "tension.top": 9e4 + 2e4 * math.sin(0.8 * t)}),
    "winch_bad_input": ({}, 300, lambda t: {**dict(zip(AFRAME, wave(2.0, 8.0, t))),
                                            "tension.top": 9e4 if t < 2.0 else math.inf}),
}


def step_size(scenario, k):
    """The size (s) of step k (from k·DT) of ``scenario``: DT, but ``TINY_STEP`` for the
    last of the ``tiny_*`` scenarios."""
    last = scenario.startswith("tiny_") and k == SCENARIOS[scenario][1] - 1
    return TINY_STEP if last else DT


def hexes(values):
    return [float(v).hex() for v in values]


class Run:
    def __init__(self, fmu_path, scenario):
        self.host = Host(fmu_path)
        self.md = self.host.md
        self.vr = {name: v.valueReference for name, v in self.host.vars.items()}
        self.params, self.steps, self.inputs = {**SCENARIOS, **WINCH_SCENARIOS}[scenario]
        self.scenario = scenario
        self.outputs = OUTPUTS[self.md.coSimulation.modelIdentifier]
        self.log = []

        def record(_env, _instance, status, category, message):
            if status >= 1:
                self.log.append([int(status), category.decode(), message.decode("utf-8", "replace")])

        self.callbacks = recording_callbacks(record)
        self.lib = ctypes.CDLL(os.path.join(self.host.dir, "binaries", "linux64",
                                            self.md.coSimulation.modelIdentifier + ".so"))

    def instance(self, path, name):
        os.environ["TETHERSIM_NATIVE"] = "0" if path == "python" else "1"
        params = {**self.params, **({"solver.native_step": False} if path == "parameter" else {})}
        return self.host.instance(name, params, self.callbacks)

    def counts(self, fmu):
        native, python = ctypes.c_longlong(), ctypes.c_longlong()
        self.lib.tethersim_native_counts(ctypes.c_void_p(fmu.component), ctypes.byref(native), ctypes.byref(python))
        return [native.value, python.value]

    def run(self, fmu, first, last):
        """Steps first..last-1; each: set the inputs, doStep, read every output."""
        record, statuses = [], []
        real, integer, boolean = ([self.vr[n] for n in names] for names in self.outputs)
        for k in range(first, last):
            t = k * DT
            values = self.inputs(t)
            fmu.setReal([self.vr[n] for n in values], list(values.values()))
            status = fmu.dll.fmi2DoStep(fmu.component, t, step_size(self.scenario, k), 1)   # fmi2Warning too
            statuses.append(status)
            if status > 1:
                break
            record.append(hexes(fmu.getReal(real)) + (fmu.getInteger(integer) if integer else [])
                          + fmu.getBoolean(boolean))
        return record, statuses


def main(scenario, spec_path):
    with open(spec_path) as f:
        spec = json.load(f)
    paths = spec["paths"]
    run = Run(spec["fmu"], scenario)
    first = paths.split("-")[0]
    fmu = run.instance(first, "first")
    result = {}
    if "-" not in paths:
        result["record"], result["statuses"] = run.run(fmu, 0, run.steps)
        result["counts"] = [run.counts(fmu)]
    else:
        half = run.steps // 2
        run.run(fmu, 0, half)
        state = fmu.serializeFMUstate(fmu.getFMUstate())
        second = run.instance(paths.split("-")[1], "second")
        second.setFMUstate(second.deSerializeFMUstate(state))
        result["record"], result["statuses"] = run.run(fmu, half, run.steps)
        result["restored"], _ = run.run(second, half, run.steps)
        result["counts"] = [run.counts(fmu), run.counts(second)]
        second.terminate()
        second.freeInstance()
    if result["statuses"][-1] <= 1:         # after fmi2Error only fmi2FreeInstance (FMI 2.0's state machine)
        fmu.terminate()
    fmu.freeInstance()
    result["log"] = run.log
    print("RESULT " + json.dumps(result))


if __name__ == "__main__":
    main(*sys.argv[1:])
