"""PNG plots of a recorded dive: depth vs range, pitch and its target, mass position with its
limits, pump and net buoyancy, alpha with the stall line, current estimate vs truth, modes."""
from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .logs import MODES, LogTables


def _col(rows, key):
    return np.array([r[key] for r in rows], dtype=float)


def plot_log(tables: LogTables, out_dir: str | Path, vehicle) -> list[Path]:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    T, G = tables.rows.get("TRUTH", []), tables.rows.get("GUIDANCE", [])
    if not T and not G:
        raise ValueError("the log has no TRUTH or GUIDANCE messages to plot")
    written = []

    def fig(name, draw):
        f, ax = plt.subplots(figsize=(8, 4))
        draw(ax)
        ax.grid(True, alpha=0.3)
        f.tight_layout()
        p = out / f"{name}.png"
        f.savefig(p, dpi=80)
        plt.close(f)
        written.append(p)

    if T:
        t = _col(T, "sim_time")
        fig("depth_vs_range", lambda a: (a.plot(_col(T, "s_x"), _col(T, "s_depth")), a.invert_yaxis(),
                                          a.set_xlabel("range (m)"), a.set_ylabel("depth (m)")))
        fig("pump_and_buoyancy", lambda a: (a.plot(t, 1e6 * _col(T, "s_pump_volume"), label="pump volume (cc)"),
                                             a.plot(t, 1e3 * _col(T, "s_m_net"), label="net mass (g)"),
                                             a.legend(), a.set_xlabel("t (s)")))
        fig("alpha", lambda a: (a.plot(t, np.degrees(_col(T, "s_alpha")), label="alpha"),
                                a.axhline(math.degrees(vehicle.alpha_stall), color="r", label="stall"),
                                a.axhline(-math.degrees(vehicle.alpha_stall), color="r"),
                                a.legend(), a.set_ylabel("deg"), a.set_xlabel("t (s)")))
        fig("mass_position", lambda a: (a.plot(t, 100 * _col(T, "s_mass_position"), label="r1x"),
                                        a.axhline(100 * vehicle.mm_r1x_min, color="r"),
                                        a.axhline(100 * vehicle.mm_r1x_max, color="r", label="limits"),
                                        a.legend(), a.set_ylabel("cm"), a.set_xlabel("t (s)")))
    if G:
        tg = _col(G, "sim_time")
        fig("pitch", lambda a: (a.plot(tg, np.degrees(_col(G, "m_pitch")), label="pitch"),
                                a.plot(tg, np.degrees(_col(G, "x_theta_target")), "--", label="target"),
                                a.legend(), a.set_ylabel("deg"), a.set_xlabel("t (s)")))

        def current(a):
            a.plot(tg, _col(G, "x_u_c"), "--", label="u_c estimate")
            a.plot(tg, _col(G, "x_w_c"), "--", label="w_c estimate")
            if T:
                a.plot(_col(T, "sim_time"), _col(T, "s_u_c"), label="u_c truth")
                a.plot(_col(T, "sim_time"), _col(T, "s_w_c"), label="w_c truth")
            a.legend()
            a.set_ylabel("m/s")
        fig("current", current)

        def modes(a):
            m = _col(G, "mode")
            a.step(tg, m, where="post")
            a.set_yticks(range(len(MODES)))
            a.set_yticklabels(MODES, fontsize=7)
            a.set_xlabel("t (s)")
        fig("modes", modes)
    return written
