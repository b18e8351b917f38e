"""A MAVLink 2 vehicle for a ground station (pymavlink), from a recorded run or live LCM.

The bridge is a window, not a control path: it reads the run's telemetry and answers a ground
station's requests, but nothing it receives reaches the firmware. Every COMMAND_LONG/COMMAND_INT
that would change the flight is acknowledged MAV_RESULT_DENIED; PARAM_SET gets the unchanged value.

What it sends (rates per second of vehicle time, changed with REQUEST_DATA_STREAM or
MAV_CMD_SET_MESSAGE_INTERVAL; at most `max_rate` messages per wall second, so a receiver keeps up
at any --speed, and nothing is dropped on the way):
- HEARTBEAT 1 Hz: MAV_TYPE_SUBMARINE, MAV_AUTOPILOT_GENERIC, custom_mode = CUSTOM_MODE_BASE + the
  guidance mode number (interfaces/mission.toml order). The base keeps our numbers clear of
  ArduSub's (0-21), so no ground station names DIVE as ArduSub's ACRO; our names go out in
  AVAILABLE_MODES / CURRENT_MODE (MAVLink standard modes, the development dialect) and in a
  STATUSTEXT at each mode change, with its reason.
- SYS_STATUS 1 Hz: sensors present/enabled/healthy from the firmware's flags (pressure = depth,
  AHRS = attitude, GPS, motor outputs = actuators, battery), load = the step's cost over the step,
  battery from the plant's energy budget (TRUTH.s_energy_J and the vehicle file's [energy]).
- BATTERY_STATUS and SYSTEM_TIME 1 Hz (TRUTH.utime is UTC), HOME_POSITION every 10 s.
- ATTITUDE 10 Hz: the FIRMWARE's measured pitch and pitch rate (GUIDANCE m_pitch, m_pitch_rate),
  what a real glider reports. The plant's truth goes in NAMED_VALUE_FLOAT pitch_true, alpha_true.
- GLOBAL_POSITION_INT (lat/lon around the origin, hdg), LOCAL_POSITION_NED (x north, y east, z
  down = depth) and VFR_HUD (heading) from the plant's truth (a simulator knows where the glider
  is; a real one dead-reckons: its estimate is in NAV_CONTROLLER_OUTPUT's bearing and distance).
- In a waypoint mission (issue 12): MISSION_CURRENT 1 Hz and NAV_CONTROLLER_OUTPUT 2 Hz, and the
  uploaded waypoints on request (mavlink_nav.py); ATTITUDE's yaw is then the compass heading.
- NAMED_VALUE_FLOAT 2 Hz: mass_pos, pump_vol, u_c_est, w_c_est, alpha_est; what the glider has
  learnt: drag_est and ballast (the identified C_D0 as a fraction of the vehicle file's less 1, and
  the ballast offset in m^3: what GUIDANCE_ID carries), K_est and lift_est (the polar shape flown, K
  and C_L_alpha as fractions of the file's less 1: what GUIDANCE_POLAR carries), alpha_sig (the held
  alpha's 1-sigma, rad) and mass_trim (the pitch trim learnt, m); pitch_true, alpha_true.
Answers: PARAM_REQUEST_LIST / PARAM_REQUEST_READ (mavlink_params.py), REQUEST_DATA_STREAM,
MAV_CMD_SET/GET_MESSAGE_INTERVAL, MAV_CMD_REQUEST_MESSAGE, MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES,
MAV_CMD_GET_HOME_POSITION, MISSION_REQUEST_LIST / MISSION_REQUEST_INT (the waypoints the firmware
accepted; none in the vertical plane).
Positions: east and north metres around a reference point (lat0, lon0); the vertical plane is east."""
from __future__ import annotations

import math
import os
import time

os.environ.setdefault("MAVLINK20", "1")
from pymavlink import mavutil  # noqa: E402
from pymavlink.dialects.v20 import development as mav  # noqa: E402  (common + standard modes)

from ..mission_spec import spec  # noqa: E402
from ..vehicle import DEFAULT_VEHICLE, load_vehicle  # noqa: E402
from . import mavlink_nav  # noqa: E402
from .geo import ORIGIN, en_to_latlon  # noqa: E402
from .mavlink_params import parameters  # noqa: E402

CUSTOM_MODE_BASE = 100  # custom_mode = CUSTOM_MODE_BASE + mode number (documented in README)
UINT16_MAX, INT16_MAX = 0xFFFF, 0x7FFF

# Default rates, Hz of vehicle time (0: only on request).
DEFAULT_RATES = {"HEARTBEAT": 1.0, "SYS_STATUS": 1.0, "BATTERY_STATUS": 1.0, "SYSTEM_TIME": 1.0,
                 "HOME_POSITION": 0.1, "CURRENT_MODE": 1.0, "ATTITUDE": 10.0, "GLOBAL_POSITION_INT": 5.0,
                 "LOCAL_POSITION_NED": 5.0, "VFR_HUD": 2.0, "NAMED_VALUE_FLOAT": 2.0, "MISSION_CURRENT": 1.0,
                 "NAV_CONTROLLER_OUTPUT": 2.0}
# REQUEST_DATA_STREAM's groups (ArduPilot's assignment, which ground stations expect).
STREAM_GROUPS = {mav.MAV_DATA_STREAM_EXTENDED_STATUS: ("SYS_STATUS", "BATTERY_STATUS", "CURRENT_MODE", "MISSION_CURRENT",
                                                     "NAV_CONTROLLER_OUTPUT"),
                 mav.MAV_DATA_STREAM_POSITION: ("GLOBAL_POSITION_INT", "LOCAL_POSITION_NED"),
                 mav.MAV_DATA_STREAM_EXTRA1: ("ATTITUDE",), mav.MAV_DATA_STREAM_EXTRA2: ("VFR_HUD",),
                 mav.MAV_DATA_STREAM_EXTRA3: ("NAMED_VALUE_FLOAT", "SYSTEM_TIME")}
ALWAYS = ("HEARTBEAT",)  # not switched off by a stream request (the link needs it)
READ_ONLY_COMMANDS = {mav.MAV_CMD_SET_MESSAGE_INTERVAL, mav.MAV_CMD_GET_MESSAGE_INTERVAL,
                      mav.MAV_CMD_REQUEST_MESSAGE, mav.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES,
                      mav.MAV_CMD_GET_HOME_POSITION, mav.MAV_CMD_REQUEST_PROTOCOL_VERSION}


def _param_id(msg) -> str:
    """A PARAM_* message's name (pymavlink gives str or bytes by version), without its padding."""
    pid = msg.param_id if isinstance(msg.param_id, str) else msg.param_id.decode(errors="replace")
    return pid.rstrip("\0")


def _flag(name: str) -> int:
    return 1 << spec().flags[name][0]


ENDPOINT_KINDS = ("udpout", "udpin", "udp", "tcp", "tcpin", "udpbcast")


def check_endpoint(target: str) -> str:
    """A pymavlink endpoint KIND:HOST:PORT, checked here so a typo is one clear line, not a
    traceback from deep in pymavlink."""
    parts = target.split(":")
    if len(parts) != 3 or parts[0] not in ENDPOINT_KINDS or not parts[1]:
        raise ValueError(f"--to {target!r}: expected KIND:HOST:PORT with KIND one of {', '.join(ENDPOINT_KINDS)} "
                         "(e.g. udpout:127.0.0.1:14550)")
    if not parts[2].isdigit() or not 0 < int(parts[2]) < 65536:
        raise ValueError(f"--to {target!r}: the port must be a number in 1..65535, got {parts[2]!r}")
    return target


class Bridge:
    def __init__(self, target: str, lat0: float = ORIGIN[0], lon0: float = ORIGIN[1], system_id: int = 1,
                 vehicle: str | None = None, max_rate: float = 2000.0, mission=None):
        if not (max_rate > 0):
            raise ValueError(f"max_rate must be positive, got {max_rate}")
        self.conn = mavutil.mavlink_connection(check_endpoint(target), source_system=system_id, source_component=1,
                                               dialect="development")
        self.m = self.conn.mav
        self.lat0, self.lon0 = lat0, lon0
        self.mission = mission  # the uploaded mission (mission_block.MissionBlock), if known
        self.v = load_vehicle(vehicle or DEFAULT_VEHICLE)
        self.params = parameters(self.v.path, spec())
        self.rates = dict(DEFAULT_RATES)
        self.last_sent: dict[str, float] = {}
        self.last_mode: int | None = None
        self.sent = 0
        self.answered: dict[str, int] = {}   # requests answered, by message type (for tests and logs)
        self.t = 0.0                          # vehicle time of the latest state
        self.truth: dict | None = None
        self.guidance: dict | None = None
        self.max_rate = max_rate
        self._bucket_t = time.monotonic()
        self._bucket = 0.0
        self._boot_wall = time.monotonic()

    # --- output, paced ---------------------------------------------------------------------
    def _send(self, fn, *args) -> None:
        """Sends one message, sleeping first when the wall-clock rate would pass max_rate."""
        now = time.monotonic()
        self._bucket = max(0.0, self._bucket - (now - self._bucket_t) * self.max_rate)
        self._bucket_t = now
        if self._bucket >= 1.0:
            time.sleep((self._bucket - 1.0) / self.max_rate)
        self._bucket += 1.0
        fn(*args)
        self.sent += 1

    send = _send  # for mavlink_nav

    def mode_name(self) -> str:
        return spec().mode_name(self._mode())

    def _navigating(self) -> bool:
        return bool(self.guidance and self.guidance.get("navigating"))

    def _due(self, name: str) -> bool:
        hz = self.rates.get(name, 0.0)
        if hz <= 0:
            return False
        last = self.last_sent.get(name)
        if last is not None and self.t - last < 1.0 / hz - 1e-6:  # (sample times are rounded floats)
            return False
        self.last_sent[name] = self.t
        return True

    def _boot_ms(self) -> int:
        return int(round(self.t * 1000)) & 0xFFFFFFFF

    def send_state(self, t: float, truth: dict | None, guidance: dict | None) -> None:
        self.t = t
        self.truth = truth or self.truth
        self.guidance = guidance or self.guidance
        mode = self.guidance["mode"] if self.guidance else 0
        if guidance and mode != self.last_mode:  # never rate-limited
            s = spec()
            why = s.reason_text(guidance.get("last_reason", 0))
            self._send(self.m.statustext_send, mav.MAV_SEVERITY_INFO, f"mode {s.mode_name(mode)}: {why}".encode()[:50])
            self.last_mode = mode
            self._send_current_mode()
            self.last_sent["CURRENT_MODE"] = t
        for name, fn in (("HEARTBEAT", self._heartbeat), ("SYS_STATUS", self._sys_status),
                         ("BATTERY_STATUS", self._battery_status), ("SYSTEM_TIME", self._system_time),
                         ("HOME_POSITION", self._home_position), ("CURRENT_MODE", self._send_current_mode),
                         ("ATTITUDE", self._attitude), ("GLOBAL_POSITION_INT", self._global_position),
                         ("LOCAL_POSITION_NED", self._local_position), ("VFR_HUD", self._vfr_hud),
                         ("NAMED_VALUE_FLOAT", self._named_values)):
            if self._due(name):
                fn()
        if self._navigating():
            for name, fn in (("MISSION_CURRENT", mavlink_nav.mission_current),
                             ("NAV_CONTROLLER_OUTPUT", mavlink_nav.nav_controller_output)):
                if self._due(name):
                    fn(self)
        self.poll()

    def _mode(self) -> int:
        return self.guidance["mode"] if self.guidance else 0

    def _heartbeat(self) -> None:
        s, mode = spec(), self._mode()
        name = s.mode_name(mode)
        base = mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | mav.MAV_MODE_FLAG_AUTO_ENABLED
        if name not in ("INIT", "COMPLETE"):
            base |= mav.MAV_MODE_FLAG_SAFETY_ARMED  # under way
        state = {"INIT": mav.MAV_STATE_BOOT, "COMPLETE": mav.MAV_STATE_STANDBY,
                 "ABORT": mav.MAV_STATE_EMERGENCY}.get(name, mav.MAV_STATE_ACTIVE)
        self._send(self.m.heartbeat_send, mav.MAV_TYPE_SUBMARINE, mav.MAV_AUTOPILOT_GENERIC, base,
                   CUSTOM_MODE_BASE + mode, state)

    def _battery(self) -> tuple[int, int, int, float]:
        """(voltage mV, current cA, remaining %, energy used J), or 'not sent' values without truth."""
        tr, e = self.truth, self.v
        if not tr or "s_energy_J" not in tr:
            return UINT16_MAX, -1, -1, 0.0
        used = tr["s_energy_J"]
        remaining = max(0.0, 1.0 - used / (e.energy_battery_capacity * 3600.0))
        current_cA = int(round(100 * tr["s_power_W"] / e.energy_battery_voltage))
        return int(round(e.energy_battery_voltage * 1000)), current_cA, int(round(100 * remaining)), used

    def _sys_status(self) -> None:
        S = mav
        g = self.guidance or {}
        flags = g.get("flags", 0)
        present = (S.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE | S.MAV_SYS_STATUS_SENSOR_3D_GYRO | S.MAV_SYS_STATUS_AHRS
                   | S.MAV_SYS_STATUS_SENSOR_GPS | S.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS | S.MAV_SYS_STATUS_SENSOR_BATTERY)
        healthy = present | S.MAV_SYS_STATUS_GEOFENCE  # no fence, so never in breach (as ArduPilot reports it)
        if flags & (_flag("DEPTH_STALE") | _flag("DEPTH_REJECTED")):
            healthy &= ~S.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
        if flags & _flag("ATTITUDE_STALE"):
            healthy &= ~(S.MAV_SYS_STATUS_AHRS | S.MAV_SYS_STATUS_SENSOR_3D_GYRO)
        if flags & (_flag("ACTUATOR_STALE") | _flag("ACTUATOR_JAM")):
            healthy &= ~S.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
        mv, ca, pct, _ = self._battery()
        dt = spec().dt.value
        load = min(1000, int(round(1000 * g.get("x_step_cost_ns", 0) * 1e-9 / dt)))  # per mille of the step
        rx = [g.get(k, 0) for k in ("rx_ok", "rx_bad_crc", "rx_repeat", "rx_gap", "rx_unknown", "rx_bad_length")]
        bad = sum(rx[1:])
        drop = min(10000, int(round(10000 * bad / max(1, rx[0] + bad))))  # c%: frames the firmware rejected
        self._send(self.m.sys_status_send, present, present, healthy, load, mv, ca, pct, drop, bad,
                   rx[1], rx[2], rx[3], rx[4])

    def _battery_status(self) -> None:
        mv, ca, pct, used = self._battery()
        voltages = [mv] + [UINT16_MAX] * 9
        mah = -1 if mv == UINT16_MAX else int(round(used / self.v.energy_battery_voltage / 3.6))
        hj = -1 if mv == UINT16_MAX else int(round(used / 100.0))
        self._send(self.m.battery_status_send, 0, mav.MAV_BATTERY_FUNCTION_ALL, mav.MAV_BATTERY_TYPE_UNKNOWN,
                   INT16_MAX, voltages, ca, mah, hj, pct)

    def _system_time(self) -> None:
        unix_us = self.truth["utime"] if self.truth else 0
        self._send(self.m.system_time_send, unix_us, self._boot_ms())

    def _home_position(self) -> None:
        self._send(self.m.home_position_send, int(self.lat0 * 1e7), int(self.lon0 * 1e7), 0, 0.0, 0.0, 0.0,
                   [1.0, 0.0, 0.0, 0.0], 0.0, 0.0, 0.0)

    def _send_current_mode(self) -> None:
        mode = self._mode()
        self._send(self.m.current_mode_send, mav.MAV_STANDARD_MODE_NON_STANDARD, CUSTOM_MODE_BASE + mode,
                   CUSTOM_MODE_BASE + mode)

    def send_available_modes(self, index: int = 0) -> None:
        """AVAILABLE_MODES: every mode (index 0) or one (1-based), with our names."""
        s = spec()
        n = len(s.modes)
        for i, name in enumerate(s.modes, start=1):
            if index in (0, i):
                self._send(self.m.available_modes_send, n, i, mav.MAV_STANDARD_MODE_NON_STANDARD,
                           CUSTOM_MODE_BASE + i - 1, mav.MAV_MODE_PROPERTY_NOT_USER_SELECTABLE, name.encode())

    def _attitude(self) -> None:
        g = self.guidance
        if g:  # the firmware's measurement (the compass heading in a waypoint mission)
            yaw = g["m_heading"] if self._navigating() else 0.0
            self._send(self.m.attitude_send, self._boot_ms(), 0.0, g["m_pitch"], yaw, 0.0, g["m_pitch_rate"], 0.0)

    @staticmethod
    def _psi(tr: dict) -> float:
        """Heading from north, clockwise (a log from before issue 12 has none: the plane's east)."""
        return tr.get("s_psi", math.pi / 2) if "s_east" in tr else math.pi / 2

    @classmethod
    def _velocity_ned(cls, tr: dict) -> tuple[float, float, float]:
        """(north, east, down) velocity over ground, m/s: the truth's inertial speed along the heading
        (the along-heading current included) plus the current across it (the vehicle does not slip)."""
        psi = cls._psi(tr)
        along, down = tr["s_V"] * math.cos(tr["s_gamma"]), -tr["s_V"] * math.sin(tr["s_gamma"])
        across = tr["s_u_c"] * math.cos(psi) - tr.get("s_v_c", 0.0) * math.sin(psi)  # to the right of the heading
        return (along * math.cos(psi) - across * math.sin(psi), along * math.sin(psi) + across * math.cos(psi), down)

    @staticmethod
    def _east_north(tr: dict) -> tuple[float, float]:
        return (tr["s_east"], tr["s_north"]) if "s_east" in tr else (tr["s_x"], 0.0)

    def _global_position(self) -> None:
        tr = self.truth
        if not tr:
            return
        lat, lon = (float(a) for a in en_to_latlon(*self._east_north(tr), self.lat0, self.lon0))
        alt_mm = int(round(-tr["s_depth"] * 1000))
        vn, ve, vd = self._velocity_ned(tr)
        hdg = int(round(math.degrees(self._psi(tr)) * 100)) % 36000
        self._send(self.m.global_position_int_send, self._boot_ms(), int(round(lat * 1e7)), int(round(lon * 1e7)),
                   alt_mm, alt_mm, int(round(vn * 100)), int(round(ve * 100)), int(round(vd * 100)), hdg)

    def _local_position(self) -> None:
        tr = self.truth
        if tr:
            east, north = self._east_north(tr)
            vn, ve, vd = self._velocity_ned(tr)
            self._send(self.m.local_position_ned_send, self._boot_ms(), north, east, tr["s_depth"], vn, ve, vd)

    def _vfr_hud(self) -> None:
        tr = self.truth
        if tr:
            vn, ve, vd = self._velocity_ned(tr)
            heading = int(round(math.degrees(self._psi(tr)))) % 360
            self._send(self.m.vfr_hud_send, tr["s_V_r"], math.hypot(vn, ve), heading, 0, -tr["s_depth"], -vd)

    def _named_values(self) -> None:
        g, tr = self.guidance, self.truth
        vals = []
        if g:
            vals += [("mass_pos", g["m_mass_position"]), ("pump_vol", g["m_pump_volume"]), ("u_c_est", g["x_u_c"]),
                     ("w_c_est", g["x_w_c"]), ("alpha_est", g["x_alpha"]),
                     # what it has learnt, as GUIDANCE_ID says it: C_D0 as a fraction of the file's less 1, m^3
                     ("drag_est", g["x_C_D0"] / self.v.C_D0 - 1.0), ("ballast", g["x_ballast"]),
                     # and the polar shape flown, as GUIDANCE_POLAR says it (fractions of the file's less 1)
                     ("K_est", g["x_K"] / self.v.K - 1.0), ("lift_est", g["x_lift_scale"] - 1.0),
                     ("alpha_sig", g["x_alpha_sigma"]), ("mass_trim", g["x_mass_trim"])]
        if tr:
            vals += [("pitch_true", tr["s_theta"]), ("alpha_true", tr["s_alpha"])]
        for name, val in vals:
            self._send(self.m.named_value_float_send, self._boot_ms(), name.encode(), float(val))

    # --- requests from the ground station ---------------------------------------------------
    def poll(self) -> int:
        """Answers every request waiting on the link; returns how many were read."""
        n = 0
        while True:
            msg = self.conn.recv_match(blocking=False)
            if msg is None:
                return n
            n += 1
            handler = getattr(self, f"_on_{msg.get_type().lower()}", None)
            if handler is not None:
                handler(msg)
                self.answered[msg.get_type()] = self.answered.get(msg.get_type(), 0) + 1

    def _param_value(self, index: int) -> None:
        name, val = self.params[index]
        self._send(self.m.param_value_send, name.encode(), val, mav.MAV_PARAM_TYPE_REAL32, len(self.params), index)

    def _on_param_request_list(self, _msg) -> None:
        for i in range(len(self.params)):
            self._param_value(i)

    def _on_param_request_read(self, msg) -> None:
        pid = _param_id(msg)
        names = [n for n, _ in self.params]
        if msg.param_index >= 0 and msg.param_index < len(names):
            self._param_value(msg.param_index)
        elif pid in names:
            self._param_value(names.index(pid))

    def _on_param_set(self, msg) -> None:
        pid = _param_id(msg)
        names = [n for n, _ in self.params]
        if pid in names:
            self._param_value(names.index(pid))  # the unchanged value: the set did not take
        self._send(self.m.statustext_send, mav.MAV_SEVERITY_WARNING,
                   f"{pid}: read-only (bridge is a window)".encode()[:50])

    def _on_request_data_stream(self, msg) -> None:
        groups = list(STREAM_GROUPS) if msg.req_stream_id == mav.MAV_DATA_STREAM_ALL else [msg.req_stream_id]
        for gid in groups:
            for name in STREAM_GROUPS.get(gid, ()):
                if name not in ALWAYS:
                    self.rates[name] = float(msg.req_message_rate) if msg.start_stop else 0.0

    def _on_mission_request_list(self, msg) -> None:
        mavlink_nav.mission_count(self, msg)

    def _on_mission_request_int(self, msg) -> None:
        mavlink_nav.mission_item(self, msg)

    def _on_mission_request(self, msg) -> None:  # the older request: answered with the INT item too
        mavlink_nav.mission_item(self, msg)

    def _on_file_transfer_protocol(self, msg) -> None:
        """MAVLink FTP is not offered (parameters come by PARAM_REQUEST_LIST): every request gets
        a NAK FileNotFound, so a ground station that tries FTP first falls back at once."""
        import struct
        req = bytes(msg.payload)
        seq, session, opcode = struct.unpack_from("<HBB", req)
        nak = struct.pack("<HBBBBBBI", (seq + 1) & 0xFFFF, session, 129, 1, opcode, 0, 0, 0) + bytes([10])
        self._send(self.m.file_transfer_protocol_send, 0, msg.get_srcSystem(), msg.get_srcComponent(),
                   list(nak.ljust(251, b"\0")))

    def _on_set_mode(self, _msg) -> None:
        self._send(self.m.statustext_send, mav.MAV_SEVERITY_WARNING, b"set mode denied: the bridge is read-only")

    def _ack(self, msg, result: int) -> None:
        self._send(self.m.command_ack_send, msg.command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent())

    def _on_command_long(self, msg) -> None:
        self._ack(msg, self._command(msg.command, msg.param1, msg.param2))

    def _on_command_int(self, msg) -> None:
        self._ack(msg, self._command(msg.command, msg.param1, msg.param2))

    def _message_name(self, msg_id: float) -> str | None:
        cls = mav.mavlink_map.get(int(msg_id))
        return cls.msgname if cls else None

    def _command(self, cmd: int, p1: float, p2: float) -> int:
        if cmd not in READ_ONLY_COMMANDS:
            return mav.MAV_RESULT_DENIED  # would change the flight, or is unknown to a window
        if cmd == mav.MAV_CMD_SET_MESSAGE_INTERVAL:
            name = self._message_name(p1)
            if name not in DEFAULT_RATES or name in ALWAYS:
                return mav.MAV_RESULT_UNSUPPORTED if name not in DEFAULT_RATES else mav.MAV_RESULT_DENIED
            self.rates[name] = (DEFAULT_RATES[name] if p2 == 0 else 0.0 if p2 < 0 else 1e6 / p2)
            return mav.MAV_RESULT_ACCEPTED
        if cmd == mav.MAV_CMD_GET_MESSAGE_INTERVAL:
            name = self._message_name(p1)
            hz = self.rates.get(name, 0.0) if name else 0.0
            self._send(self.m.message_interval_send, int(p1), int(1e6 / hz) if hz > 0 else -1)
            return mav.MAV_RESULT_ACCEPTED
        if cmd in (mav.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES,) or (
                cmd == mav.MAV_CMD_REQUEST_MESSAGE and int(p1) == mav.MAVLINK_MSG_ID_AUTOPILOT_VERSION):
            self.send_autopilot_version()
            return mav.MAV_RESULT_ACCEPTED
        if cmd == mav.MAV_CMD_GET_HOME_POSITION:
            self._home_position()
            return mav.MAV_RESULT_ACCEPTED
        if cmd == mav.MAV_CMD_REQUEST_PROTOCOL_VERSION:
            return mav.MAV_RESULT_UNSUPPORTED
        # MAV_CMD_REQUEST_MESSAGE: the messages this vehicle can send once
        once = {mav.MAVLINK_MSG_ID_AVAILABLE_MODES: lambda: self.send_available_modes(int(p2)),
                mav.MAVLINK_MSG_ID_CURRENT_MODE: self._send_current_mode,
                mav.MAVLINK_MSG_ID_HOME_POSITION: self._home_position,
                mav.MAVLINK_MSG_ID_SYSTEM_TIME: self._system_time, mav.MAVLINK_MSG_ID_SYS_STATUS: self._sys_status,
                mav.MAVLINK_MSG_ID_BATTERY_STATUS: self._battery_status, mav.MAVLINK_MSG_ID_HEARTBEAT: self._heartbeat}
        fn = once.get(int(p1))
        if fn is None:
            return mav.MAV_RESULT_UNSUPPORTED
        fn()
        return mav.MAV_RESULT_ACCEPTED

    def send_autopilot_version(self) -> None:
        from .. import __version__
        major, minor, patch = (int(x) for x in (__version__.split(".") + ["0", "0"])[:3])
        caps = mav.MAV_PROTOCOL_CAPABILITY_MAVLINK2 | mav.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT \
            | mav.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
        sw = (major << 24) | (minor << 16) | (patch << 8) | 0xFF  # FIRMWARE_VERSION_TYPE_OFFICIAL
        uid = int(self.v.sha256[:16], 16)  # the vehicle file's hash: the tables this glider flies
        self._send(self.m.autopilot_version_send, caps, sw, 0, 0, 0, [0] * 8, [0] * 8, [0] * 8, 0, 0, uid)


def _replay_sleep(t: float, t0: float, wall0: float, speed: float) -> None:
    if math.isfinite(speed):
        lag = (t - t0) / speed - (time.monotonic() - wall0)
        if lag > 0:
            time.sleep(lag)


def logged_mission(tables):
    """The mission the firmware accepted, from the log's CAN0 frames (None without an upload)."""
    from ..mission_block import accepted_mission
    return accepted_mission((r["message"], r) for r in tables.rows.get("CAN0", []) if r.get("status") == "ok")


def replay(tables, target: str, speed: float = 1.0, vehicle: str | None = None, linger_s: float = 0.0,
           **kw) -> dict:
    """Stream a read log (LogTables); speed = sim seconds per wall second (inf: as fast as the
    bridge's max_rate lets a receiver keep up). linger_s: keep answering requests this long after
    the last sample (a ground station connecting late still gets its parameters)."""
    if not (speed > 0):
        raise ValueError(f"--speed must be positive, got {speed}")
    b = Bridge(target, vehicle=vehicle, mission=logged_mission(tables), **kw)
    truth = {round(r["sim_time"], 3): r for r in tables.rows.get("TRUTH", [])}
    guid = {round(r["sim_time"], 3): r for r in tables.rows.get("GUIDANCE", [])}
    times = sorted(set(truth) | set(guid))
    if not times:
        raise ValueError("the log has no TRUTH or GUIDANCE messages to stream")
    wall0, t0 = time.monotonic(), times[0]
    for t in times:
        _replay_sleep(t, t0, wall0, speed)
        b.send_state(t, truth.get(t), guid.get(t))
    t_end = time.monotonic() + linger_s
    while time.monotonic() < t_end:
        if b.poll() == 0:
            time.sleep(0.01)
    return {"sent": b.sent, "answered": b.answered}


def live(target: str, lcm_url: str | None = None, duration_s: float | None = None, vehicle: str | None = None,
         **kw) -> dict:
    import lcm
    from gg_lcm import guidance_state_t, plant_truth_t
    from .logs import _fields
    b = Bridge(target, vehicle=vehicle, **kw)
    from ..lcm_open import open_lcm
    lc = open_lcm(lcm_url)
    state = {"truth": None}

    def on_truth(_c, data):
        state["truth"] = _fields(plant_truth_t.decode(data))

    def on_guidance(_c, data):
        g = _fields(guidance_state_t.decode(data))
        b.send_state(g["sim_time"], state["truth"], g)
    from gg_lcm import can_batch_t
    from ..can_codec import load_db
    from ..mission_block import ACK, BAND, HEADER, WAYPOINT, accepted_mission
    db, upload = load_db(), []

    def on_can(_c, data):  # the mission as uploaded and acknowledged on the bus
        for f in can_batch_t.decode(data).frames:
            try:
                msg = db.get_message_by_frame_id(f.id)
            except KeyError:
                continue
            if msg.name in (HEADER, BAND, WAYPOINT, ACK):
                upload.append((msg.name, msg.decode(bytes(f.data[:8]), decode_choices=False)))
                if msg.name == ACK:
                    b.mission = accepted_mission(upload) or b.mission
    lc.subscribe("TRUTH", on_truth)
    lc.subscribe("GUIDANCE", on_guidance)
    lc.subscribe("CAN0", on_can)
    t_end = None if duration_s is None else time.monotonic() + duration_s
    try:
        while t_end is None or time.monotonic() < t_end:
            lc.handle_timeout(100)
            b.poll()
    except KeyboardInterrupt:
        pass
    return {"sent": b.sent, "answered": b.answered}
