"""Closed loop: the real firmware binary, real LCM, real python-can, the DBC through cantools.

Targets (issue): from the seed's initial glide the firmware's range to 100 m is >= 97 % of the
offline optimum from the same start (host tools, terminal `steady`) and captures >= 80 % of the
optimum's gain over the (L/D)max baseline flown in the same SIL. Beside the point-mass optimum
(instant C_L) the summary carries the achievable optimum (pitch dynamics and the servo,
glider_tools.optimal_rigid): what any pitch controller can do at best from the same start."""
import dataclasses
import math
import json
import os
import subprocess
import sys

import pytest

import optima  # tests/optima.py: the optima shared by the session
from glider_sil import report
from glider_sil.runner import SilError, run
from glider_sil.scenario import load_scenario
from glider_tools.vehicle import load_vehicle


def fly(name, tmp_path, **kw):
    sc = load_scenario(name)
    v = load_vehicle(sc.vehicle)
    main = run(sc, tmp_path / "main")
    base = run(sc, tmp_path / "base", guidance="ldmax")
    opt = optima.offline(sc, v)
    ach = optima.achievable(sc, v)
    return sc, v, main, base, report.summary(main, base, opt, ach)


@pytest.fixture(scope="module")
def default_mission(firmware, tmp_path_factory):
    return fly("default.toml", tmp_path_factory.mktemp("default"))


def test_head_current_range_vs_optimum_and_baseline(default_mission):
    _, _, main, _, s = default_mission
    print(json.dumps({k: s[k] for k in ("range_m", "baseline", "optimum", "fraction_of_optimum", "gain_captured")}))
    assert s["fraction_of_optimum"] >= 0.97      # measured 0.998
    assert s["gain_captured"] >= 0.80            # measured 0.99


def test_default_mission_summary_has_its_energy_with_the_breakdown(default_mission):
    """Issue 16: the default mission's energy. Measured 1.11 Wh: pump 0.82 (the pull-up schedule
    pumps out 908 cc below 80 m for a net swing of 487 cc), shifter 0.13, hotel 0.15; 188 m/Wh."""
    _, v, main, _, s = default_mission
    e = s["energy"]
    print(json.dumps(e))
    assert e["total_Wh"] == pytest.approx(e["pump_Wh"] + e["mass_shifter_Wh"] + e["hotel_Wh"], rel=1e-12)
    assert e["per_dive_Wh"] == [pytest.approx(e["total_Wh"], rel=1e-9)]  # one dive
    # the climb pumps at least the dive-to-neutral swing out at the 100 m target: the floor
    floor_Wh = v.rho * v.g * 100.0 * -v.dive_volume / v.energy_pump_efficiency / 3600.0
    assert floor_Wh < e["pump_Wh"] < 4 * floor_Wh
    assert e["hotel_Wh"] == pytest.approx(v.energy_hotel_power * main.sim_time / 3600.0, rel=1e-3)
    assert e["m_per_Wh"] > 0 and 0.99 < e["battery_remaining"] < 1.0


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
    """0.2 m/s of downdraft against the glide up's 0.12 m/s: the vehicle sinks while climbing; the
    firmware says so at its first 60 s checkpoint instead of sinking for hours. The abort (all
    300 cc of buoyancy, nose up) rises through it and surfaces (measured: from 107 m in 340 s); the
    run used to be cut off 120 s into the abort and called it not surfaced."""
    main = downdraft[2]
    last = main.transitions[-1]
    assert (last["from"], last["to"], last["reason"]) == ("GLIDE_UP", "ABORT", "climb makes no way")
    climb = next(e for e in main.transitions if e["to"] == "GLIDE_UP")
    assert last["t"] - climb["t"] == pytest.approx(60.0, abs=0.2)
    assert main.aborted and main.surfaced and main.ended == "mission over"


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


def test_a_tail_current_is_learnt_at_the_surfacings_without_a_hint(firmware, tmp_path):
    """The water track is dead-reckoned through the steps whose pitch has no steady glide (next to
    the top of theta(alpha), a third of a tail current's glide steps): skipping them reckoned too
    little water track, and the GPS fix read the shortfall as current (+0.2045 after the first
    surfacing, +0.2328 at the end, truth +0.2; +0.1970 and +0.1946 with the fix, +0.1970 and
    +0.1901 once its glides also hold alpha from the sink rate, measured). Tolerance
    1 cm/s: twice what the fixes' noise (3 m over a 900 s dive cycle, 3 mm/s) and the
    speed model leave, a third of the error skipping made at the end."""
    r = run(load_scenario("tail_withheld.toml"), tmp_path)
    tr = r.trace
    i_surface = next(i for i, m in enumerate(tr.mode) if m == "SURFACE")
    i_dive2 = next(i for i in range(i_surface, len(tr.mode)) if tr.mode[i] == "GLIDE_DOWN")
    assert tr.u_c_est[i_dive2] == pytest.approx(0.2, abs=0.01)
    assert tr.u_c_est[-1] == pytest.approx(0.2, abs=0.01)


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
    r = run(sc, tmp_path / "faulty", max_steps=400)
    clean = run(dataclasses.replace(sc, faults=[]), tmp_path / "clean", max_steps=400)
    assert r.faults == {"corrupt:NAV_DEPTH": 1, "drop:NAV_ATTITUDE": 1, "corrupt_rx:CMD_MASS": 1}
    assert r.firmware_rx["bad_crc"] == 1   # the corrupt depth frame, rejected
    # a gap after the dropped attitude frame, and one after the corrupt depth frame (a frame
    # rejected for its CRC is missing from the counter sequence too); the frames after the gaps
    # are good and accepted: each fault costs exactly one frame
    assert r.firmware_rx["gap"] == 2 and r.firmware_rx["out_of_sequence"] == 0
    assert clean.firmware_rx["ok"] - r.firmware_rx["ok"] == 2
    assert r.plant_rx["bad_crc"] == 1      # the corrupted mass command, rejected by the plant
    assert clean.plant_rx["ok"] - r.plant_rx["ok"] == 1
    assert not r.aborted


def test_at_30_percent_frame_loss_each_lost_frame_costs_one(firmware, tmp_path):
    """Issue 11: at 30 % loss the old receiver rejected the good frame after every gap (9978 drops
    made 6984 more rejections). Now a frame is lost only when it is dropped (or after more than
    GGMaxCounterJump - 1 losses in a row of one ID, about 0.3^7 of the time)."""
    from glider_sil.faults import Fault
    sc = load_scenario("default.toml")
    frames = ("NAV_DEPTH", "NAV_ATTITUDE", "ACT_FEEDBACK")
    sc = dataclasses.replace(sc, faults=[Fault("drop", frame=f, probability=0.3) for f in frames])
    r = run(sc, tmp_path, max_steps=3000)
    dropped = sum(r.faults.values())
    assert 0.25 * 3 * 3000 < dropped < 0.35 * 3 * 3000
    from glider_tools.can_codec import load_db
    plant_ids = {m.frame_id for m in load_db().messages if m.senders == ["PLANT"]}
    sent = sum(int(line.split()[2].split("#")[0], 16) in plant_ids for line in (tmp_path / "can.log").open())
    fw = r.firmware_rx
    assert fw["bad_crc"] == fw["repeat"] == 0
    assert fw["ok"] == sent - fw["out_of_sequence"]   # every frame that arrived is used, but after 7+ losses in a row
    assert fw["out_of_sequence"] <= 10                # expected about 9000 * 0.3^7 = 2
    assert fw["gap"] > 0.5 * dropped and not r.aborted


@pytest.mark.parametrize("script, words", [
    ("import time\ntime.sleep(60)\n", "did not acknowledge the mission upload within 1 s"),
    ("import sys\nsys.exit(7)\n", "exited with code 7 during the mission upload"),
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
    from glider_sil.scenario import DEFAULT_EPOCH_S
    assert last.startswith(f"({DEFAULT_EPOCH_S + 50.0:.6f})")                # the plant's frames of step 500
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


def test_updraft_glide_holds_alpha_from_the_sink_rate_below_stall(firmware, tmp_path):
    """Table 3.5's 0.1 m/s updraft: the optimum C_L is 0.524 (alpha 0.164, 95 % of C_L_max), beyond
    the top of theta(alpha), where pitch cannot tell alpha apart (C_L 0.315..0.525 within 1 deg)
    and a held pitch is a saddle. Capped at the pitch limit (C_L 0.315) it flew 972.8 m, 74.5 % of
    the achievable optimum; now the glide holds alpha 0.145 from the sink rate through the water
    (alpha_hold.hpp) and flies 1261.4 m, 96.5 % (the sweep test judges that against the optimum).
    Bounds: no stall, no abort; alpha stays below 0.95 of stall (measured 0.151 of 0.172: the
    climb over the fold's overshoot); at least 1.5 times the (L/D)max baseline (measured 1.58,
    1261.4 m against 799.6 m; the capped glide's 1.23 fails it)."""
    sc = load_scenario("table35_up010.toml")
    main = run(sc, tmp_path / "main")
    base = run(sc, tmp_path / "base", guidance="ldmax")
    assert not main.stalled and main.surfaced and not main.aborted
    assert main.max_alpha < 0.95 * load_vehicle(sc.vehicle).alpha_stall
    assert main.range_m >= 1.5 * base.range_m


def test_malformed_datagrams_are_counted_and_dropped_on_both_sides(firmware, tmp_path):
    """Issue 11: 13 bytes with can_batch_t's fingerprint, or n_frames = 32767 with a short body,
    killed the plant (struct.error) and made glider_fw print a line per datagram. Now both sides
    count and drop them, the mission flies on, and the firmware says so once per 1000."""
    import re
    import struct
    import threading

    import lcm
    from gg_lcm import can_batch_t
    fp = can_batch_t._get_packed_fingerprint()
    from gg_lcm import can_frame_t
    bad_dlc = can_batch_t()
    f = can_frame_t()
    f.id, f.dlc, f.data, f.sender = 0x100, 9, b"\x00" * 8, 99
    bad_dlc.frames, bad_dlc.n_frames, bad_dlc.sender = [f], 1, 99
    junk = [fp + b"\x00" * 5, fp + struct.pack(">qqh", 0, 99, 32767) + b"\x01" * 10, b"\xff" * 40,
            bad_dlc.encode()]
    stop, sent = threading.Event(), [0]
    from glider_sil.netns import private_lcm_url
    held, url = private_lcm_url()  # the run's URL, so the hostile sender reaches it

    def hostile():
        lc = lcm.LCM(url)
        while not stop.is_set():
            for j in junk:
                lc.publish("CAN0", j)
                lc.publish("GUIDANCE", j)
                sent[0] += 1
            stop.wait(0.005)
    th = threading.Thread(target=hostile)
    th.start()
    try:
        r = run(load_scenario("default.toml"), tmp_path, max_steps=1500, lcm_url=url)
    finally:
        stop.set()
        th.join()
        held.close()
    print("sent", 4 * sent[0], "per channel; plant counted", r.plant_rx["malformed_datagrams"])
    assert r.steps == 1500 and r.plant_rx["bad_crc"] == 0 and not r.aborted
    # junk sent before either side listened, or after the run, is not seen: hundreds reach both
    assert 100 < r.plant_rx["malformed_datagrams"] <= 2 * 4 * sent[0]
    log = (tmp_path / "firmware.log").read_text()
    n_fw = int(re.search(r"malformed datagrams (\d+)", log)[1])
    assert 100 < n_fw <= 4 * sent[0]
    assert 1 <= log.count("dropped a malformed datagram") <= 1 + n_fw // 1000


@pytest.mark.parametrize("fault, side", [
    (("drop", "SIM_TICK", 500), "firmware never saw the tick"),
    (("corrupt", "SIM_TICK", 500), "firmware rejected the tick (CRC)"),
    (("corrupt_rx", "STEP_DONE", 700), "plant rejected the answer (CRC)"),
])
def test_a_lost_tick_or_answer_costs_one_retransmission_and_changes_nothing(firmware, tmp_path, fault, side):
    """Issue 11: one lost or late SIM_TICK, or one corrupted STEP_DONE, ended the run (exit 3,
    blaming the firmware). Now the plant sends the step again after RETRANSMIT_S, the firmware
    answers a repeated tick with its last answer, and the flight is the same as without the fault."""
    from glider_sil.faults import Fault
    kind, frame, step = fault
    sc = load_scenario("default.toml")
    clean = run(sc, tmp_path / "clean", max_steps=1000)
    r = run(dataclasses.replace(sc, faults=[Fault(kind, frame=frame, at_step=step)]), tmp_path / "faulty", max_steps=1000)
    # one retransmission for the fault (a wall-clock stall of 0.5 s on a busy machine could add one)
    assert r.steps == 1000 and r.plant_rx["retransmits"] >= 1, side
    assert r.trace == clean.trace and r.mode_changes == clean.mode_changes
    log = (tmp_path / "faulty" / "firmware.log").read_text()
    answered_again = int(log.rsplit("ticks answered again ", 1)[1].split()[0])
    if kind == "corrupt_rx":
        assert answered_again >= 1      # the firmware answered the repeated tick without running the step again
    assert int(log.rsplit(" steps, rx ok", 1)[0].rsplit(" ", 1)[1]) == 1000   # each step ran once


def test_two_runs_in_one_namespace_do_not_cross_talk(firmware, tmp_path):
    """Issue 11: two runs on the default LCM URL heard each other and both failed. Each run now has
    its own LCM port: two at once fly exactly what each flies alone."""
    import threading
    sc = load_scenario("default.toml")
    other = dataclasses.replace(sc, seed=sc.seed + 5)
    results = {}
    threads = [threading.Thread(target=lambda k=k, s=s: results.__setitem__(k, run(s, tmp_path / k, max_steps=800)))
               for k, s in (("a", sc), ("b", other))]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    alone = run(sc, tmp_path / "alone", max_steps=800)
    assert results["a"].lcm_url != results["b"].lcm_url
    assert results["a"].trace == alone.trace and results["b"].trace != alone.trace
    assert results["a"].plant_rx["bad_crc"] == results["b"].plant_rx["bad_crc"] == 0


def _glider_fw_pids(stderr_log):
    """glider_fw processes writing their stderr to this run's firmware.log: another run on the
    machine (a CI beside this one) is not this run's orphan."""
    import os
    from pathlib import Path
    pids = []
    for p in Path("/proc").glob("[0-9]*"):
        try:
            if (b"glider_fw" in (p / "cmdline").read_bytes().split(b"\0")[0]
                    and os.readlink(p / "fd" / "2") == str(stderr_log)):
                pids.append(int(p.name))
        except OSError:
            continue
    return pids


@pytest.mark.parametrize("sig", ["SIGTERM", "SIGINT"])
def test_a_signal_to_glider_sil_stops_the_firmware_and_keeps_the_logs(firmware, tmp_path, sig):
    """Issue 11: SIGTERM to glider-sil orphaned glider_fw. Now it stops the firmware, closes the
    logs (readable) and exits 130."""
    import signal
    import time

    from glider_tools.telemetry.logs import read_log
    p = subprocess.Popen([sys.executable, "-m", "glider_sil.cli", "run", "default.toml", "--no-compare", "--out",
                          str(tmp_path)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    log = tmp_path / "run.lcmlog"
    deadline = time.monotonic() + 60
    while (not log.exists() or log.stat().st_size < 200_000) and time.monotonic() < deadline:  # flying
        time.sleep(0.05)
    fw_log = tmp_path / "firmware.log"
    assert _glider_fw_pids(fw_log), "glider_fw is running"
    p.send_signal(getattr(signal, sig))
    _, err = p.communicate(timeout=30)
    assert p.returncode == 130 and f"stopped by {sig}" in err, err
    time.sleep(0.2)
    assert _glider_fw_pids(fw_log) == []   # no orphan
    t = read_log(log)
    assert t.error is None and len(t.rows["TRUTH"]) > 100


def test_an_abort_that_floats_is_surfaced_and_alpha_is_judged_under_way(firmware, tmp_path):
    """Issue 11's summary honesty: after an abort that reaches the surface `surfaced` was false,
    and max_alpha was taken at zero speed on the surface (148.8 deg)."""
    from glider_sil.faults import Fault
    sc = dataclasses.replace(load_scenario("default.toml"),
                             faults=[Fault("nan", sensor="depth", from_step=600, to_step=1 << 30)])
    r = run(sc, tmp_path)
    assert r.aborted and r.surfaced and r.range_m is None   # aborted at 70 s, before the target depth
    assert [e["reason"] for e in r.transitions if e["to"] == "ABORT"] == ["depth stale"]
    abort_t = next(e["t"] for e in r.transitions if e["to"] == "ABORT")
    assert abort_t == pytest.approx(60.0 + 10.0, abs=0.15)   # hold_time after the last good depth
    assert r.max_alpha < math.radians(30)                   # under way only (it pitches nose up, floating)
    s = report.summary(r)
    assert s["dives"] == r.dives and s["surfaced"]


def test_the_time_limit_comes_from_the_mission_and_a_cut_off_run_says_so(firmware, tmp_path):
    """Issue 11: a fixed 6000 s limit cut a 600 m mission off mid-climb with no message."""
    from glider_sil.scenario import time_limit
    deep = dataclasses.replace(load_scenario("default.toml"), target_depth=600.0)
    assert time_limit(deep) > 2 * 600 / 0.05 + 1000     # room for a slow 600 m dive and climb
    short = dataclasses.replace(load_scenario("default.toml"), max_sim_time=30.0)
    r = run(short, tmp_path)
    assert r.steps == 300 and r.ended.startswith("time limit") and not r.surfaced
    assert "RUN CUT OFF by the time limit" in report.table(report.summary(r) | {"alpha_stall": 0.17}, str(tmp_path))
    full = run(load_scenario("default.toml"), tmp_path / "full", max_steps=20000)
    assert full.ended == "mission over" and full.surfaced
