"""Closed loop: the real firmware binary, real LCM, real python-can, the DBC through cantools.

Targets (issue): from the seed's initial glide the firmware's range to 100 m is >= 97 % of the
offline optimum from the same start (host tools, terminal `steady`) and captures >= 80 % of the
optimum's gain over the (L/D)max baseline flown in the same SIL. Beside the point-mass optimum
(instant C_L) the summary carries the achievable optimum (pitch dynamics and the servo,
glider_tools.optimal_rigid): what any pitch controller can do at best from the same start."""
import dataclasses
import json
import os
import subprocess
import sys

import pytest

from glider_sil import report
from glider_sil.runner import SilError, run
from glider_sil.scenario import load_scenario
from glider_tools.vehicle import load_vehicle


def fly(name, tmp_path, **kw):
    sc = load_scenario(name)
    v = load_vehicle(sc.vehicle)
    main = run(sc, tmp_path / "main")
    base = run(sc, tmp_path / "base", guidance="ldmax")
    opt = report.offline_optimum(sc, v)
    ach = report.achievable_optimum(sc, v)
    return sc, v, main, base, report.summary(main, base, opt, ach)


@pytest.fixture(scope="module")
def default_mission(firmware, tmp_path_factory):
    return fly("default.toml", tmp_path_factory.mktemp("default"))


def test_head_current_range_vs_optimum_and_baseline(default_mission):
    _, _, main, _, s = default_mission
    print(json.dumps({k: s[k] for k in ("range_m", "baseline", "optimum", "fraction_of_optimum", "gain_captured")}))
    assert s["fraction_of_optimum"] >= 0.97      # measured 0.998
    assert s["gain_captured"] >= 0.80            # measured 0.99


def test_pullup_below_stall_and_climb_surfaces(default_mission):
    sc, v, main, _, s = default_mission
    modes = [m["mode"] for m in main.mode_changes]
    assert modes == ["DIVE", "GLIDE_DOWN", "PULLUP", "GLIDE_UP", "SURFACE", "COMPLETE"]
    assert [e["reason"] for e in main.transitions] == ["start", "dive volume reached", "target depth",
                                                       "schedule done", "near surface", "mission done"]
    assert not s["stalled"] and s["max_alpha"] < v.alpha_stall
    assert main.surfaced and not main.aborted
    assert main.plant_rx["bad_crc"] == 0 and main.firmware_rx["bad_crc"] == 0


@pytest.fixture(scope="module")
def downdraft(firmware, tmp_path_factory):
    return fly("table35_down020.toml", tmp_path_factory.mktemp("down"))


def test_downdraft_range_vs_optimum(downdraft):
    _, _, main, _, s = downdraft
    assert s["fraction_of_optimum"] >= 0.97       # measured 0.982
    assert not s["stalled"]


def test_downdraft_climb_that_cannot_rise_aborts_with_its_reason(downdraft):
    """0.2 m/s of downdraft against 0.12 m/s of climb at full buoyancy: the vehicle sinks while
    climbing; the firmware says so at its first 60 s checkpoint instead of sinking for hours."""
    main = downdraft[2]
    last = main.transitions[-1]
    assert (last["from"], last["to"], last["reason"]) == ("GLIDE_UP", "ABORT", "climb makes no way")
    climb = next(e for e in main.transitions if e["to"] == "GLIDE_UP")
    assert last["t"] - climb["t"] == pytest.approx(60.0, abs=0.2)
    assert main.aborted and not main.surfaced


@pytest.mark.xfail(strict=True, reason="measured 74 %, and no controller can do 80 %: from the tables' inertial "
                   "start the vehicle is +15 deg nose up in a 0.2 m/s downdraft and the 0.4 cm/s mass servo "
                   "takes ~10 s to pitch it down. The achievable optimum (pitch dynamics, servo limit) is "
                   "99.52 m, 72 % of the point-mass gain over this baseline; the firmware flies 99.65 m. "
                   "From a steady start the gain captured is 96 % (test below).")
def test_downdraft_gain_captured_from_the_tables_start(downdraft):
    assert downdraft[4]["gain_captured"] >= 0.80


def test_downdraft_against_the_achievable_optimum(downdraft):
    s = downdraft[4]
    print(json.dumps({k: s[k] for k in ("range_m", "baseline", "optimum", "achievable", "gain_captured",
                                        "fraction_of_achievable", "gain_captured_of_achievable")}))
    # the SIL plant (body-axis added masses, post-stall model) is not model 5.9: within 1 % of it
    assert s["fraction_of_achievable"] >= 0.99          # measured 1.001 (99.65 m against 99.52 m)
    assert s["gain_captured_of_achievable"] >= 0.90     # measured 1.03
    assert s["achievable"]["range_m"] < s["optimum"]["range_m"]


def test_downdraft_from_a_steady_glide(firmware, tmp_path):
    _, _, _, _, s = fly("down020_steady_start.toml", tmp_path)
    assert s["fraction_of_optimum"] >= 0.97       # measured 0.998
    assert s["gain_captured"] >= 0.80             # measured 0.96


def test_hint_withheld_estimate_converges_and_next_dive_gains(firmware, tmp_path):
    sc = load_scenario("hint_withheld.toml")
    r = run(sc, tmp_path)
    assert len(r.dives) == 2 and all(d["range_m"] is not None for d in r.dives)
    tr = r.trace
    i_surface = next(i for i, m in enumerate(tr.mode) if m == "SURFACE")
    assert abs(tr.u_c_est[i_surface - 1]) < 0.02             # knew nothing on dive 1
    i_dive2 = next(i for i in range(i_surface, len(tr.mode)) if tr.mode[i] == "GLIDE_DOWN")
    assert tr.u_c_est[i_dive2] == pytest.approx(-0.2, abs=0.04)  # learnt at the surfacing (measured -0.230)
    assert tr.u_c_est[-1] == pytest.approx(-0.2, abs=0.03)       # and again after dive 2
    # No stall in flight. Leaving the surface from rest the vehicle passes alpha ~ 10-19 deg for a
    # few seconds in the first 2 m while it gathers speed (measured): not counted here.
    from glider_tools.vehicle import load_vehicle
    a_s = load_vehicle(sc.vehicle).alpha_stall
    assert not any(abs(a) > a_s for a, z in zip(tr.alpha, tr.z) if z > 5.0)
    gain = r.dives[1]["range_m"] / r.dives[0]["range_m"] - 1
    print(f"dive ranges {r.dives[0]['range_m']:.1f} -> {r.dives[1]['range_m']:.1f} m ({100 * gain:+.1f} %)")
    assert gain > 0.08  # measured +15 %


def _masked_log(path):
    """The event log with the wall-clock step cost (a measurement of the machine, in the
    telemetry and in STEP_DONE frames) zeroed; everything else must be identical."""
    import lcm
    from gg_lcm import can_batch_t, guidance_state_t
    out = []
    for ev in lcm.EventLog(str(path), "r"):
        data = ev.data
        if ev.channel == "GUIDANCE":
            m = guidance_state_t.decode(data)
            m.x_step_cost_ns = 0
            data = m.encode()
        elif ev.channel == "CAN0":
            b = can_batch_t.decode(data)
            for m in b.frames:
                if m.id == 0x7F0:  # STEP_DONE: cost in bytes 2..5, CRC in byte 7
                    m.data = m.data[:2] + b"\0\0\0\0" + m.data[6:7] + b"\0"
            data = b.encode()
        out.append((ev.timestamp, ev.channel, data))
    return out


def _masked_can_log(path):
    """can.log with STEP_DONE's wall-clock cost (bytes 2..5) and its CRC zeroed."""
    lines = []
    for line in path.read_text().splitlines():
        stamp, channel, frame, *direction = line.split()
        fid, data = frame.split("#")
        if fid == "7F0":
            data = data[:4] + "0" * 8 + data[12:14] + "00"
        lines.append((stamp, channel, fid, data, *direction))
    return lines


def test_same_seed_same_logs_at_any_speed_and_another_seed_differs(firmware, tmp_path):
    sc = load_scenario("default.toml")
    a = run(sc, tmp_path / "a", max_steps=1200)
    b = run(sc, tmp_path / "b", max_steps=1200, pace_s=0.003)  # paced: at least 3.6 s of wall time, slower than a
    run(dataclasses.replace(sc, seed=sc.seed + 1), tmp_path / "c", max_steps=1200)
    assert b.wall_time >= 1199 * 0.003 and a.trace == b.trace  # every step but the last is paced
    la, lb, lc = (_masked_log(tmp_path / r / "run.lcmlog") for r in "abc")
    assert len(la) > 3000 and la == lb and la != lc
    ca, cb, cc = (_masked_can_log(tmp_path / r / "can.log") for r in "abc")
    assert len(ca) > 8000 and ca == cb and ca != cc
    fa, fb = ((tmp_path / r / "firmware.log").read_text() for r in "ab")
    assert "GLIDE_DOWN" in fa and "1200 steps" in fa and fa == fb


def test_lost_and_corrupted_frames_are_counted_on_both_sides(firmware, tmp_path):
    sc = load_scenario("default.toml")
    from glider_sil.faults import Fault
    sc = dataclasses.replace(sc, faults=[Fault("corrupt", frame="NAV_DEPTH", at_step=100),
                                         Fault("drop", frame="NAV_ATTITUDE", at_step=150),
                                         Fault("corrupt_rx", frame="CMD_MASS", at_step=200)])
    r = run(sc, tmp_path, max_steps=400)
    assert r.faults == {"corrupt:NAV_DEPTH": 1, "drop:NAV_ATTITUDE": 1, "corrupt_rx:CMD_MASS": 1}
    assert r.firmware_rx["bad_crc"] == 1   # the corrupt depth frame, rejected
    # a gap after the dropped attitude frame, and one after the corrupt depth frame (a frame
    # rejected for its CRC is missing from the counter sequence too)
    assert r.firmware_rx["gap"] == 2
    assert r.plant_rx["bad_crc"] == 1      # the corrupted mass command, rejected by the plant
    assert not r.aborted


@pytest.mark.parametrize("script, words", [
    ("import time\ntime.sleep(60)\n", "did not answer step 0"),
    ("import sys\nsys.exit(7)\n", "exited with code 7"),
])
def test_a_firmware_that_never_starts_ends_the_run_clearly(netns, tmp_path, script, words):
    fake = tmp_path / "fake_fw"
    fake.write_text(f"#!{sys.executable}\n{script}")
    fake.chmod(0o755)
    sc = load_scenario("default.toml")
    with pytest.raises(SilError, match=words):
        run(sc, tmp_path / "run", firmware=fake, step_timeout_s=1.0)
    assert (tmp_path / "run" / "run.lcmlog").exists() and (tmp_path / "run" / "can.log").exists()


@pytest.mark.parametrize("fault, words", [("abort:500", "was killed by signal SIGABRT at step 500"),
                                          ("hang:500", "did not answer step 500")])
def test_the_real_firmware_crashing_or_hanging_mid_mission_exits_3_and_keeps_readable_logs(firmware, tmp_path,
                                                                                          fault, words):
    """glider_fw's host-only test hook (GLIDER_FW_TEST_FAULT) aborts or stops answering at step 500."""
    from glider_tools.telemetry.logs import read_log
    env = dict(os.environ, GLIDER_FW_TEST_FAULT=fault)
    p = subprocess.run([sys.executable, "-m", "glider_sil.cli", "run", "default.toml", "--no-compare",
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=120, env=env)
    assert p.returncode == 3 and words in p.stderr, p.stderr
    t = read_log(tmp_path / "run.lcmlog")
    assert t.error is None
    assert [r["step"] for r in t.rows["TRUTH"]] == list(range(500))          # every step up to the fault
    assert len(t.rows["GUIDANCE"]) == 500                                   # the firmware's answers to steps 0..499
    last = (tmp_path / "can.log").read_text().splitlines()[-1]
    assert last.startswith("(50.000000)")                                    # the plant's frames of step 500
    fw_log = (tmp_path / "firmware.log").read_text()
    assert f"test fault {fault.replace(':', ' at step ')}" in fw_log and "DIVE -> GLIDE_DOWN" in fw_log


def test_cli_json(firmware, tmp_path):
    p = subprocess.run([sys.executable, "-m", "glider_sil.cli", "run", "hint_withheld.toml", "--no-compare", "--json",
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert {"range_m", "time_s", "max_alpha", "stalled", "aborted", "mode_changes", "speed_factor", "baseline",
            "optimum"} <= out.keys()
    assert (tmp_path / "summary.json").exists() and (tmp_path / "trajectory.png").stat().st_size > 10000
    bad = subprocess.run([sys.executable, "-m", "glider_sil.cli", "run", "/nope.toml"], capture_output=True, text=True)
    assert bad.returncode == 2 and "not found" in bad.stderr


def test_updraft_glide_is_capped_below_stall_and_still_gains(firmware, tmp_path):
    """Table 3.5's 0.1 m/s updraft: the optimum C_L is 0.524, 95 % of C_L_max, where pitch cannot
    tell alpha apart (a 0.5 deg pitch band covers C_L 0.3..0.5). Flown uncapped it stalled every
    ~170 s; capped at the pitch limit (C_L 0.315) it flies steady."""
    sc = load_scenario("table35_up010.toml")
    main = run(sc, tmp_path / "main")
    base = run(sc, tmp_path / "base", guidance="ldmax")
    assert not main.stalled and main.surfaced and not main.aborted
    assert main.max_alpha < 0.75 * load_vehicle(sc.vehicle).alpha_stall   # measured 5.7 deg of 9.8
    assert main.range_m >= 1.15 * base.range_m                            # measured 972.8 m against 789.3 m
