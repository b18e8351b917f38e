"""A MAVLink 2 stream of the vehicle for a ground station (pymavlink), from a log or live LCM.

HEARTBEAT (MAV_TYPE_SUBMARINE, custom_mode = guidance mode) at 1 Hz, ATTITUDE,
GLOBAL_POSITION_INT and VFR_HUD with the depth as negative altitude, SYS_STATUS, STATUSTEXT on
each mode change, NAMED_VALUE_FLOAT for glider values (names up to 10 characters).
Positions: the vertical-plane x is laid east of a reference point (lat0, lon0)."""
from __future__ import annotations

import math
import os
import time

os.environ.setdefault("MAVLINK20", "1")
from pymavlink import mavutil  # noqa: E402
from pymavlink.dialects.v20 import common as mav  # noqa: E402

from .logs import MODES  # noqa: E402

EARTH_R = 6378137.0


class Bridge:
    def __init__(self, target: str, lat0: float = 41.0, lon0: float = -71.0, system_id: int = 1):
        self.conn = mavutil.mavlink_connection(target, source_system=system_id, source_component=1, dialect="common")
        self.m = self.conn.mav
        self.lat0, self.lon0 = lat0, lon0
        self.last_mode = None
        self.last_heartbeat = -1e9
        self.sent = 0

    def _boot_ms(self, t):
        return int(t * 1000) & 0xFFFFFFFF

    def send_state(self, t: float, truth: dict | None, guidance: dict | None) -> None:
        mode = guidance["mode"] if guidance else 0
        if t - self.last_heartbeat >= 1.0 - 1e-6:  # 1 Hz (sample times are rounded floats)
            self.m.heartbeat_send(mav.MAV_TYPE_SUBMARINE, mav.MAV_AUTOPILOT_GENERIC,
                                  mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | mav.MAV_MODE_FLAG_AUTO_ENABLED,
                                  int(mode), mav.MAV_STATE_ACTIVE)
            self.m.sys_status_send(0, 0, 0, 500, 0, -1, -1, 0, 0, 0, 0, 0, 0)
            self.last_heartbeat = t
            self.sent += 2
        if guidance and mode != self.last_mode:
            name = MODES[mode] if 0 <= mode < len(MODES) else str(mode)
            self.m.statustext_send(mav.MAV_SEVERITY_INFO, f"mode {name}".encode()[:50])
            self.last_mode = mode
            self.sent += 1
        if truth:
            ms = self._boot_ms(t)
            self.m.attitude_send(ms, 0.0, truth["s_theta"], 0.0, 0.0, truth["s_q"], 0.0)
            lat = self.lat0
            lon = self.lon0 + math.degrees(truth["s_x"] / (EARTH_R * math.cos(math.radians(self.lat0))))
            alt_mm = int(round(-truth["s_depth"] * 1000))
            vx = truth["s_V"] * math.cos(truth["s_gamma"])
            vz = -truth["s_V"] * math.sin(truth["s_gamma"])  # down positive
            self.m.global_position_int_send(ms, int(lat * 1e7), int(lon * 1e7), alt_mm, alt_mm,
                                            0, int(vx * 100), int(vz * 100), 9000)
            self.m.vfr_hud_send(truth["s_V_r"], abs(vx), 90, 0, -truth["s_depth"], -vz)
            self.sent += 3
        if guidance:
            ms = self._boot_ms(t)
            for name, val in (("mass_pos", guidance["m_mass_position"]), ("pump_vol", guidance["m_pump_volume"]),
                              ("u_c_est", guidance["x_u_c"]), ("w_c_est", guidance["x_w_c"]),
                              ("phase", float(mode))):
                self.m.named_value_float_send(ms, name.encode(), float(val))
                self.sent += 1


def replay(tables, target: str, speed: float = 1.0, **kw) -> int:
    """Stream a read log (LogTables); speed = sim seconds per wall second (inf: as fast as possible)."""
    if not (speed > 0):
        raise ValueError(f"--speed must be positive, got {speed}")
    b = Bridge(target, **kw)
    truth = {round(r["sim_time"], 3): r for r in tables.rows.get("TRUTH", [])}
    guid = {round(r["sim_time"], 3): r for r in tables.rows.get("GUIDANCE", [])}
    times = sorted(set(truth) | set(guid))
    if not times:
        raise ValueError("the log has no TRUTH or GUIDANCE messages to stream")
    wall0, t0 = time.monotonic(), times[0]
    for t in times:
        if math.isfinite(speed):
            lag = (t - t0) / speed - (time.monotonic() - wall0)
            if lag > 0:
                time.sleep(lag)
        b.send_state(t, truth.get(t), guid.get(t))
    return b.sent


def live(target: str, lcm_url: str | None = None, duration_s: float | None = None, **kw) -> int:
    import lcm
    from gg_lcm import guidance_state_t, plant_truth_t
    from .logs import _fields
    b = Bridge(target, **kw)
    lc = lcm.LCM(lcm_url) if lcm_url else lcm.LCM()
    state = {"truth": None}

    def on_truth(_c, data):
        state["truth"] = _fields(plant_truth_t.decode(data))

    def on_guidance(_c, data):
        g = _fields(guidance_state_t.decode(data))
        b.send_state(g["sim_time"], state["truth"], g)
    lc.subscribe("TRUTH", on_truth)
    lc.subscribe("GUIDANCE", on_guidance)
    t_end = None if duration_s is None else time.monotonic() + duration_s
    try:
        while t_end is None or time.monotonic() < t_end:
            lc.handle_timeout(100)
    except KeyboardInterrupt:
        pass
    return b.sent
