"""Host-tool performance figures (printed, never asserted). Run by `make bench`."""
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
from common import report  # noqa: E402

from glider_tools.codegen import polar_table_hpp
from glider_tools.glide import Current
from glider_tools.optimal import solve_optimal
from glider_tools.polar import polar_optimum
from glider_tools.vehicle import load_vehicle


def best_of(fn, repeat: int, number: int = 1) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - t0) / number)
    return min(times)


def main() -> None:
    v = load_vehicle()
    currents = [(-0.3, 0.05), (-0.1, -0.05), (0.0, 0.0), (0.15, 0.1)]
    per = [best_of(lambda: polar_optimum(v, u, w), 5, 200) for u, w in currents]
    report("exact polar optimum (one current)", statistics.median(per) * 1e6, "us")
    report("whole table generation (grid search + header)", best_of(lambda: polar_table_hpp(v), 3), "s",
           goal="< 5 s")
    t0 = time.perf_counter()
    r = solve_optimal(v, Current.uniform(-0.2), 100.0, "steady")
    report("one collocation solve, build + IPOPT (u_c=-0.2, 80 intervals)", time.perf_counter() - t0, "s")
    report("  of which IPOPT", r.solve_s, "s", extra=f"{r.iterations} iterations")
    from glider_tools.pullup import PullupProblem, solve
    from glider_tools.pullup_flyable import solve_schedule_set
    t0 = time.perf_counter()
    ind, direct = solve(PullupProblem(v, 30.0, 1.0, 1.0))
    report("one point-mass pull-up solve (direct + TPBVP, t_f = 30 s)", time.perf_counter() - t0, "s",
           extra=f"TPBVP alone {ind.solve_s:.3f} s")
    t0 = time.perf_counter()
    scheds = solve_schedule_set(v)
    report(f"flyable schedule set ({len(scheds)} rigid-body solves, 2 processes)", time.perf_counter() - t0, "s",
           goal="< 30 s")
    import tempfile
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "telemetry"))
    from conftest import write_dive  # the tests' synthetic dive log
    from glider_tools.telemetry.logs import read_log
    with tempfile.TemporaryDirectory() as d:
        path = write_dive(Path(d) / "dive.lcmlog", steps=20000)
        t0 = time.perf_counter()
        tables = read_log(path)
        dt = time.perf_counter() - t0
    report("LCM log decode (TRUTH, GUIDANCE, CAN0 through the DBC)", tables.events / dt, "msg/s",
           extra=f"{tables.events} events")


if __name__ == "__main__":
    main()
