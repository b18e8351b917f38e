"""The MAVLink stream as a ground station receives it (pymavlink listener on 127.0.0.1)."""
import os

os.environ.setdefault("MAVLINK20", "1")

from pymavlink import mavutil  # noqa: E402
from pymavlink.dialects.v20 import common as mav  # noqa: E402

from glider_tools.telemetry import logs  # noqa: E402
from glider_tools.telemetry.mavlink_bridge import replay  # noqa: E402


def test_stream_has_submarine_heartbeat_depth_sign_and_mode_changes(netns, dive_log):
    port = 14561
    import threading
    listener = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", dialect="common")
    got, texts = {}, []

    def listen():  # a ground station drains its socket while the stream runs
        while True:
            m = listener.recv_match(blocking=True, timeout=1.5)
            if m is None:
                return
            got.setdefault(m.get_type(), []).append(m)
            if m.get_type() == "STATUSTEXT":
                texts.append(m.text)
    th = threading.Thread(target=listen)
    th.start()
    sent = replay(logs.read_log(dive_log), f"udpout:127.0.0.1:{port}", speed=50.0)  # 120 s of log in 2.4 s
    th.join(timeout=10)
    assert sent > 5000
    hb = got["HEARTBEAT"]
    assert len(hb) == 120  # 1 Hz over 120 s of log
    assert all(h.type == mav.MAV_TYPE_SUBMARINE for h in hb)
    assert {h.custom_mode for h in hb} == {1, 2, 3, 4}
    assert texts == ["mode DIVE", "mode GLIDE_DOWN", "mode PULLUP", "mode GLIDE_UP"]
    deep = got["GLOBAL_POSITION_INT"][-1]
    assert deep.alt == -8000 and deep.relative_alt == -8000        # 8 m deep = -8 m altitude, mm
    assert abs(got["VFR_HUD"][-1].alt + 8.0) < 1e-3
    names = {n.name for n in got["NAMED_VALUE_FLOAT"]}
    assert names == {"mass_pos", "pump_vol", "u_c_est", "w_c_est", "phase"}
    assert "SYS_STATUS" in got and "ATTITUDE" in got
    listener.close()
