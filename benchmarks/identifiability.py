"""What an identification could fly on a mismatched vehicle (issue 10), offline, in steady glides.

For a scenario of the mismatch sweep: the firmware reads two glides of the true vehicle, the pitch
floor's (C_L about 0.22: its depth rate at a measured pitch) and the held glide's (its pitch at a
measured sink rate), through a polar with the file's C_L_alpha. Fitted with C_D0 alone (to the held
glide, as the firmware does) or with C_D0 and K (to both: a fifth estimator state, solved exactly),
the polar's optimum is flown as the hold flies it (the sink rate of the model's optimum), and this
prints the true C_L and alpha of that glide and its fraction of the true vehicle's steady optimum.

    .venv/bin/python benchmarks/identifiability.py mismatch_combo_updraft [C_L_floor C_L_held]
"""
from __future__ import annotations

import dataclasses
import math
import sys

from scipy.optimize import brentq, fsolve, minimize_scalar

from glider_sil.scenario import DEFAULT_VEHICLE, at_dive_buoyancy, load_scenario, plant_vehicle
from glider_tools.polar import polar_optimum, steady_glide
from glider_tools.vehicle import load_vehicle


def pitch_and_sink(v, C_L):
    """The steady dive's pitch (3.3, 3.6) and sink rate through the water at C_L."""
    g = steady_glide(v, C_L)
    return g.gamma_r + g.alpha, -g.V_r * math.sin(g.gamma_r)


def peak_C_L(v):
    return minimize_scalar(lambda c: -pitch_and_sink(v, c)[0], bounds=(0.05, 0.8), method="bounded").x


def sink_at_pitch(v, theta):  # the low branch
    return pitch_and_sink(v, brentq(lambda c: pitch_and_sink(v, c)[0] - theta, 0.02, peak_C_L(v)))[1]


def C_L_at_sink(v, sink):  # short of the minimum sink
    return brentq(lambda c: pitch_and_sink(v, c)[1] - sink, 0.02, 0.9)


def flown(true, model, current, best):
    o = polar_optimum(model, current.u_surface, current.w_c)
    C_L = C_L_at_sink(true, pitch_and_sink(model, o.C_L)[1])
    g = steady_glide(true, C_L, current.u_surface, current.w_c)
    return C_L, C_L / true.C_L_alpha, g.range_per_depth / best.range_per_depth


def main(argv):
    sc = load_scenario(f"{argv[0]}.toml")
    C_L_floor, C_L_held = (float(argv[1]), float(argv[2])) if len(argv) > 2 else (0.22, 0.325)
    true = at_dive_buoyancy(sc, plant_vehicle(sc))
    file = at_dive_buoyancy(sc, load_vehicle(DEFAULT_VEHICLE))
    c = sc.current
    best = polar_optimum(true, c.u_surface, c.w_c)
    th_f, s_f = pitch_and_sink(true, C_L_floor)
    th_h, s_h = pitch_and_sink(true, C_L_held)
    with_ = lambda d, k=0.0: dataclasses.replace(file, C_D0=file.C_D0 * (1 + d), K=file.K * (1 + k))  # noqa: E731
    pitch_at = lambda v, s: pitch_and_sink(v, C_L_at_sink(v, s))[0]  # noqa: E731
    d = brentq(lambda x: pitch_at(with_(x), s_h) - th_h, -0.5, 0.8)
    p = fsolve(lambda q: [sink_at_pitch(with_(*q), th_f) - s_f, pitch_at(with_(*q), s_h) - th_h], [0.1, 0.0])
    stall = true.C_L_max / true.C_L_alpha
    print(f"{argv[0]}: true optimum C_L {best.C_L:.3f}, alpha {best.C_L / true.C_L_alpha:.3f}; stall at alpha "
          f"{stall:.3f}, the firmware's margin {true.stall_margin * stall:.3f}")
    for label, model in (("file's polar", file), (f"C_D0 {d:+.3f} (held glide)", with_(d)),
                         (f"C_D0 {p[0]:+.3f}, K {p[1]:+.3f} (both glides)", with_(*p))):
        C_L, alpha, frac = flown(true, model, c, best)
        print(f"  {label:36s} flies true C_L {C_L:.3f}, alpha {alpha:.3f}: {frac:.4f} of the steady optimum")


if __name__ == "__main__":
    main(sys.argv[1:])
