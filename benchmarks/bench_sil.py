"""SIL speed: sim seconds per wall second of the default mission, and where the wall time goes.
Runs inside the private network namespace (make bench does this)."""
import os
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, os.path.dirname(__file__))
from common import report  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


def main() -> None:
    from glider_sil.runner import netns_ready, run
    from glider_sil.scenario import load_scenario
    if not netns_ready():
        sys.exit("bench_sil: run inside scripts/netns.sh (make bench does)")
    subprocess.run(["make", "-s", "firmware"], cwd=REPO, check=True, capture_output=True)
    sc = load_scenario("default.toml")
    with tempfile.TemporaryDirectory() as d:
        r = run(sc, d)
    report("SIL speed factor, default mission (lockstep, LCM)", r.speed_factor, "x", goal=">= 300x (team 1000x)",
           extra=f"{r.sim_time:.0f} s simulated in {r.wall_time:.1f} s, {r.steps} steps")
    per = 1e6 / r.steps
    what = {"bus": "bus (LCM batch send/receive incl. waiting for the firmware)",
            "codec": "codec (DBC encode/decode, CRC, counters)", "plant": "plant (RK4, actuators)",
            "firmware": "firmware step() itself (as it reports)",
            "record": "record (truth, trace, logs; overlaps the firmware's turn)"}
    for part, secs in r.wall_split.items():
        report(f"  per step: {what[part]}", secs * per, "us")
    other = r.wall_time - sum(v for k, v in r.wall_split.items() if k != "firmware")
    report("  per step: the rest (loop, sensors, faults)", other * per, "us")


if __name__ == "__main__":
    main()
