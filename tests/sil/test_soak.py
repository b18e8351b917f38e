"""The 100-dive soak (issue 11, slow: `make test-all`, about 8 minutes): more than 30 h of sim
time, across 16 wraps of the frames' 16-bit step counter, in one lockstep run of the firmware."""
import statistics

import pytest

from glider_sil.runner import run
from glider_sil.scenario import load_scenario
from glider_tools.telemetry.logs import read_log


@pytest.mark.slow
def test_a_100_dive_mission_runs_30_hours_without_drift_or_a_break(firmware, tmp_path):
    sc = load_scenario("soak_100_dives.toml")
    r = run(sc, tmp_path)
    assert r.ended == "mission over" and r.sim_time > 30 * 3600
    assert r.steps > 16 * 65536  # every counter of the frames wrapped, the step's 16 bits 16 times
    assert len(r.dives) == 100 and all(d["range_m"] is not None for d in r.dives)
    assert not r.stalled and not r.aborted and r.surfaced
    # the lockstep never broke or lost a frame, on either side
    assert r.plant_rx["retransmits"] == 0
    assert sum(v for k, v in r.plant_rx.items() if k not in ("ok", "retransmits")) == 0
    assert sum(v for k, v in r.firmware_rx.items() if k != "ok") == 0
    assert r.firmware_rx["ok"] == r.plant_tx["frames"]
    assert r.command_audit["non_finite"] == 0 and r.command_audit["out_of_limits"] == 0
    # no drift: dives 2-100 all leave from rest in the same current; their ranges stay within
    # 1 % of their median, and the last ten are as long as the first ten (within 0.5 %)
    ranges = [d["range_m"] for d in r.dives[1:]]
    med = statistics.median(ranges)
    assert max(abs(x - med) for x in ranges) < 0.01 * med, (min(ranges), max(ranges))
    assert abs(statistics.mean(ranges[-10:]) - statistics.mean(ranges[:10])) < 0.005 * med
    # ... and the current estimate is as good at the end as at the start (glides only)
    tr = r.trace
    err = [(t, abs(e - u)) for t, e, u, m in zip(tr.t, tr.u_c_est, tr.u_c, tr.mode) if m in ("GLIDE_DOWN", "GLIDE_UP")]
    span = r.sim_time / 10
    first = statistics.mean(e for t, e in err if t < span)
    last = statistics.mean(e for t, e in err if t > r.sim_time - span)
    print(f"soak: {r.sim_time / 3600:.1f} h in {r.wall_time:.0f} s, {r.steps} steps, dives 2-100 {min(ranges):.2f}-"
          f"{max(ranges):.2f} m (median {med:.2f}), |u_c error| first tenth {1000 * first:.1f} mm/s, last {1000 * last:.1f}")
    assert last < first + 0.005, (first, last)
    # the logs read back whole: one TRUTH and one GUIDANCE message per step
    log = read_log(tmp_path / "run.lcmlog", {"TRUTH", "GUIDANCE"})
    assert len(log.rows["TRUTH"]) == r.steps and abs(len(log.rows["GUIDANCE"]) - r.steps) <= 1
    received = sum(v for k, v in r.plant_rx.items() if k not in ("gap", "malformed_datagrams", "retransmits"))
    assert sum(1 for _ in (tmp_path / "can.log").open()) == r.plant_tx["frames"] + received
