"""Could a three-parameter identification reach the optimum on a mismatched vehicle (issue 10)?
Offline, in steady glides, noisy readings, a Bayesian (MAP) fit.

The firmware's readings are pairs (pitch, sink rate through the water) of steady glides: per glide
one equation (3.3, 3.6 with 3.1-3.2) and three unknowns, C_D0, K and C_L_alpha (identifiability.py:
the exact two-parameter fit of C_D0 and K stalls combo_updraft). Here the three are fitted jointly,
each with a Gaussian prior (a fraction of the file's), to the floor's and the held glide's readings
and, optionally, a probe: a third steady glide at another C_L (a deliberate pitch step of the held
glide). Each reading gets Gaussian noise (the sink rate's and the pitch's sigma of a settled window's
mean); the fit's optimum is flown as the hold flies it (its sink rate), and this prints, over the
noise trials, the true alpha flown and the fraction of the true vehicle's steady optimum.

    .venv/bin/python benchmarks/identifiability_map.py [SCENARIO] [--trials N] [--sink-sigma M/S]
        [--pitch-sigma RAD]

Measured 2026-12-24 on mismatch_combo_updraft (0.3 mm/s, 0.3 mrad, 10 trials): with the two readings
the answer is the priors' ratio (alpha 0.125 to 0.187 at most: sigma_K / sigma_C_L_alpha = 0.67 to
2.5), so the two readings cannot decide it; a probe at C_L 0.40 is worse (the fold of theta(alpha),
alpha up to 0.23), one at C_L 0.45 (true alpha 0.156) decides it whatever the priors (alpha 0.157 to
0.160 at most, at least 0.988 of the steady optimum). The same probe costs nothing on combo_tail20,
lift_plus10 and induced_minus15 (4 trials: at least 0.9997 of the steady optimum, alpha within 0.002
of the true optimum's), but it is a glide at true alpha 0.156 (combo_updraft) and 0.128 (lift_plus10,
margin 0.141): the firmware would have to choose it in its own C_L, which reads K's error. Steady
glides only: the plant-fidelity residual of the file's own vehicle (0.2-4 % of C_D0 in SIL) is not
in these readings.
"""
from __future__ import annotations

import argparse
import dataclasses

import numpy as np
from scipy.optimize import brentq, least_squares, minimize_scalar

from glider_sil.scenario import DEFAULT_VEHICLE, at_dive_buoyancy, load_scenario, plant_vehicle
from glider_tools.polar import polar_optimum, steady_glide
from glider_tools.vehicle import load_vehicle
from identifiability import pitch_and_sink

PRIOR_SETS = ((0.25, 0.15, 0.10), (0.30, 0.20, 0.10), (0.25, 0.25, 0.10), (0.25, 0.10, 0.15), (0.50, 0.30, 0.20))
READINGS = ((0.22, 0.325), (0.22, 0.325, 0.40), (0.22, 0.325, 0.45))  # true C_L: floor, held, probe
FIT_BOUNDS = ([-0.5, -0.5, -0.3], [0.8, 0.8, 0.3])  # fractions of the file's C_D0, K, C_L_alpha


def scaled(file, q):
    return dataclasses.replace(file, C_D0=file.C_D0 * (1 + q[0]), K=file.K * (1 + q[1]),
                               C_L_alpha=file.C_L_alpha * (1 + q[2]))


def C_L_at_sink(v, sink):
    """The low branch's C_L that sinks at `sink` (the minimum sink's where none sinks that slowly)."""
    top = minimize_scalar(lambda c: pitch_and_sink(v, c)[1], bounds=(0.05, 1.2), method="bounded").x
    if pitch_and_sink(v, top)[1] >= sink:
        return top
    return brentq(lambda c: pitch_and_sink(v, c)[1] - sink, 0.02, top)


def fit(file, readings, prior_sigmas, pitch_sigma):
    """MAP of the three fractions: the model's pitch at each measured sink rate against the measured
    pitch, plus the priors."""
    def residuals(q):
        v = scaled(file, q)
        r = [(pitch_and_sink(v, C_L_at_sink(v, s))[0] - th) / pitch_sigma for th, s in readings]
        return r + list(np.asarray(q) / prior_sigmas)
    return least_squares(residuals, np.zeros(3), bounds=FIT_BOUNDS).x


def flown(true, model, current, best):
    """The true alpha and fraction of the steady optimum of the hold flying the model's optimum."""
    o = polar_optimum(model, current.u_surface, current.w_c)
    C_L = C_L_at_sink(true, pitch_and_sink(model, o.C_L)[1])
    g = steady_glide(true, C_L, current.u_surface, current.w_c)
    return C_L / true.C_L_alpha, g.range_per_depth / best.range_per_depth


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scenario", nargs="?", default="mismatch_combo_updraft")
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--sink-sigma", type=float, default=3e-4)
    ap.add_argument("--pitch-sigma", type=float, default=3e-4)
    a = ap.parse_args(argv)
    sc = load_scenario(f"{a.scenario}.toml")
    true = at_dive_buoyancy(sc, plant_vehicle(sc))
    file = at_dive_buoyancy(sc, load_vehicle(DEFAULT_VEHICLE))
    best = polar_optimum(true, sc.current.u_surface, sc.current.w_c)
    stall = true.alpha_stall
    print(f"{a.scenario}: true optimum alpha {best.C_L / true.C_L_alpha:.3f}; stall {stall:.3f}, margin "
          f"{true.stall_margin * stall:.3f}; noise {a.sink_sigma * 1e3:.2f} mm/s, {a.pitch_sigma * 1e3:.2f} mrad")
    print("priors (C_D0, K, C_L_alpha) | readings' true C_L | alpha flown mean, max | fraction mean, min")
    for prior in PRIOR_SETS:
        for C_Ls in READINGS:
            rng = np.random.default_rng(0)
            exact = [pitch_and_sink(true, c) for c in C_Ls]
            runs = []
            for _ in range(a.trials):
                noisy = [(th + rng.normal(0, a.pitch_sigma), s + rng.normal(0, a.sink_sigma)) for th, s in exact]
                runs.append(flown(true, scaled(file, fit(file, noisy, np.asarray(prior), a.pitch_sigma)),
                                  sc.current, best))
            al, fr = np.array(runs).T
            print(f"{prior} | {C_Ls} | {al.mean():.3f}, {al.max():.3f} | {fr.mean():.4f}, {fr.min():.4f}")


if __name__ == "__main__":
    main()
