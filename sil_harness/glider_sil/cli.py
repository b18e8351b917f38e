"""`glider-sil`: run SIL missions. LCM uses UDP multicast: run inside a private network
namespace (scripts/netns.sh, as `make sil` does) so nothing leaves the machine.

Exit codes: 0 ok (`faults`: every case passes, 1 when one does not), 2 bad input (scenario,
campaign, firmware binary), 3 the run failed (firmware crash or hang: the message says which, the
logs so far are kept; `campaign`: a member has no record), 130 stopped by SIGINT or SIGTERM (the
firmware is stopped too and the logs so far are kept)."""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from glider_tools.vehicle import DEFAULT_VEHICLE, REPO_ROOT, VehicleError, load_vehicle


COMPARE = ("full", "optimum", "none")  # full: the (L/D)max baseline run and both optima; optimum: the optima only


def _cpu(text: str) -> str | int:
    """--cpu: auto, none, or a CPU number."""
    if text in ("auto", "none"):
        return text
    import os
    allowed = sorted(os.sched_getaffinity(0))
    try:
        cpu = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"auto, none or a CPU number, not {text!r}") from None
    if cpu not in allowed:
        raise argparse.ArgumentTypeError(f"CPU {cpu} is not one this process may run on ({allowed})")
    return cpu


def _run_one(path, out, guidance, compare, lcm_url, target="host", optimum_cache=None, cpu="auto"):
    from . import report
    from .estimator_report import estimator_errors
    from .optimum_cache import cached
    from .runner import run
    from .scenario import load_scenario, plant_vehicle
    sc = load_scenario(path)
    out = Path(out or REPO_ROOT / "runs" / f"{sc.name}-{time.strftime('%Y%m%d-%H%M%S')}")
    main = run(sc, out, guidance=guidance, lcm_url=lcm_url, target=target, cpu=cpu)
    baseline = optimum = achievable = None
    v = plant_vehicle(sc)
    if compare == "full":
        baseline = run(sc, out / "baseline", guidance="ldmax", lcm_url=lcm_url, cpu=cpu)  # on the host build
    if compare in ("full", "optimum"):
        optimum = cached("offline", report.offline_optimum, sc, v, optimum_cache)
        if sc.initial != "surface_rest":
            achievable = cached("achievable", report.achievable_optimum, sc, v, optimum_cache)
    s = report.summary(main, baseline, optimum, achievable)
    s["alpha_stall"] = v.alpha_stall
    file = load_vehicle(DEFAULT_VEHICLE)  # the firmware's tables' vehicle: its shape is what a fit moves
    s["estimator"] = estimator_errors(out / "run.lcmlog", v.C_D0, sc.ballast_offset, sc.trim_offset,
                                      true_K=v.K, true_lift_scale=v.C_L_alpha / file.C_L_alpha)
    report.write_summary(out / "summary.json", s)
    report.plot(out / "trajectory.png", main, v, baseline, optimum, achievable)
    return s, str(out)


def _campaign(args) -> int:
    from .campaign.execute import run_campaign
    from .campaign.report import write_report
    from .campaign.spec import load_campaign
    c = load_campaign(args.campaign)
    res = run_campaign(c, args.out, workers=args.workers, scheduler=args.scheduler,
                       retry_failed=args.retry_failed, progress=not args.json)
    report = write_report(c, args.out)
    if args.json:
        print(json.dumps(res))
    else:
        print(f"campaign {c.name}: {res['completed']} of {res['members']} members completed, {res['failed']} not, "
              f"in {res['wall_time_s']:.0f} s; {report}")
    return 0 if res["completed"] + res["failed"] == res["members"] else 3


def _faults(args) -> int:
    from .campaign.execute import run_campaign
    from .campaign.faults import fault_campaign, write_fault_report
    c = fault_campaign(quick=args.quick)
    run_campaign(c, args.out, workers=args.workers, scheduler=args.scheduler, progress=not args.json)
    rows = write_fault_report(c, Path(args.out))
    failed = [r["case"] for r in rows if not r["pass"]]
    if args.json:
        print(json.dumps({"cases": len(rows), "passed": len(rows) - len(failed), "failed": failed, "out": args.out}))
    else:
        print(f"faults: {len(rows) - len(failed)} of {len(rows)} cases pass"
              + (f"; not: {', '.join(failed)}" if failed else "") + f"; {Path(args.out) / 'faults.md'}")
    return 1 if failed else 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="glider-sil", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run one scenario")
    r.add_argument("scenario")
    r.add_argument("--out", help="run folder (default runs/NAME-TIME)")
    r.add_argument("--json", action="store_true", help="print the summary as JSON")
    r.add_argument("--guidance", choices=("optimal", "ldmax"), help="override the scenario's guidance")
    r.add_argument("--compare", choices=COMPARE, default="full",
                   help="what the run is judged against: full (the (L/D)max baseline run, the offline and the "
                        "achievable optimum; default), optimum (the two optima only), none")
    r.add_argument("--no-compare", action="store_const", const="none", dest="compare", help="the same as --compare none")
    r.add_argument("--optimum-cache", metavar="DIR",
                   help="read and keep the optima in DIR (runs that share vehicle, current and start solve them once)")
    r.add_argument("--lcm-url", help="LCM URL (default LCM_DEFAULT_URL or udpm)")
    r.add_argument("--target", choices=("host", "qemu"), default="host",
                   help="qemu: processor in the loop, the Cortex-M flight image under QEMU over SLCAN "
                        "(given the scenario's mission over the bus, as the host build is; the baseline still flies on "
                        "the host build)")
    r.add_argument("--cpu", type=_cpu, default="auto",
                   help="where the plant and the firmware fly, together: auto (a CPU no other run holds, the "
                        "idlest first; default), none (the kernel places them), or a CPU number. Speed only: "
                        "the results are the same")
    w = sub.add_parser("sweep", help="run several scenarios, then print a table")
    w.add_argument("scenarios", nargs="+")
    w.add_argument("--out", help="parent folder of the run folders")
    w.add_argument("--lcm-url")
    w.add_argument("--optimum-cache", metavar="DIR",
                   help="read and keep the optima in DIR (scenarios that share vehicle, current and start solve them once)")
    c = sub.add_parser("campaign", help="fly a campaign's members on Dask (a LocalCluster, or --scheduler)")
    c.add_argument("campaign", help="campaign file (sil_harness/campaigns/*.toml)")
    c.add_argument("--out", required=True, help="campaign folder: members/, results/, runs/, report.md (resumes)")
    c.add_argument("--workers", type=int, help="LocalCluster worker processes (default: one per core)")
    c.add_argument("--scheduler", help="an existing Dask scheduler, tcp://HOST:PORT, instead of a LocalCluster")
    c.add_argument("--retry-failed", action="store_true", help="fly again the members whose record is not completed")
    c.add_argument("--json", action="store_true", help="print {members, completed, failed, wall_time_s, out}")
    f = sub.add_parser("faults", help="fly the fault library (sil_harness/faults/library.toml) and judge each case: "
                                      "OUT/faults.md and faults.json; exit 1 when a case does not pass")
    f.add_argument("--out", required=True, help="campaign folder (resumes)")
    f.add_argument("--quick", action="store_true", help="only the cases marked quick")
    f.add_argument("--workers", type=int, help="LocalCluster worker processes (default: one per core)")
    f.add_argument("--scheduler", help="an existing Dask scheduler, tcp://HOST:PORT")
    f.add_argument("--json", action="store_true", help="print {cases, passed, failed, out}")
    args = p.parse_args(argv)
    if args.command in ("campaign", "faults") and args.workers is not None and not 1 <= args.workers <= 1024:
        p.error(f"--workers must be in [1, 1024], got {args.workers}")
    from . import stopping
    from glider_tools.lcm_open import LcmUrlError

    from .plant.currents import ScenarioError
    from .report import table
    from .result import SilError
    stopping.install()  # SIGINT, SIGTERM: stop at the next step, stop the firmware, keep the logs
    try:
        if args.command == "run":
            s, out = _run_one(args.scenario, args.out, args.guidance, args.compare, args.lcm_url, args.target,
                              args.optimum_cache, args.cpu)
            if args.json:
                keys = ("range_m", "time_s", "max_alpha", "stalled", "aborted", "mode_changes", "speed_factor",
                        "baseline", "optimum", "achievable")
                print(json.dumps({k: s.get(k) for k in keys} | {"out": out}))
            else:
                print(table(s, out))
            return 0
        if args.command == "campaign":
            return _campaign(args)
        if args.command == "faults":
            return _faults(args)
        from tqdm import tqdm
        rows = []
        for path in tqdm(args.scenarios, desc="scenarios", unit="run"):
            out = Path(args.out) / Path(path).stem if args.out else None
            rows.append((path, *_run_one(path, out, None, "full", args.lcm_url, optimum_cache=args.optimum_cache)))
        print(f"{'scenario':<28}{'range m':>9}{'baseline':>10}{'optimum':>9}{'achievable':>11}{'% opt':>7}"
              f"{'% gain':>8}{'% gain ach':>11}{'stall':>7}")
        def cell(x, width, digits, scale=1.0):  # "-" where there is no figure (no run, or no gain to share)
            return f"{'-':>{width}}" if x is None else f"{scale * x:{width}.{digits}f}"
        for path, s, _ in rows:
            b, o, a = s.get("baseline") or {}, s.get("optimum") or {}, s.get("achievable") or {}
            print(f"{Path(path).stem:<28}{cell(s['range_m'], 9, 1)}{cell(b.get('range_m'), 10, 1)}"
                  f"{cell(o.get('range_m'), 9, 1)}{cell(a.get('range_m'), 11, 1)}"
                  f"{cell(s.get('fraction_of_optimum'), 7, 1, 100)}{cell(s.get('gain_captured'), 8, 0, 100)}"
                  f"{cell(s.get('gain_captured_of_achievable'), 11, 0, 100)}{'yes' if s['stalled'] else 'no':>7}")
        return 0
    except (ScenarioError, VehicleError, LcmUrlError) as e:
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
