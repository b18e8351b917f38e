"""Would a probe of the held glide be safe (issue 10)? Offline, in steady glides, every mismatch case.

identifiability_map.py shows that a third reading at a higher C_L would decide combo_updraft's fit.
The firmware can only ask for that reading in its own terms: the hold holds the sink rate its
polar gives a C_L (alpha_hold.hpp), on the polar it has then, the file's with the C_D0 its floor
learnt (the floor's depth rate at a measured pitch, C_L about 0.22). This flies each mismatch case's
true vehicle at that sink rate and prints its true C_L and alpha against its stall margin. Where the
true vehicle cannot sink that slowly, the hold would climb the fold to its minimum sink (printed as
"no glide": a stall in the making).

    .venv/bin/python benchmarks/probe_risk.py [C_L_PROBE ...]   (default 0.40 0.45)

Measured 2026-12-24: at model C_L 0.45 combo_updraft flies true C_L 0.382 only (not the 0.45 that
decides its fit), while induced_plus15 flies alpha 0.221 (C_L 0.706), past its stall at 0.172, and
combo/combo_tail fly 0.166 against a margin of 0.155; at 0.40 induced_plus15 is still past its stall
(0.179). A probe asked as a sink rate reads K's error as C_L near the minimum sink, where the sink
rate barely moves with C_L: it is unsafe where it would be needed. A probe would have to be a pitch
step bounded like the pitch floor (GuidanceLoop::drag_floor_alpha).
"""
from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from glider_sil.scenario import DEFAULT_VEHICLE, at_dive_buoyancy, load_scenario, plant_vehicle
from glider_tools.vehicle import load_vehicle
from identifiability import pitch_and_sink, sink_at_pitch

SCENARIOS = Path(__file__).resolve().parents[1] / "sil_harness" / "scenarios"
C_L_FLOOR = 0.22


def floor_drag(true, file) -> float:
    """The C_D0 fraction whose file polar sinks at the floor's pitch as the true vehicle does."""
    th, s = pitch_and_sink(true, C_L_FLOOR)

    def f(x):
        try:
            return sink_at_pitch(dataclasses.replace(file, C_D0=file.C_D0 * (1 + x)), th) - s
        except ValueError:  # that pitch is beyond this polar's top
            return float("nan")
    xs = np.linspace(-0.45, 0.6, 43)
    fs = [f(x) for x in xs]
    for a, b, fa, fb in zip(xs, xs[1:], fs, fs[1:]):
        if np.isfinite(fa) and np.isfinite(fb) and fa * fb <= 0:
            return brentq(f, a, b)
    return float("nan")


def true_C_L_at_sink(v, sink):
    """The true vehicle's low-branch C_L at that sink rate, or None if it cannot sink that slowly."""
    top = minimize_scalar(lambda c: pitch_and_sink(v, c)[1], bounds=(0.08, 1.2), method="bounded").x
    if pitch_and_sink(v, top)[1] >= sink:
        return None
    return brentq(lambda c: pitch_and_sink(v, c)[1] - sink, 0.08, top)


def main(argv):
    probes = [float(a) for a in argv] or [0.40, 0.45]
    for probe in probes:
        print(f"probe: the sink rate of model C_L {probe}, on the file's polar with the floor's C_D0")
        for path in sorted(SCENARIOS.glob("mismatch_*.toml")):
            sc = load_scenario(path.name)
            true = at_dive_buoyancy(sc, plant_vehicle(sc))
            file = at_dive_buoyancy(sc, load_vehicle(DEFAULT_VEHICLE))
            d = floor_drag(true, file)
            model = dataclasses.replace(file, C_D0=file.C_D0 * (1 + d))
            C_L = true_C_L_at_sink(true, pitch_and_sink(model, probe)[1])
            margin = true.stall_margin * true.alpha_stall
            what = "no glide that slow" if C_L is None else f"true C_L {C_L:.3f}, alpha {C_L / true.C_L_alpha:.3f}"
            flag = "" if C_L is not None and C_L / true.C_L_alpha <= margin else "  <- beyond the margin"
            print(f"  {path.stem:34s} floor C_D0 {d:+.3f}: {what} (margin {margin:.3f}){flag}")


if __name__ == "__main__":
    main(sys.argv[1:])
