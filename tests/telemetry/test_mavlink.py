"""The MAVLink stream as a ground station receives it: `glider-tools telemetry mavlink` in its
own process (as a user runs it), a pymavlink listener on 127.0.0.1."""
import os
import socket
import subprocess
import sys
import threading

os.environ.setdefault("MAVLINK20", "1")

from pymavlink import mavutil  # noqa: E402
from pymavlink.dialects.v20 import common as mav  # noqa: E402


def test_stream_has_submarine_heartbeat_depth_sign_and_mode_changes(netns, dive_log):
    # The listener's port comes from the OS (bound to 0 and kept); the stream ends when the sender
    # has exited and the socket is drained (a datagram sent is in the buffer when sendto returns).
    listener = mavutil.mavlink_connection("udpin:127.0.0.1:0", dialect="common")
    listener.port.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
    port = listener.port.getsockname()[1]
    got, texts = {}, []
    sender = subprocess.Popen([sys.executable, "-m", "glider_tools.cli", "telemetry", "mavlink", "--log", str(dive_log),
                               "--to", f"udpout:127.0.0.1:{port}", "--speed", "50", "--json"],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # 120 s of log in 2.4 s

    def listen():  # a ground station drains its socket while the stream runs
        while True:
            done = sender.poll() is not None
            m = listener.recv_match(blocking=True, timeout=0.2)
            if m is None:
                if done:
                    return
                continue
            got.setdefault(m.get_type(), []).append(m)
            if m.get_type() == "STATUSTEXT":
                texts.append(m.text)
    th = threading.Thread(target=listen)
    th.start()
    out, err = sender.communicate(timeout=120)
    th.join(timeout=30)
    listener.close()
    assert sender.returncode == 0, err
    hb = got["HEARTBEAT"]
    # 1 Hz over 120 s of log. UDP may drop a datagram under load and a ground station tolerates
    # it: at least 115 of 120 (none is lost on an idle loopback).
    assert 115 <= len(hb) <= 120
    assert all(h.type == mav.MAV_TYPE_SUBMARINE for h in hb)
    assert {h.custom_mode for h in hb} == {1, 2, 3, 4}
    assert texts == ["mode DIVE", "mode GLIDE_DOWN", "mode PULLUP", "mode GLIDE_UP"]
    deep = got["GLOBAL_POSITION_INT"][-1]
    assert deep.alt == -8000 and deep.relative_alt == -8000        # 8 m deep = -8 m altitude, mm
    assert abs(got["VFR_HUD"][-1].alt + 8.0) < 1e-3
    assert {n.name for n in got["NAMED_VALUE_FLOAT"]} == {"mass_pos", "pump_vol", "u_c_est", "w_c_est", "phase"}
    assert "SYS_STATUS" in got and "ATTITUDE" in got
