"""How well the firmware knew its own flight: its estimates (GUIDANCE) against the plant's truth
(TRUTH) from a run's LCM log, and what it identified against the vehicle in the water.

The errors are taken in the steady glides only (GLIDE_DOWN, GLIDE_UP), SETTLE_S after each glide
began: the estimator trusts the steady flight model, which says nothing in the dive entry, the
pull-up and the push-over (issue 10's accuracy targets are stated the same way)."""
from __future__ import annotations

import math
from pathlib import Path

from glider_tools.mission_spec import spec
from glider_tools.telemetry.logs import read_log

SETTLE_S = 60.0
_GLIDES = {spec().modes.index(m) for m in ("GLIDE_DOWN", "GLIDE_UP")}
_PULLUP = spec().modes.index("PULLUP")
_MODES = spec().modes


def _rms(xs: list[float]) -> float | None:
    return math.sqrt(sum(x * x for x in xs) / len(xs)) if xs else None


def estimator_errors(log_path: str | Path, true_C_D0: float, true_ballast: float = 0.0,
                     true_trim: float = 0.0, true_K: float | None = None,
                     true_lift_scale: float | None = None) -> dict | None:
    """RMS of alpha, V_r and w_c errors after settling, the samples they are over (and the same for
    each glide, by_glide: where a mission's error sits, e.g. in a first glide before its drag is
    learnt), and the identified C_D0 and ballast offset (m^3; at the end, and at the start of each pull-up, i.e. per
    dive) with the truth (the scenario's ballast_offset), and the learned pitch trim (m of moving
    mass) with the truth (the scenario's trim_offset) and the largest trim flown, and the polar's shape
    flown at the end (K, and C_L_alpha as a fraction of the file's: a polar fit's, or the file's) with
    the truth where it is given, and how the posterior sigma of a glide held on a flown polar fit
    covered its alpha error (the share of those samples within 2 sigmas). None when the log
    has no guidance state (the Cortex-M image sends none over the bus)."""
    t = read_log(log_path, {"TRUTH", "GUIDANCE"})
    G, T = t.rows.get("GUIDANCE", []), t.rows.get("TRUTH", [])
    if not G or not T:
        return None
    truth = {r["step"]: r for r in T}
    ea, ev, ew, per_dive, ballast_per_dive = [], [], [], [], []
    held = []  # (alpha error, its posterior sigma) of glides held on a flown fit
    glides = []  # each glide's first sample index into ea/ev/ew, its mode and start time
    mode, since = None, 0.0
    for g in G:
        if g["mode"] != mode:
            if g["mode"] == _PULLUP:
                per_dive.append(g["x_C_D0"])
                ballast_per_dive.append(g["x_ballast"])
            mode, since = g["mode"], g["sim_time"]
            if mode in _GLIDES:
                glides.append((len(ea), _MODES[mode], since))
        tr = truth.get(g["step"])
        if tr is None or mode not in _GLIDES or g["sim_time"] - since < SETTLE_S:
            continue
        ea.append(g["x_alpha"] - tr["s_alpha"])
        if g["x_alpha_sigma"] > 0.0:
            held.append((ea[-1], g["x_alpha_sigma"]))
        ev.append(g["x_V_r"] - tr["s_V_r"])
        ew.append(g["x_w_c"] - tr["s_w_c"])
    last = G[-1]
    ends = [i for i, _, _ in glides[1:]] + [len(ea)]
    by_glide = [{"mode": m, "start_s": t0, "samples": j - i, "alpha_rms_rad": _rms(ea[i:j]),
                 "V_r_rms_mps": _rms(ev[i:j]), "w_c_rms_mps": _rms(ew[i:j])}
                for (i, m, t0), j in zip(glides, ends) if j > i]
    return {"samples": len(ea), "alpha_rms_rad": _rms(ea), "V_r_rms_mps": _rms(ev), "w_c_rms_mps": _rms(ew),
            "by_glide": by_glide,
            "C_D0": {"identified": last["x_C_D0"], "sigma": last["x_C_D0_sigma"], "true": true_C_D0,
                     "error_fraction": last["x_C_D0"] / true_C_D0 - 1.0, "at_each_pullup": per_dive},
            "ballast_m3": {"identified": last["x_ballast"], "sigma": last["x_ballast_sigma"], "true": true_ballast,
                           "error": last["x_ballast"] - true_ballast, "at_each_pullup": ballast_per_dive},
            "mass_trim_m": {"identified": last["x_mass_trim"], "true": true_trim,
                            "error": last["x_mass_trim"] - true_trim,
                            "flown_max": max((abs(g["x_mass_trim_flown"]) for g in G), default=0.0)},
            "K": {"flown": last["x_K"], "true": true_K},
            "lift_scale": {"flown": last["x_lift_scale"], "true": true_lift_scale},
            "held_alpha_sigma": {"samples": len(held), "rms_rad": _rms([s for _, s in held]),
                                 "within_2_sigma": (sum(abs(e) <= 2.0 * s for e, s in held) / len(held)
                                                    if held else None)}}
