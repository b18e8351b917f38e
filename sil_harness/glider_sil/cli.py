"""`glider-sil`: run SIL missions. LCM uses UDP multicast: run inside a private network
namespace (scripts/netns.sh, as `make sil` does) so nothing leaves the machine.

Exit codes: 0 ok, 2 bad input (scenario, firmware binary), 3 the run failed (firmware crash or
hang: the message says which, the logs so far are kept), 130 stopped by SIGINT or SIGTERM (the
firmware is stopped too and the logs so far are kept)."""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from glider_tools.vehicle import REPO_ROOT, VehicleError, load_vehicle


def _run_one(path, out, guidance, compare, lcm_url, target="host"):
    from . import report
    from .estimator_report import estimator_errors
    from .runner import run
    from .scenario import load_scenario, plant_vehicle
    sc = load_scenario(path)
    out = Path(out or REPO_ROOT / "runs" / f"{sc.name}-{time.strftime('%Y%m%d-%H%M%S')}")
    main = run(sc, out, guidance=guidance, lcm_url=lcm_url, target=target)
    baseline = optimum = achievable = None
    v = plant_vehicle(sc)
    if compare:
        baseline = run(sc, out / "baseline", guidance="ldmax", lcm_url=lcm_url)  # on the host build
        optimum = report.offline_optimum(sc, v)
        if sc.initial != "surface_rest":
            achievable = report.achievable_optimum(sc, v)
    s = report.summary(main, baseline, optimum, achievable)
    s["alpha_stall"] = v.alpha_stall
    s["estimator"] = estimator_errors(out / "run.lcmlog", v.C_D0)
    report.write_summary(out / "summary.json", s)
    report.plot(out / "trajectory.png", main, v, baseline, optimum, achievable)
    return s, str(out)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="glider-sil", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run one scenario")
    r.add_argument("scenario")
    r.add_argument("--out", help="run folder (default runs/NAME-TIME)")
    r.add_argument("--json", action="store_true", help="print the summary as JSON")
    r.add_argument("--guidance", choices=("optimal", "ldmax"), help="override the scenario's guidance")
    r.add_argument("--no-compare", action="store_true", help="skip the (L/D)max baseline and the offline optimum")
    r.add_argument("--lcm-url", help="LCM URL (default LCM_DEFAULT_URL or udpm)")
    r.add_argument("--target", choices=("host", "qemu"), default="host",
                   help="qemu: processor in the loop, the Cortex-M flight image under QEMU over SLCAN "
                        "(its built-in mission; the baseline still flies on the host build)")
    w = sub.add_parser("sweep", help="run several scenarios, then print a table")
    w.add_argument("scenarios", nargs="+")
    w.add_argument("--out", help="parent folder of the run folders")
    w.add_argument("--lcm-url")
    args = p.parse_args(argv)
    from . import stopping
    from .plant.currents import ScenarioError
    from .report import table
    from .result import SilError
    stopping.install()  # SIGINT, SIGTERM: stop at the next step, stop the firmware, keep the logs
    try:
        if args.command == "run":
            s, out = _run_one(args.scenario, args.out, args.guidance, not args.no_compare, args.lcm_url, args.target)
            if args.json:
                keys = ("range_m", "time_s", "max_alpha", "stalled", "aborted", "mode_changes", "speed_factor",
                        "baseline", "optimum", "achievable")
                print(json.dumps({k: s.get(k) for k in keys} | {"out": out}))
            else:
                print(table(s, out))
            return 0
        from tqdm import tqdm
        rows = []
        for path in tqdm(args.scenarios, desc="scenarios", unit="run"):
            out = Path(args.out) / Path(path).stem if args.out else None
            rows.append((path, *_run_one(path, out, None, True, args.lcm_url)))
        print(f"{'scenario':<28}{'range m':>9}{'baseline':>10}{'optimum':>9}{'achievable':>11}{'% opt':>7}"
              f"{'% gain':>8}{'% gain ach':>11}{'stall':>7}")
        nan = float("nan")
        for path, s, _ in rows:
            b, o, a = s.get("baseline") or {}, s.get("optimum") or {}, s.get("achievable") or {}
            print(f"{Path(path).stem:<28}{s['range_m'] or nan:9.1f}{b.get('range_m') or nan:10.1f}"
                  f"{o.get('range_m') or nan:9.1f}{a.get('range_m') or nan:11.1f}"
                  f"{100 * (s.get('fraction_of_optimum') or nan):7.1f}{100 * (s.get('gain_captured') or nan):8.0f}"
                  f"{100 * (s.get('gain_captured_of_achievable') or nan):11.0f}{'yes' if s['stalled'] else 'no':>7}")
        return 0
    except (ScenarioError, VehicleError) as e:
        print(f"glider-sil: {e}", file=sys.stderr)
        return 2
    except SilError as e:
        print(f"glider-sil: run failed: {e}", file=sys.stderr)
        return 3
    except KeyboardInterrupt as e:
        print(f"glider-sil: stopped by {str(e) or 'SIGINT'}; the firmware was stopped, the logs so far are kept",
              file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
