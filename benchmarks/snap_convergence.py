"""How the snap-load peak converges with element count and step size, with and without
structural damping (issue 2, acceptance 5).

3 m, 0.2 Hz regular sheave heave (faded in over 20 s), 200 s, ROPOS at 1730 m, wake on.
Prints, per (N, dt, damping ratio): peak top tension, peak cage tension, slack time
fraction and snap count.

    .venv/bin/python benchmarks/snap_convergence.py
"""
from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from harness.inputs.signals import ramp_in, regular_wave  # noqa: E402
from models.tether.tether_model import TetherCageModel  # noqa: E402
from models.tether.tether_params import TetherCageParameters  # noqa: E402

CASES = [(25, 0.01), (50, 0.01), (50, 0.005), (100, 0.005), (100, 0.0025), (200, 0.0025), (200, 0.00125)]


def main() -> int:
    print(f"{'zeta':>5} {'N':>4} {'dt ms':>6} {'max T top kN':>13} {'max T cage kN':>14} {'slack %':>8} {'snaps':>6}")
    for zeta in (0.0, 0.02, 0.05):
        for n, dt in CASES:
            motion = ramp_in(regular_wave(3.0, 5.0, 200.0, dt), 20.0)
            model = TetherCageModel(TetherCageParameters(elements=n, max_step=dt, damping_ratio=zeta))
            out = model.run(dt, motion.heave, motion.velocity, motion.acceleration)
            print(f"{zeta:5.2f} {n:4d} {dt * 1e3:6.2f} {out['top_tension'].max() / 1e3:13.1f} "
                  f"{out['cage_tension'].max() / 1e3:14.1f} {100 * out['slack'].mean():8.1f} "
                  f"{out['snap_count'][-1]:6d}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
