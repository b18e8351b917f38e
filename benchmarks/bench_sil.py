"""SIL speed: sim seconds per wall second of the default mission, and where the wall time goes,
with the plant and the firmware on one CPU (cpu="auto", the default: glider_sil/cpu_pair.py) and
placed by the kernel (cpu="none", how every run flew before). Runs inside the private network
namespace (make bench does this)."""
import os
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, os.path.dirname(__file__))
from common import report  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
RUNS = 5


def main() -> None:
    from glider_sil.netns import netns_ready
    from glider_sil.runner import run
    from glider_sil.scenario import load_scenario
    if not netns_ready():
        sys.exit("bench_sil: run inside scripts/netns.sh (make bench does)")
    subprocess.run(["make", "-s", "firmware"], cwd=REPO, check=True, capture_output=True)
    sc = load_scenario("default.toml")
    by_cpu = {"none": [], "auto": []}
    for _ in range(RUNS):  # the machine is noisy (a VM): interleaved, the median of a few, and their spread
        for cpu, runs in by_cpu.items():
            with tempfile.TemporaryDirectory() as d:
                runs.append(run(sc, d, cpu=cpu))
    for cpu, runs in by_cpu.items():
        runs.sort(key=lambda x: x.speed_factor)
        r = runs[len(runs) // 2]
        where = "on one CPU (cpu=auto, default)" if cpu == "auto" else "placed by the kernel (cpu=none)"
        report(f"SIL speed factor, default mission, {where}, median", r.speed_factor, "x",
               goal=">= 300x (team 1000x)",
               extra=f"{r.sim_time:.0f} s simulated in {r.wall_time:.1f} s, {r.steps} steps; "
                     f"{RUNS} runs {runs[0].speed_factor:.0f}-{runs[-1].speed_factor:.0f}x")
    runs = by_cpu["auto"]
    r = runs[len(runs) // 2]
    per = 1e6 / r.steps
    what = {"bus": "bus (LCM batch send/receive incl. waiting for the firmware)",
            "codec": "codec (DBC encode/decode, CRC, counters)", "plant": "plant (RK4, actuators)",
            "firmware": "firmware step() itself (as it reports)",
            "record": "record (truth, trace, logs)"}
    for part, secs in r.wall_split.items():
        report(f"  per step: {what[part]}", secs * per, "us")
    other = r.wall_time - sum(v for k, v in r.wall_split.items() if k != "firmware")
    report("  per step: the rest (loop, sensors, faults)", other * per, "us")


if __name__ == "__main__":
    main()
