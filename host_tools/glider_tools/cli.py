"""`glider-tools`: the host tools' command line. Every command takes --vehicle and --json.

Exit codes: 0 ok, 2 bad input (vehicle file, arguments, infeasible request), with one clear
message on stderr.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from .vehicle import DEFAULT_VEHICLE, VehicleError, load_vehicle


def _print(result: dict, as_json: bool) -> None:
    if as_json:
        print(json.dumps(result))
    else:
        for k, v in result.items():
            print(f"{k:>18}: {v:.6g}" if isinstance(v, float) else f"{k:>18}: {v}")


def cmd_polar(args, v) -> dict:
    from .polar import polar_optimum
    o = polar_optimum(v, args.uc, args.wc)
    return {k: getattr(o, k) for k in ("C_L", "alpha", "V", "gamma", "V_r", "gamma_r",
                                       "range_per_depth", "at_C_L_limit")}


def cmd_range(args, v) -> dict:
    from .glide import Current, glide_steady, glide_transient
    if args.uc_surface is not None or args.uc_bottom is not None:
        if args.uc_surface is None or args.uc_bottom is None:
            raise ValueError("a linear profile needs both --uc-surface and --uc-bottom")
        current = Current(args.uc_surface, args.uc_bottom, args.depth, args.wc)
    else:
        current = Current.uniform(args.uc, args.wc)
    if args.strategy == "optimal":
        from .optimal import solve_optimal
        return solve_optimal(v, current, args.depth, args.terminal, args.v0, args.gamma0).as_dict()
    if args.strategy == "achievable":
        from .optimal_rigid import solve_optimal_rigid
        r = solve_optimal_rigid(v, current, args.depth, args.v0, args.gamma0)
        return r.as_dict() | {"servo_limited": r.servo_limited, "horizon_s": r.horizon_s}
    if args.steady:
        return glide_steady(v, args.strategy, current, args.depth).as_dict()
    return glide_transient(v, args.strategy, current, args.depth, args.v0, args.gamma0).as_dict()


def cmd_singular(args, v) -> dict:
    from .singular import report
    return report(v, args.uc, args.wc)


def cmd_pullup(args, v) -> dict:
    if args.flyable:
        from .pullup_flyable import solve_flyable
        sched = solve_flyable(v, args.tf, args.r_alpha, args.r_u)
        result = sched.summary()
        series = {"t": sched.t, "V": sched.states[:, 0], "gamma": sched.states[:, 1], "W_m": sched.states[:, 4],
                  "alpha": sched.alpha, "U": sched.U, "theta": sched.states[:, 2], "r1x": sched.states[:, 5]}
    else:
        from .pullup import PullupProblem, solve
        sol, direct = solve(PullupProblem(v, args.tf, args.r_alpha, args.r_u))
        result = sol.summary()
        result.update({"J_direct": direct.J, "bc_residual": sol.bc_residual,
                       "H_spread": float(sol.H.max() - sol.H.min()), "second_order_margin": sol.second_order_margin})
        series = {"t": sol.t, "V": sol.V, "gamma": sol.gamma, "W_m": sol.W_m, "alpha": sol.alpha, "U": sol.U}
    if args.plot:
        from .plots import plot_pullup
        plot_pullup(series, args.plot, title=f"pull-up t_f = {args.tf:g} s, R_U/R_alpha = {args.r_u / args.r_alpha:g}"
                    + (" (flyable)" if args.flyable else " (point mass)"))
        result["plot"] = args.plot
    return result


def cmd_tables(args, v) -> dict:
    from pathlib import Path

    from .codegen import GENERATED_DIR, LCM_PY_DIR, write_generated, write_lcm_types
    written = write_generated(v, args.out)
    out = Path(args.out) if args.out else GENERATED_DIR
    written += write_lcm_types(out / "lcm", Path(args.out) / "py" if args.out else LCM_PY_DIR)
    return {"written": [str(p) for p in written]}


def cmd_priors(args) -> dict:
    from .telemetry.priors import priors_from, priors_toml, read_frames
    r = priors_from(read_frames(args.log), args.at, args.widen_drag, args.widen_ballast, source=args.log)
    if args.out:
        Path(args.out).write_text(priors_toml(r, args.log, args.widen_drag, args.widen_ballast))
        r["out"] = args.out
    return r


def cmd_telemetry(args, v) -> dict:
    from .telemetry import logs
    sub = args.tcommand
    if sub == "record":
        n = logs.record(args.out, args.lcm_url, args.duration)
        return {"recorded": n, "log": args.out}
    if sub == "can-decode":
        from .telemetry.can_decode import decode
        return decode(args.log, args.dbc, args.csv)
    if sub == "priors":
        return cmd_priors(args)
    if sub == "watch":
        from .telemetry.watch import watch
        return {"updates": watch(args.lcm_url, args.duration)}
    if sub == "mavlink":
        from .telemetry.mavlink_bridge import check_endpoint
        check_endpoint(args.to)
        if not (args.speed > 0) or not (args.max_rate > 0) or not args.linger >= 0:
            raise ValueError("--speed and --max-rate must be positive, --linger zero or more")
    if sub == "mavlink" and args.live:
        from .telemetry.mavlink_bridge import live
        return live(args.to, args.lcm_url, args.duration, vehicle=args.vehicle, max_rate=args.max_rate)
    if not args.log:
        raise ValueError(f"telemetry {sub} needs a log file (or --live for mavlink)")
    tables = logs.read_log(args.log)
    if tables.error:
        print(f"glider-tools: warning: {tables.error} (kept what was read)", file=sys.stderr)
    for ch, n in tables.unknown.items():
        print(f"glider-tools: warning: {n} events on unknown channel {ch} (not decoded)", file=sys.stderr)
    if sub == "summary":
        return logs.summary(tables, args.target_depth)
    if sub == "csv":
        return {"written": [str(p) for p in logs.write_csv(tables, args.out)]}
    if sub == "plot":
        from .telemetry.plots import plot_log
        return {"written": [str(p) for p in plot_log(tables, args.out, v)]}
    if sub == "mavlink":
        from .telemetry.mavlink_bridge import replay
        return replay(tables, args.to, args.speed, vehicle=args.vehicle, linger_s=args.linger, max_rate=args.max_rate)
    raise ValueError(f"unknown telemetry command {sub}")


def build_parser() -> argparse.ArgumentParser:
    from .glide import SEED_GAMMA0, SEED_V0
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--vehicle", default=str(DEFAULT_VEHICLE), help="vehicle TOML file")
    common.add_argument("--json", action="store_true", help="print one JSON object")
    p = argparse.ArgumentParser(prog="glider-tools", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)

    sp = sub.add_parser("polar", parents=[common], help="exact polar-tangent optimum")
    sp.add_argument("--uc", type=float, default=0.0, help="horizontal current, m/s (tail > 0)")
    sp.add_argument("--wc", type=float, default=0.0, help="vertical current, m/s (downdraft > 0)")
    sp.set_defaults(run=cmd_polar)

    sp = sub.add_parser("range", parents=[common], help="range and time to a depth")
    sp.add_argument("--strategy", choices=("polar", "fit", "ldmax", "optimal", "achievable"), default="polar",
                    help="achievable: the optimum with pitch dynamics and the moving-mass servo (uniform currents)")
    sp.add_argument("--uc", type=float, default=0.0, help="uniform horizontal current, m/s")
    sp.add_argument("--wc", type=float, default=0.0, help="vertical current, m/s")
    sp.add_argument("--uc-surface", type=float, help="linear profile: current at the surface, m/s")
    sp.add_argument("--uc-bottom", type=float, help="linear profile: current at --depth, m/s")
    sp.add_argument("--depth", type=float, default=100.0, help="target depth, m")
    sp.add_argument("--terminal", choices=("free", "steady"), default="steady",
                    help="end condition of --strategy optimal")
    sp.add_argument("--steady", action="store_true", help="steady-flight figure, no transient")
    sp.add_argument("--v0", type=float, default=SEED_V0, help="initial inertial speed, m/s")
    sp.add_argument("--gamma0", type=float, default=SEED_GAMMA0, help="initial inertial glide angle, rad")
    sp.set_defaults(run=cmd_range)

    sp = sub.add_parser("singular", parents=[common], help="singular-arc equilibrium, limits, eigenvalues")
    sp.add_argument("--uc", type=float, default=0.0, help="horizontal current, m/s")
    sp.add_argument("--wc", type=float, default=0.0, help="vertical current, m/s")
    sp.set_defaults(run=cmd_singular)

    sp = sub.add_parser("pullup", parents=[common], help="dive-to-climb pull-up (chapter 4)")
    sp.add_argument("--tf", type=float, default=30.0, help="manoeuvre time, s")
    sp.add_argument("--r-alpha", type=float, default=1.0, help="angle-of-attack weight R_alpha")
    sp.add_argument("--r-u", type=float, default=1.0, help="pump-rate weight R_U")
    sp.add_argument("--flyable", action="store_true", help="rigid-body model with the vehicle's limits")
    sp.add_argument("--plot", metavar="FILE.png", help="draw the control and state histories")
    sp.set_defaults(run=cmd_pullup)

    tp = sub.add_parser("telemetry", help="LCM logs, plots, MAVLink, CAN logs")
    tsub = tp.add_subparsers(dest="tcommand", required=True)
    t = tsub.add_parser("record", parents=[common], help="record every LCM channel until Ctrl-C")
    t.add_argument("out", help="OUT.lcmlog")
    t.add_argument("--duration", type=float, help="stop after this many seconds")
    t.add_argument("--lcm-url")
    for name, helptext in (("summary", "the dive's figures"), ("csv", "one tidy CSV per channel"),
                           ("plot", "PNG plots of a recorded dive")):
        t = tsub.add_parser(name, parents=[common], help=helptext)
        t.add_argument("log")
        if name == "summary":
            t.add_argument("--target-depth", type=float, help="dive-leg depth, m (default: the deepest point)")
        else:
            t.add_argument("--out", required=True, help="output folder")
    t = tsub.add_parser("mavlink", parents=[common], help="stream MAVLink 2 from a log or live LCM")
    t.add_argument("--log")
    t.add_argument("--live", action="store_true")
    t.add_argument("--to", default="udpout:127.0.0.1:14550")
    t.add_argument("--speed", type=float, default=1.0,
                   help="replay speed factor (inf: as fast as --max-rate lets a receiver keep up)")
    t.add_argument("--max-rate", type=float, default=2000.0, help="messages per wall second at most")
    t.add_argument("--linger", type=float, default=0.0, help="s to keep answering requests after the log ends")
    t.add_argument("--duration", type=float)
    t.add_argument("--lcm-url")
    t = tsub.add_parser("can-decode", parents=[common], help="decode a candump .log or .asc CAN log")
    t.add_argument("log")
    t.add_argument("--dbc", default=str(Path(__file__).resolve().parents[2] / "interfaces" / "glider.dbc"))
    t.add_argument("--csv", help="write the decoded signals here")
    t = tsub.add_parser("priors", parents=[common], help="the next mission's [priors] from a log's GUIDANCE_ID")
    t.add_argument("log", help="a CAN log (.log, .asc, .blf) or a SIL run's .lcmlog")
    t.add_argument("--out", help="write the [priors] table here (TOML)")
    t.add_argument("--at", type=float, help="the last frame at or before this log time, s (default: the last)")
    t.add_argument("--widen-drag", type=float, default=0.0,
                   help="added in quadrature to the drag sigma (a fraction of the file's C_D0): fouling since")
    t.add_argument("--widen-ballast", type=float, default=0.0,
                   help="added in quadrature to the ballast sigma, m^3: a re-ballast, another water since")
    t = tsub.add_parser("watch", parents=[common], help="live view in the terminal")
    t.add_argument("--duration", type=float)
    t.add_argument("--lcm-url")
    tp.set_defaults(run=cmd_telemetry)

    from .field.commands import add_parsers as add_field_parsers
    add_field_parsers(sub, common)

    sp = sub.add_parser("tables", parents=[common], help="write firmware/generated/ headers")
    sp.add_argument("--out", default=None, help="output folder (default firmware/generated)")
    sp.set_defaults(run=cmd_tables)
    return p


MAX_DEPTH_M = 6000.0  # the deepest-rated gliders (Deepglider); beyond it a range solve runs for minutes


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    if not hasattr(args, "vehicle"):
        args.vehicle = str(DEFAULT_VEHICLE)
    for name in ("uc", "wc", "depth", "v0", "gamma0", "uc_surface", "uc_bottom", "tf", "r_alpha", "r_u", "mass",
                 "compressibility", "min_depth"):
        val = getattr(args, name, None)
        if val is not None and not math.isfinite(val):
            print(f"glider-tools: --{name.replace('_', '-')} must be finite, got {val}", file=sys.stderr)
            return 2
    depth = getattr(args, "depth", None)
    if depth is not None and not 0 < depth <= MAX_DEPTH_M:
        print(f"glider-tools: --depth must be positive and at most {MAX_DEPTH_M:g} m, got {depth:g}", file=sys.stderr)
        return 2
    try:
        v = load_vehicle(args.vehicle)
        result = args.run(args, v)
    except (VehicleError, ValueError, RuntimeError, OSError) as e:  # InfeasibleGlide, LogError are ValueErrors
        print(f"glider-tools: {e}", file=sys.stderr)
        return 2
    _print(result, args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
