"""The MAVLink vehicle as a ground station meets it: `glider-tools telemetry mavlink` in its own
process (as a user runs it), a pymavlink ground station on 127.0.0.1 that also sends requests,
and MAVProxy itself (tests/telemetry/test_mavproxy.py)."""
import json
import os
import socket
import subprocess
import sys
import threading
import time

os.environ.setdefault("MAVLINK20", "1")

import pytest  # noqa: E402
from pymavlink import mavutil  # noqa: E402
from pymavlink.dialects.v20 import development as mav  # noqa: E402

from glider_tools.mission_spec import spec  # noqa: E402
from glider_tools.telemetry.mavlink_bridge import CUSTOM_MODE_BASE  # noqa: E402
from glider_tools.telemetry.mavlink_params import parameters  # noqa: E402
from glider_tools.vehicle import DEFAULT_VEHICLE  # noqa: E402
from synthetic_dive import X_K_FRACTION, X_LIFT_SCALE  # noqa: E402


class GroundStation:
    """A pymavlink ground station: listens, keeps every message, sends requests on demand."""

    def __init__(self):
        self.conn = mavutil.mavlink_connection("udpin:127.0.0.1:0", dialect="development", source_system=255)
        self.conn.port.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
        self.port = self.conn.port.getsockname()[1]
        self.got: dict[str, list] = {}
        self.lock = threading.Lock()

    def start(self, log, *args):
        self.sender = subprocess.Popen([sys.executable, "-m", "glider_tools.cli", "telemetry", "mavlink", "--log", str(log),
                                        "--to", f"udpout:127.0.0.1:{self.port}", "--json", *args],
                                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.thread = threading.Thread(target=self._listen)
        self.thread.start()

    def _listen(self):  # a ground station drains its socket while the stream runs
        while True:
            done = self.sender.poll() is not None
            m = self.conn.recv_match(blocking=True, timeout=0.2)
            if m is None:
                if done:
                    return
                continue
            with self.lock:
                self.got.setdefault(m.get_type(), []).append(m)

    def wait_for(self, mtype, timeout=10.0, where=lambda m: True):
        t_end = time.monotonic() + timeout
        while time.monotonic() < t_end:
            with self.lock:
                hit = [m for m in self.got.get(mtype, []) if where(m)]
            if hit:
                return hit[-1]
            time.sleep(0.02)
        raise AssertionError(f"no {mtype} within {timeout} s")

    def finish(self):
        out, err = self.sender.communicate(timeout=120)
        self.thread.join(timeout=30)
        self.conn.close()
        assert self.sender.returncode == 0, err
        return json.loads(out)


def test_stream_has_submarine_heartbeat_our_modes_and_exact_times(netns, dive_log):
    gs = GroundStation()
    gs.start(dive_log, "--speed", "50")  # 120 s of log in 2.4 s
    gs.finish()
    got = gs.got
    hb = got["HEARTBEAT"]
    # 1 Hz over 120 s of log. UDP may drop a datagram under load and a ground station tolerates
    # it: at least 115 of 120 (none is lost on an idle loopback).
    assert 115 <= len(hb) <= 120
    assert all(h.type == mav.MAV_TYPE_SUBMARINE for h in hb)
    assert {h.custom_mode for h in hb} == {CUSTOM_MODE_BASE + m for m in (1, 2, 3, 4)}
    # pymavlink (and so MAVProxy) must not name our modes as ArduSub's
    assert {mavutil.mode_string_v10(h) for h in hb} == {f"Mode({CUSTOM_MODE_BASE + m})" for m in (1, 2, 3, 4)}
    texts = [t.text for t in got["STATUSTEXT"]]
    assert [t.split(":")[0] for t in texts] == ["mode DIVE", "mode GLIDE_DOWN", "mode PULLUP", "mode GLIDE_UP"]
    deep = got["GLOBAL_POSITION_INT"][-1]
    assert deep.alt == -8000 and deep.relative_alt == -8000        # 8 m deep = -8 m altitude, mm
    assert abs(got["VFR_HUD"][-1].alt + 8.0) < 1e-3
    assert abs(got["LOCAL_POSITION_NED"][-1].z - 8.0) < 1e-6
    names = {n.name for n in got["NAMED_VALUE_FLOAT"]}
    assert {"mass_pos", "pump_vol", "u_c_est", "w_c_est", "alpha_est", "drag_est", "ballast", "K_est", "lift_est",
            "alpha_sig", "mass_trim", "pitch_true", "alpha_true"} == names

    def values(name):
        return [n.value for n in got["NAMED_VALUE_FLOAT"] if n.name == name]
    # what the glider learnt, as the frames that carry it to the next mission say it; float32 on the wire
    assert values("drag_est") and all(abs(d - 0.10) < 1e-5 for d in values("drag_est"))  # 0.0616 over 0.056, less 1
    assert values("K_est") and all(abs(k - X_K_FRACTION) < 1e-5 for k in values("K_est"))
    assert values("lift_est") and all(abs(c - (X_LIFT_SCALE - 1.0)) < 1e-5 for c in values("lift_est"))
    # time_boot_ms is the sample's time, never 1 ms early (int(t*1000) of 0.1 k was, 95 of 10916)
    att = got["ATTITUDE"]
    assert all(a.time_boot_ms % 100 == 0 for a in att)
    # ATTITUDE is the firmware's measured pitch (the synthetic log's m_pitch), not the truth
    assert all(abs(a.pitch + 0.3245) < 1e-6 for a in att)
    cm = got["CURRENT_MODE"][-1]
    assert cm.custom_mode == CUSTOM_MODE_BASE + 4 and cm.standard_mode == mav.MAV_STANDARD_MODE_NON_STANDARD


def test_sys_status_and_battery_are_honest(netns, dive_log):
    gs = GroundStation()
    gs.start(dive_log, "--speed", "100")
    gs.finish()
    st = gs.got["SYS_STATUS"][-1]
    assert st.onboard_control_sensors_present & mav.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
    assert st.onboard_control_sensors_health & mav.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE  # no stale flags in the log
    assert st.onboard_control_sensors_health & mav.MAV_SYS_STATUS_GEOFENCE  # no fence, no breach
    # The synthetic log carries no energy (s_energy_J = 0 J): a full battery at the pack's voltage
    assert st.voltage_battery == 15000 and st.battery_remaining == 100
    b = gs.got["BATTERY_STATUS"][-1]
    assert b.voltages[0] == 15000 and list(b.voltages[1:]) == [0xFFFF] * 9 and b.battery_remaining == 100
    assert b.temperature == 0x7FFF  # INT16_MAX: not sent
    t = gs.got["SYSTEM_TIME"][-1]
    assert t.time_boot_ms % 100 == 0


def test_requests_get_answers_and_commands_are_denied(netns, dive_log):
    gs = GroundStation()
    gs.start(dive_log, "--speed", "20", "--linger", "3")
    gs.wait_for("HEARTBEAT")
    c = gs.conn.mav
    c.param_request_list_send(1, 1)
    c.param_request_read_send(1, 1, b"HYD_C_D0", -1)
    c.param_set_send(1, 1, b"HYD_C_D0", 0.1, mav.MAV_PARAM_TYPE_REAL32)
    c.command_long_send(1, 1, mav.MAV_CMD_COMPONENT_ARM_DISARM, 0, 0, 0, 0, 0, 0, 0, 0)
    c.command_long_send(1, 1, mav.MAV_CMD_DO_SET_MODE, 0, 1, CUSTOM_MODE_BASE + 7, 0, 0, 0, 0, 0)
    c.command_long_send(1, 1, mav.MAV_CMD_REQUEST_MESSAGE, 0, mav.MAVLINK_MSG_ID_AUTOPILOT_VERSION, 0, 0, 0, 0, 0, 0)
    c.command_long_send(1, 1, mav.MAV_CMD_REQUEST_MESSAGE, 0, mav.MAVLINK_MSG_ID_AVAILABLE_MODES, 0, 0, 0, 0, 0, 0)
    c.command_long_send(1, 1, mav.MAV_CMD_SET_MESSAGE_INTERVAL, 0, mav.MAVLINK_MSG_ID_ATTITUDE, 500000, 0, 0, 0, 0, 0)
    c.request_data_stream_send(1, 1, mav.MAV_DATA_STREAM_EXTRA2, 0, 0)  # stop VFR_HUD
    want = parameters(DEFAULT_VEHICLE, spec())
    gs.wait_for("PARAM_VALUE", where=lambda m: m.param_index == len(want) - 1)
    acks = {}
    for cmd in (mav.MAV_CMD_COMPONENT_ARM_DISARM, mav.MAV_CMD_DO_SET_MODE, mav.MAV_CMD_REQUEST_MESSAGE,
                mav.MAV_CMD_SET_MESSAGE_INTERVAL):
        acks[cmd] = gs.wait_for("COMMAND_ACK", where=lambda m, cmd=cmd: m.command == cmd).result
    result = gs.finish()
    assert acks[mav.MAV_CMD_COMPONENT_ARM_DISARM] == mav.MAV_RESULT_DENIED
    assert acks[mav.MAV_CMD_DO_SET_MODE] == mav.MAV_RESULT_DENIED
    assert acks[mav.MAV_CMD_REQUEST_MESSAGE] == mav.MAV_RESULT_ACCEPTED
    assert acks[mav.MAV_CMD_SET_MESSAGE_INTERVAL] == mav.MAV_RESULT_ACCEPTED
    pv = {m.param_id: m for m in gs.got["PARAM_VALUE"]}
    assert len(pv) == len(want) and all(abs(pv[n].param_value - v) <= 1e-6 * max(1.0, abs(v)) for n, v in want)
    assert all(m.param_count == len(want) for m in gs.got["PARAM_VALUE"])
    assert pv["HYD_C_D0"].param_value == pytest.approx(0.056, rel=1e-6)  # the set did not take
    assert any("read-only" in t.text for t in gs.got["STATUSTEXT"])
    av = gs.got["AUTOPILOT_VERSION"][-1]
    assert av.capabilities & mav.MAV_PROTOCOL_CAPABILITY_MAVLINK2
    modes = {m.custom_mode: m.mode_name for m in gs.got["AVAILABLE_MODES"]}
    assert modes == {CUSTOM_MODE_BASE + i: n for i, n in enumerate(spec().modes)}
    assert result["answered"]["PARAM_REQUEST_LIST"] == 1 and result["answered"]["REQUEST_DATA_STREAM"] == 1
    assert "HOME_POSITION" in gs.got
    att = gs.got["ATTITUDE"]
    gaps = [b.time_boot_ms - a.time_boot_ms for a, b in zip(att, att[1:])]
    assert gaps[-5:] == [500] * 5 and len(att) < 300  # the 0.5 s interval asked for (10 Hz: 1200 in the log)
    assert len(gs.got.get("VFR_HUD", [])) < 60  # stopped early (2 Hz over the 120 s log would be 240)


def test_speed_inf_is_paced_and_loses_nothing(netns, dive_log):
    gs = GroundStation()
    gs.start(dive_log, "--speed", "inf", "--max-rate", "3000")
    result = gs.finish()
    # every GUIDANCE sample gives one ATTITUDE (10 Hz), all 1200 arrive; every mode change's text too
    assert len(gs.got["ATTITUDE"]) == 1200
    assert len(gs.got["STATUSTEXT"]) == 4
    assert result["sent"] == sum(len(v) for v in gs.got.values())


@pytest.mark.parametrize("to, message", [("udpout:127.0.0.1:notaport", "port must be a number"),
                                         ("serial:/dev/ttyX", "KIND:HOST:PORT"), ("udpout:127.0.0.1:70000", "1..65535")])
def test_bad_endpoint_is_one_line_and_exit_2(dive_log, to, message):
    r = subprocess.run([sys.executable, "-m", "glider_tools.cli", "telemetry", "mavlink", "--log", str(dive_log),
                        "--to", to], capture_output=True, text=True)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and message in r.stderr, r.stderr
