"""The run folder's summary.json and trajectory.png, and the table `make sil` prints."""
from __future__ import annotations

import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def offline_optimum(sc, v):
    """The host tools' range-optimal dive leg from the same start (terminal `steady`)."""
    from glider_tools.glide import Current
    from glider_tools.optimal import solve_optimal

    from .scenario import at_dive_buoyancy, inertial_start
    c = sc.current
    if c.profile:
        return None
    V0, gamma0 = inertial_start(sc)
    return solve_optimal(at_dive_buoyancy(sc, v), Current(c.u_surface, c.u_bottom, c.z_bottom, c.w_c), sc.target_depth, "steady", V0, gamma0)


def achievable_optimum(sc, v):
    """The best any pitch controller can do from the same start: the range-optimal dive leg with
    the pitch dynamics (5.9) and the moving-mass servo limits (glider_tools.optimal_rigid), at the
    buoyancy the dive flies (scenario.at_dive_buoyancy)."""
    from glider_tools.glide import Current
    from glider_tools.optimal_rigid import solve_optimal_rigid

    from .scenario import at_dive_buoyancy, inertial_start
    c = sc.current
    if c.profile or c.u_surface != c.u_bottom:
        return None
    V0, gamma0 = inertial_start(sc)
    return solve_optimal_rigid(at_dive_buoyancy(sc, v), Current.uniform(c.u_surface, c.w_c), sc.target_depth, V0, gamma0)


# The share of the optimum's gain over the baseline that a run captured is a ratio of two range
# differences: when the optimum beats the baseline by less than this fraction of the baseline's
# range, the ratio is noise (0.4 m of range against a 0.01 m gain read "3332 %"), so it is None.
MIN_GAIN_FRACTION = 0.01


def _gain_share(run_m: float, base_m: float, best_m: float):
    gain = best_m - base_m
    return (run_m - base_m) / gain if gain > MIN_GAIN_FRACTION * abs(base_m) else None


def path_length(tr) -> float:
    """m, the ground track's length (east, north) over the run."""
    e, n = np.asarray(tr.east, float), np.asarray(tr.north, float)
    return float(np.hypot(np.diff(e), np.diff(n)).sum()) if len(e) > 1 else 0.0


def summary(run, baseline=None, optimum=None, achievable=None) -> dict:
    tr = run.trace
    s = {"range_m": run.range_m, "time_s": run.time_s, "dives": run.dives, "ended": run.ended, "max_alpha": run.max_alpha, "stalled": run.stalled,
         "aborted": run.aborted, "surfaced": run.surfaced, "weight_dropped_at_s": run.weight_dropped_at,
         "mode_changes": run.mode_changes,
         "speed_factor": run.speed_factor, "steps": run.steps, "sim_time_s": run.sim_time, "wall_time_s": run.wall_time,
         "guidance": run.guidance, "target": run.target, "lcm_url": run.lcm_url, "plant_rx": run.plant_rx, "firmware_rx": run.firmware_rx,
         "plant_tx": run.plant_tx, "firmware_restarts": run.firmware_restarts, "command_audit": run.command_audit,
         "faults": run.faults,
         "wall_split_s": run.wall_split, "transitions": run.transitions, "energy": run.energy,
         "baseline": {"range_m": baseline.range_m, "time_s": baseline.time_s} if baseline else None,
         "optimum": {"range_m": optimum.range_m, "time_s": optimum.time_s} if optimum else None,
         # the horizontal track (issue 12): its length over ground and where it ended
         "path_length_m": path_length(tr),
         "end_east_m": tr.east[-1] if tr.east else None, "end_north_m": tr.north[-1] if tr.north else None}
    mission = getattr(run, "mission", None)
    if mission is not None and mission.active:
        from .navigation_metrics import nav_summary
        s.update(nav_summary(tr, mission))
    if optimum and run.range_m is not None:
        s["fraction_of_optimum"] = run.range_m / optimum.range_m
    if baseline and optimum and run.range_m is not None and baseline.range_m is not None:
        s["gain_captured"] = _gain_share(run.range_m, baseline.range_m, optimum.range_m)
        s["gain_percent_vs_baseline"] = 100.0 * (run.range_m / baseline.range_m - 1.0)
    if achievable is not None:
        s["achievable"] = {"range_m": achievable.range_m, "time_s": achievable.time_s}
        if run.range_m is not None:
            s["fraction_of_achievable"] = run.range_m / achievable.range_m
        if baseline and run.range_m is not None and baseline.range_m is not None:
            s["gain_captured_of_achievable"] = _gain_share(run.range_m, baseline.range_m, achievable.range_m)
    return s


def write_summary(path: Path, s: dict) -> None:
    path.write_text(json.dumps(s, indent=2, default=float))


def _plan_view(a, run, baseline=None) -> None:
    """North against east, with the surface current as arrows along the track (issue 12)."""
    tr = run.trace
    a.plot(tr.east, tr.north, label=f"firmware ({run.guidance})")
    if baseline:
        a.plot(baseline.trace.east, baseline.trace.north, "--", label="(L/D)max baseline")
    mission = getattr(run, "mission", None)
    if mission is not None and mission.active:
        we, wn = zip(*mission.waypoints)
        a.plot(we, wn, "r*", ms=10, label="waypoints")
        for (e, n) in mission.waypoints:
            a.add_patch(plt.Circle((e, n), mission.capture_radius_m, color="r", fill=False, lw=0.6))
    current = getattr(run, "current", None)
    if current is not None and tr.east:
        k = np.linspace(0, len(tr.east) - 1, 8).astype(int)
        e, n = np.asarray(tr.east)[k], np.asarray(tr.north)[k]
        uv = np.array([current.at3(0.0, ei, ni)[:2] for ei, ni in zip(e, n)])
        if np.any(uv):  # arrows a tenth of the track's extent at the strongest current
            extent = max(np.ptp(tr.east), np.ptp(tr.north), 1.0)
            gain = 0.1 * extent / np.abs(uv).max()
            a.quiver(e, n, gain * uv[:, 0], gain * uv[:, 1], angles="xy", scale_units="xy", scale=1, color="0.5",
                     width=0.004, label=f"surface current (max {np.hypot(uv[:, 0], uv[:, 1]).max():.2f} m/s)")
    a.set_aspect("equal", adjustable="datalim")
    a.set_xlabel("east (m)")
    a.set_ylabel("north (m)")
    a.legend(fontsize=8)
    a.set_title("plan view")


def plot(path: Path, run, v, baseline=None, optimum=None, achievable=None) -> None:
    tr = run.trace
    t = np.array(tr.t)
    fig, ax = plt.subplots(4, 2, figsize=(12, 12))
    a = ax[0, 0]
    a.plot(tr.x, tr.z, label=f"firmware ({run.guidance})")
    if baseline:
        a.plot(baseline.trace.x, baseline.trace.z, "--", label="(L/D)max baseline")
    if optimum is not None:
        a.plot(optimum.states[:, 0], optimum.states[:, 1], ":", label="offline optimum (dive leg)")
    if achievable is not None:
        a.plot(achievable.states[:, 0], achievable.states[:, 1], "-.", label="achievable optimum (first %.0f s)"
               % achievable.horizon_s)
    a.invert_yaxis()
    a.set_xlabel("range (m)")
    a.set_ylabel("depth (m)")
    a.legend(fontsize=8)
    a.set_title("depth vs range")
    a = ax[0, 1]
    a.plot(t, np.degrees(tr.theta), label="pitch")
    a.plot(t, np.degrees(tr.theta_target), "--", label="target")
    if achievable is not None:
        a.plot(achievable.t, np.degrees(achievable.states[:, 4]), "-.", label="achievable optimum")
    a.set_ylabel("deg")
    a.legend(fontsize=8)
    a.set_title("pitch")
    a = ax[1, 0]
    a.plot(t, 100 * np.array(tr.r1x))
    for lim in (v.mm_r1x_min, v.mm_r1x_max):
        a.axhline(100 * lim, color="r", lw=0.8)
    a.set_ylabel("cm")
    a.set_title("moving-mass position (limits red)")
    a = ax[1, 1]
    a.plot(t, 1e6 * np.array(tr.pump))
    a.set_ylabel("cc")
    a.set_title("pump volume (> 0 lighter)")
    a = ax[2, 0]
    a.plot(t, np.degrees(tr.alpha))
    a.axhline(math.degrees(v.alpha_stall), color="r", lw=0.8, label="stall (C_L_max)")
    a.axhline(-math.degrees(v.alpha_stall), color="r", lw=0.8)
    a.set_ylabel("deg")
    a.set_xlabel("t (s)")
    a.legend(fontsize=8)
    a.set_title("angle of attack")
    a = ax[2, 1]
    a.plot(t, tr.u_c, label="u_c truth")
    a.plot(t, tr.u_c_est, "--", label="u_c estimate")
    a.plot(t, tr.w_c, label="w_c truth")
    a.plot(t, tr.w_c_est, "--", label="w_c estimate")
    a.set_ylabel("m/s")
    a.set_xlabel("t (s)")
    a.legend(fontsize=8)
    a.set_title("current: estimate vs truth")
    _plan_view(ax[3, 0], run, baseline)
    a = ax[3, 1]
    a.plot(t, np.degrees(np.unwrap(tr.psi)) if tr.psi else [])
    a.set_ylabel("deg from north")
    a.set_xlabel("t (s)")
    a.set_title("heading")
    for a in ax.ravel():
        a.grid(True, alpha=0.3)
    fig.suptitle(f"SIL run '{run.scenario}'")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def abort_reason(s: dict) -> str | None:
    """Why a summary's run aborted (the firmware's reason; ABORT is never left), None if it did not."""
    if not s.get("aborted"):
        return None
    why = [e["reason"] for e in s.get("transitions") or [] if e.get("to") == "ABORT"]
    return why[-1] if why else "unknown"


def _abort(s: dict) -> str:
    why = abort_reason(s)
    return "no abort" if why is None else f"ABORTED ({why})"


def table(s: dict, out_dir: str) -> str:
    def fmt(r):
        return "-" if r is None or r.get("range_m") is None else f"{r['range_m']:8.1f} m  {r['time_s']:7.0f} s"
    what = "PIL (Cortex-M flight image under QEMU)" if s.get("target") == "qemu" else "SIL"
    lines = ["", f"  gliderguide {what}: {out_dir}", "  " + "-" * 58,
             f"  firmware ({s['guidance']:7s})   {fmt(s)}",
             f"  (L/D)max baseline    {fmt(s.get('baseline'))}",
             f"  offline optimum      {fmt(s.get('optimum'))}   (point mass, instant C_L)",
             f"  achievable optimum   {fmt(s.get('achievable'))}   (pitch dynamics, servo limits)"]
    if s.get("gain_percent_vs_baseline") is not None:
        lines.append(f"  range gain vs baseline {s['gain_percent_vs_baseline']:+.1f} %, "
                     f"{100 * s['fraction_of_optimum']:.1f} % of the optimum"
                     + (f", {100 * s['gain_captured']:.0f} % of its gain captured" if s.get("gain_captured") is not None else ""))
    if s.get("fraction_of_achievable") is not None:
        lines.append(f"  {100 * s['fraction_of_achievable']:.1f} % of the achievable optimum"
                     + (f", {100 * s['gain_captured_of_achievable']:.0f} % of its gain captured"
                        if s.get("gain_captured_of_achievable") is not None else ""))
    stall_margin = 100 * (1 - s["max_alpha"] / s["alpha_stall"]) if s.get("alpha_stall") else None
    lines.append(f"  pull-up: max |alpha| {math.degrees(s['max_alpha']):.1f} deg"
                 + (f" ({stall_margin:.0f} % below stall)" if stall_margin is not None else "")
                 + f", {'STALLED' if s['stalled'] else 'no stall'}, {_abort(s)}, "
                 f"{'surfaced' if s['surfaced'] else 'did not surface'}"
                 + (f", drop weight released at {s['weight_dropped_at_s']:.0f} s" if s.get("weight_dropped_at_s") is not None
                    else ""))
    e = s.get("energy")
    if e:
        lines.append(f"  energy {e['total_Wh']:.2f} Wh (pump {e['pump_Wh']:.2f}, mass shifter {e['mass_shifter_Wh']:.2f}, "
                     f"hotel {e['hotel_Wh']:.2f})" + (f", {e['m_per_Wh']:.0f} m/Wh" if e.get("m_per_Wh") else "")
                     + (f", {len(e['per_dive_Wh'])} dives" if len(e["per_dive_Wh"]) > 1 else ""))
    if s.get("ended") not in (None, "mission over"):
        lines.append(f"  RUN CUT OFF by the {s['ended']}: the mission was not over")
    lines.append(f"  speed factor {s['speed_factor']:.0f}x ({s['sim_time_s']:.0f} s simulated in {s['wall_time_s']:.1f} s)")
    lines.append(f"  files: {out_dir}/summary.json, trajectory.png, run.lcmlog, can.log")
    return "\n".join(lines) + "\n"
