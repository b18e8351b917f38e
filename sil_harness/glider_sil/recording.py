"""A run's records: the LCM event log (truth, guidance telemetry and the CAN channel, stamped in
sim time), the candump log, the trace for plots and summary, and the firmware's own view from
its GUIDANCE messages (mode transitions with their reasons, its frame counters)."""
from __future__ import annotations

import struct
from pathlib import Path

import can
import lcm

from glider_tools.mission_spec import spec
from gg_lcm import guidance_state_t, plant_truth_t

from .result import Trace


CAN_CHANNEL = "can0"  # the one bus, named as SocketCAN would (log2asc maps it to ASC channel 1)


class CandumpWriter(can.CanutilsLogWriter):
    """python-can's candump writer, with a fast path for the bus's only kind of frame (classic,
    11-bit, data): the line on_message_received would write, without building a Message for it
    (10 a step; tests/sil/test_recording.py compares the two on every kind of frame)."""

    def write_frame(self, timestamp: float, arbitration_id: int, data, is_rx: bool) -> None:
        if self.last_timestamp is None:
            self.last_timestamp = timestamp or 0.0
        if timestamp < self.last_timestamp:  # as on_message_received: never back in time
            timestamp = self.last_timestamp
        self.file.write(f"({timestamp:f}) {CAN_CHANNEL} {arbitration_id:03X}#{bytes(data).hex().upper()}"
                        f"{' R' if is_rx else ' T'}\n")


class Recorder:
    def __init__(self, out: Path, epoch_s: float = 0.0):
        self.event_log = lcm.EventLog(str(out / "run.lcmlog"), "w", overwrite=True)
        # candump format: one channel name for the bus, direction from the firmware's view (R: it
        # receives, the plant's frames; T: it sends), absolute time (the scenario's epoch + sim time).
        self.candump = CandumpWriter(str(out / "can.log"), channel=CAN_CHANNEL)
        self.epoch_s = epoch_s
        self.trace = Trace()
        self.sim_us = 0  # stamp of the events logged as they arrive
        self.guidance_count = 0
        self.transitions: list[dict] = []
        self.undecodable = 0
        self._last_guidance: guidance_state_t | None = None
        self._rx_before_restart: dict = {}  # the frame counts of firmware processes restarted since
        self._event_count = 0  # GUIDANCE_EVENT's transition count last seen

    # --- events as they arrive --------------------------------------------------------------
    def event(self, channel: str, data: bytes) -> None:
        self.event_log.write_event(self.sim_us, channel, data)

    def frame(self, msg: can.Message, from_firmware: bool) -> None:
        self.candump.write_frame(self.epoch_s + msg.timestamp, msg.arbitration_id, msg.data, not from_firmware)

    def guidance(self, channel: str, data: bytes) -> None:
        """A GUIDANCE message: logged, and read for the firmware's transitions (mode, last_reason
        and the transition count tell each one) and its counters."""
        self.event(channel, data)
        self.guidance_count += 1
        try:
            m = guidance_state_t.decode(data)
        except (ValueError, struct.error):  # not a guidance_state_t (logged, counted, not read)
            self.undecodable += 1
            return
        prev = self._last_guidance
        count_before = prev.transitions if prev else 0
        if m.transitions > count_before:
            s = spec()
            entry = {"t": round(m.sim_time, 3), "from": s.mode_name(prev.mode if prev else 0),
                     "to": s.mode_name(m.mode), "reason": s.reason_text(m.last_reason)}
            if m.transitions - count_before > 1:  # several in one step: only the last is seen
                entry["unseen_before"] = m.transitions - count_before - 1
            self.transitions.append(entry)
        self._last_guidance = m

    def can_event(self, t: float, v: dict) -> None:
        """A GUIDANCE_EVENT frame (the transitions of a run without GUIDANCE telemetry: PIL)."""
        s = spec()
        entry = {"t": round(t, 3), "from": s.mode_name(int(v["from_mode"])), "to": s.mode_name(int(v["to_mode"])),
                 "reason": s.reason_text(int(v["reason"]))}
        count = int(v["transitions"])
        if count - self._event_count > 1:
            entry["unseen_before"] = count - self._event_count - 1
        self._event_count = count
        self.transitions.append(entry)

    def firmware_restarted(self) -> None:
        """The firmware was restarted: its counters and transition count start again from zero."""
        self._rx_before_restart = self.firmware_rx()
        self._last_guidance = None

    def firmware_rx(self) -> dict:
        """The firmware's counts of the plant's frames, over every process the run started."""
        m, before = self._last_guidance, self._rx_before_restart
        if m is None:
            return dict(before)
        now = {"ok": m.rx_ok, "bad_crc": m.rx_bad_crc, "repeat": m.rx_repeat, "gap": m.rx_gap,
               "out_of_sequence": m.rx_out_of_sequence, "unknown_id": m.rx_unknown, "bad_length": m.rx_bad_length}
        return {k: v + before.get(k, 0) for k, v in now.items()}

    # --- the step's record -------------------------------------------------------------------
    def truth(self, step: int, t: float, plant, u_c: float, w_c: float, stall_alpha: float, energy_J: float,
              power_W: float, v_c: float = 0.0) -> bytes:
        s = plant.s
        V, gamma = plant.inertial_velocity()
        m = plant_truth_t()
        m.utime, m.sim_time, m.step = int(round((self.epoch_s + t) * 1e6)), s.t, step
        m.s_x, m.s_depth, m.s_theta, m.s_q = s.x, s.z, s.theta, s.q
        m.s_u, m.s_w, m.s_V_r, m.s_gamma_r, m.s_alpha = s.u, s.w, s.V_r, s.gamma_r, s.alpha
        m.s_V, m.s_gamma, m.s_u_c, m.s_w_c = V, gamma, u_c, w_c
        m.s_mass_position, m.s_pump_volume = s.r1x, s.pump_volume
        m.s_m_net, m.s_stalled = plant.m_net(s.pump_volume), abs(s.alpha) > stall_alpha
        m.s_energy_J, m.s_power_W = energy_J, power_W
        m.s_east, m.s_north, m.s_psi, m.s_v_c = s.east, s.north, s.psi, v_c
        data = m.encode()
        self.event_log.write_event(int(round(t * 1e6)), "TRUTH", data)  # the event log runs in sim time
        return data

    def trace_step(self, s, status: dict, u_c: float, w_c: float, mode: str, cur=None) -> None:
        tr = self.trace
        tr.t.append(s.t)
        tr.x.append(s.x)
        tr.z.append(s.z)
        tr.theta.append(s.theta)
        tr.theta_target.append(status["theta_target"])
        tr.alpha.append(s.alpha)
        tr.r1x.append(s.r1x)
        tr.pump.append(s.pump_volume)
        tr.u_c.append(u_c)
        tr.w_c.append(w_c)
        tr.u_c_est.append(status["u_c_est"])
        tr.w_c_est.append(status["w_c_est"])
        tr.mode.append(mode)
        tr.east.append(s.east)
        tr.north.append(s.north)
        tr.psi.append(s.psi)
        if cur is not None:  # a waypoint mission: the true current and the firmware's navigation state
            tr.cur_east.append(cur[0])
            tr.cur_north.append(cur[1])
            tr.waypoint.append(status["waypoint"])
            tr.dac_east.append(status["dac_east"])
            tr.dac_north.append(status["dac_north"])
            tr.dac_count.append(status["dac_surfacings"])

    def close(self) -> None:
        self.candump.stop()
        self.event_log.close()
