"""The plant's side of the lockstep protocol (the firmware's side is gg::Lockstep): each step the
plant sends its sensor frames and SIM_TICK as one batch, waits for the firmware's STEP_DONE (a
wall-clock guard fails loudly instead of hanging), and keeps the commands and status the
firmware sent on the way. Every frame crosses a real python-can bus in DBC frames; faults act
on the frames as they cross."""
from __future__ import annotations

import math
import signal
import time

import can

from glider_tools.can_codec import Checker, Encoder, load_db
from glider_tools.lcm_open import open_lcm
from glider_tools.mission_spec import spec

from .bus.lcm_can import encode_batch
from .faults import FaultInjector
from .mission_upload import mission_block, upload
from .recording import Recorder
from .result import SilError
from .sensors import Sensors
from .targets import FIRMWARE_NODE, PLANT_NODE, start_host, start_qemu, stop


RETRANSMIT_S = 0.5  # s of wall time without the step's STEP_DONE before its frames are sent again


class PlantLockstep:
    """Per step k: send_sensors(k) (the firmware's turn starts), then await_step_done(k). A step
    whose answer does not come within RETRANSMIT_S is sent again, the same frames (the firmware
    answers a repeated tick with its last answer, gg::Lockstep), until step_timeout_s: a lost
    tick, a lost or corrupted STEP_DONE and a firmware that starts late cost a retransmission."""

    def __init__(self, sc, out, guidance: str, firmware, lcm_url: str | None, step_timeout_s: float,
                 target: str, rec: Recorder, faults: FaultInjector, initial_commands: dict, limits: dict):
        self.sc, self.step_timeout_s, self.rec, self.faults, db = sc, step_timeout_s, rec, faults, load_db()
        self.enc, self.checker = Encoder(db), Checker(db)
        self.msg_by_id = {m.frame_id: m.name for m in db.messages}
        self.hint_every = int(db.get_message_by_name("CURRENT_HINT").dbc.attributes["GGCycleSteps"].value)
        self.step = 0  # the step being flown (stamps GUIDANCE_EVENT's transitions)
        self.mission = mission_block(sc, guidance)  # uploaded before the first step (upload_mission)
        # A reading beyond its signal's range in the DBC saturates at the range's end, as a real
        # sensor's output does (the DBC is the one place that says what a frame may carry).
        self.ranges = {(m.name, s.name): (s.minimum, s.maximum) for m in db.messages for s in m.signals}
        self.sensors = Sensors(sc.sensors, sc.seed)
        self.status = {"mode": 0, "theta_target": 0.0, "u_c_est": 0.0, "w_c_est": 0.0, "waypoint": 0, "reached": 0,
                       "heading_target": 0.0, "cross_track": 0.0, "dac_east": 0.0, "dac_north": 0.0, "dac_surfacings": 0}
        self.commands = dict(initial_commands)
        self.limits = limits  # (lo, hi) by actuator: every command is audited against them (issue 11)
        self.command_audit = {"commands": 0, "non_finite": 0, "out_of_limits": 0}
        self.frames_sent = 0  # frames put on the bus (after drop faults; retransmissions, uploads included)
        self.tx: list = []       # the frames of the step being sent, SIM_TICK last
        self.intended: list = []  # the frames of the step being sent, as meant (before faults)
        self.sent: list = []      # the frames of the step sent last, as meant (sent again if unanswered)
        self.retransmits = self.restarts = 0
        self.answered = False        # the firmware (process) running now has answered a step
        self.frames_unanswered = 0   # frames sent while it had not: it may not have been listening yet
        self.delayed: list = []  # held back one step by a "delay" fault
        self.rx: list = []       # the firmware's frames of this step (logged as one batch, PIL)
        self.split = {"plant": 0.0, "codec": 0.0, "bus": 0.0, "firmware": 0.0, "record": 0.0}
        if target == "host":
            # One LCM socket for the CAN channel and the telemetry: messages are dispatched in the
            # order they were sent, and a step costs one datagram per direction on CAN0 (a batch).
            self.lc = open_lcm(lcm_url)
            self.bus = can.Bus(interface="lcm", channel="CAN0", lcm_instance=self.lc, node_id=PLANT_NODE)
            self.lc.subscribe("GUIDANCE", rec.guidance)
            self.lc.subscribe("CAN0", rec.event)  # the bus as it is, both directions (our own batches loop back)
            self._start_host = lambda append: start_host(firmware, lcm_url, out / "firmware.log", append)
            self.fw = self._start_host(False)
        else:  # processor in the loop: the flight image under QEMU, SLCAN on its UART, no LCM
            if any(f.kind == "restart" for f in faults.faults):
                raise SilError("a restart fault needs the host target")
            self.lc = None
            self.fw, self.bus = start_qemu(firmware, out / "firmware.log")

    @property
    def mode(self) -> str:
        return spec().mode_name(self.status["mode"])

    def clamp(self, message: str, signal: str, value: float) -> float:
        return min(max(value, self.ranges[(message, signal)][0]), self.ranges[(message, signal)][1])

    # --- 1. sensors -> frames, then the tick, as one batch -------------------------------------
    def _frame(self, name, values, step, t):
        tc = time.perf_counter()
        fid, clean = self.enc.encode(name, values)
        action, data = self.faults.outgoing(name, clean, step)
        self.split["codec"] += time.perf_counter() - tc
        # a retransmission sends the frames as they were meant (the fault hit one transmission)
        meant = can.Message(timestamp=t, arbitration_id=fid, data=clean, is_extended_id=False)
        self.intended.append(meant)
        if action == "drop":
            return
        if action == "send" and data is clean:  # as meant: the same frame (only a delayed one is restamped)
            self.tx.append(meant)
            return
        msg = can.Message(timestamp=t, arbitration_id=fid, data=data, is_extended_id=False)
        (self.delayed if action == "delay" else self.tx).append(msg)

    def restart_firmware(self) -> None:
        """A reset: the firmware process is killed (no state survives) and started again, given its
        mission, and sent the step as any first step. The plant forgets the old process's counters
        (a real receiver resynchronises on the next cycle's frame); the recorder keeps its counts."""
        self.fw.kill()
        self.fw.wait()
        self.drain()  # its last GUIDANCE, if it was still in the socket
        self.rec.firmware_restarted()
        self.checker.last.clear()
        self.fw = self._start_host(True)
        self.restarts += 1
        self.answered = False
        time.sleep(0.05)  # let it subscribe, as at the start of a run (a late one costs a retransmission)
        self.upload_mission()  # nothing survives a restart: the mission is uploaded again

    def upload_mission(self) -> None:
        """The scenario's mission over the bus (mission_upload.py); a refusal raises SilError."""
        upload(self, self.mission, self.step_timeout_s, self.step * self.sc.dt)
        self.answered = True

    def send_sensors(self, step: int, s) -> None:
        sc, faults, send, clamp = self.sc, self.faults, self._frame, self.clamp
        if faults.restart_due(step):
            self.restart_firmware()
        t = step * sc.dt
        self.rec.sim_us = int(round(t * 1e6))
        r = self.sensors.read(s)
        depth = faults.sensor("depth", r.depth, step)
        pitch = faults.sensor("pitch", r.pitch, step)
        prate = faults.sensor("pitch_rate", r.pitch_rate, step)
        for msg in self.delayed:  # held back one step: they go out first
            msg.timestamp = t
            self.tx.append(msg)
        self.delayed.clear()
        ok = lambda x: x == x  # noqa: E731  (NaN is sent as invalid)
        send("NAV_DEPTH", {"depth": clamp("NAV_DEPTH", "depth", depth if ok(depth) else 0.0), "valid": int(ok(depth))},
             step, t)
        send("NAV_ATTITUDE", {"pitch": clamp("NAV_ATTITUDE", "pitch", pitch if ok(pitch) else 0.0),
                              "pitch_rate": clamp("NAV_ATTITUDE", "pitch_rate", prate if ok(prate) else 0.0),
                              "valid": int(ok(pitch) and ok(prate))}, step, t)
        if r.flow is not None:
            send("NAV_FLOW", {"speed": clamp("NAV_FLOW", "speed", r.flow[0]), "aoa": r.flow[1], "valid": 1}, step, t)
        if r.gps_x is not None:
            send("NAV_GPS", {"x": r.gps_x, "valid": 1}, step, t)
            if r.gps_north is not None:
                send("NAV_GPS_NORTH", {"y": r.gps_north, "valid": 1}, step, t)
        if r.heading is not None:
            heading = faults.sensor("heading", r.heading, step)
            send("NAV_HEADING", {"heading": clamp("NAV_HEADING", "heading", heading if ok(heading) else 0.0),
                                 "valid": int(ok(heading))}, step, t)
        send("ACT_FEEDBACK", {"mass_position": clamp("ACT_FEEDBACK", "mass_position", r.mass_position),
                              "pump_volume": clamp("ACT_FEEDBACK", "pump_volume", r.pump_volume), "valid": 1}, step, t)
        if sc.current_hint and step % self.hint_every == 0:
            u_c, w_c = sc.current.at(s.z)
            send("CURRENT_HINT", {"u_c": u_c, "w_c": w_c, "sigma": sc.hint_sigma, "valid_u": 1, "valid_w": 1}, step, t)
        send("SIM_TICK", {"sim_time_ms": int(round(t * 1000)), "step": step & 0xFFFF}, step, t)
        tb = time.perf_counter()
        self.put_on_bus(self.tx)
        self.tx, self.sent, self.intended = [], self.intended, []
        self.split["bus"] += time.perf_counter() - tb

    def put_on_bus(self, frames: list) -> None:
        self.frames_sent += len(frames)
        if not self.answered:
            self.frames_unanswered += len(frames)
        if self.lc is not None:
            self.bus.send_batch(frames)
        else:  # SLCAN: frame by frame; the log gets the batch as it would be on CAN0
            for msg in frames:
                self.bus.send(msg)
            self.rec.event("CAN0", encode_batch(frames, PLANT_NODE))
        for msg in frames:
            self.rec.frame(msg, from_firmware=False)

    # --- 2. wait for STEP_DONE of this step (wall-clock guard) -------------------------------
    def exited_how(self) -> str:
        code = self.fw.returncode
        if code < 0:
            try:
                return f"was killed by signal {signal.Signals(-code).name}"
            except ValueError:
                return f"was killed by signal {-code}"
        return f"exited with code {code}"

    def _receive(self, step: int, t: float, deadline: float) -> can.Message:
        resend_at = time.perf_counter() + RETRANSMIT_S
        while True:
            now = time.perf_counter()
            left = deadline - now
            if left <= 0:
                raise SilError(f"firmware did not answer step {step} (t = {t:.1f} s) within {self.step_timeout_s} s"
                               + (f" and {self.retransmits} retransmissions" if self.retransmits else "")
                               + ("" if self.fw.poll() is None else f"; it {self.exited_how()}"))
            if now >= resend_at:  # no STEP_DONE yet: the tick or the answer was lost, or the firmware is late
                self.put_on_bus(self.sent)
                self.retransmits += 1
                resend_at = now + RETRANSMIT_S
            msg = self.bus.recv(timeout=min(left, resend_at - now, 0.2))
            if msg is None:
                if self.fw.poll() is not None:
                    raise SilError(f"firmware {self.exited_how()} at step {step} (t = {t:.1f} s)")
                continue
            if self.lc is None:
                if msg.arbitration_id == 0 and msg.dlc == 0:
                    continue  # python-can's slcan returns the firmware's acknowledgements as empty frames
                self.rx.append(msg)
            return msg

    def _audited(self, actuator: str, value: float) -> float:
        a = self.command_audit
        a["commands"] += 1
        lo, hi = self.limits[actuator]
        if not math.isfinite(value):
            a["non_finite"] += 1
        elif not lo - 1e-9 <= value <= hi + 1e-9:  # 1e-9: below one LSB of either signal
            a["out_of_limits"] += 1
        return value

    def _apply(self, d) -> bool:
        """Keeps what a checked firmware frame says; True at STEP_DONE."""
        status, commands = self.status, self.commands
        if d.name == "CMD_MASS":
            commands["mass"] = self._audited("mass", d.values["mass_position"])
        elif d.name == "CMD_PUMP":
            commands["pump"] = self._audited("pump", d.values["pump_volume"])
            commands["drop"] = commands.get("drop", False) or bool(d.values["drop_weight"])
        elif d.name == "CMD_RUDDER":
            commands["rudder"] = self._audited("rudder", d.values["rudder"])
        elif d.name == "GUIDANCE_NAV":  # waypoint missions
            status.update(waypoint=int(d.values["waypoint"]), reached=int(d.values["reached"]),
                          heading_target=d.values["heading_target"], cross_track=d.values["cross_track"])
        elif d.name == "GUIDANCE_DAC":
            status.update(dac_east=d.values["dac_east"], dac_north=d.values["dac_north"],
                          dac_surfacings=int(d.values["surfacings"]))
        elif d.name == "GUIDANCE_STATUS":
            status["mode"], status["theta_target"] = int(d.values["mode"]), d.values["theta_target"]
        elif d.name == "GUIDANCE_EST":
            status["u_c_est"], status["w_c_est"] = d.values["u_c_est"], d.values["w_c_est"]
        elif d.name == "GUIDANCE_EVENT" and self.lc is None:
            # Under QEMU there is no GUIDANCE telemetry: the transitions come from the bus.
            self.rec.can_event(self.step * self.sc.dt, d.values)
        return d.name == "STEP_DONE"

    def await_step_done(self, step: int) -> None:
        t = step * self.sc.dt
        self.step = step
        tw = time.perf_counter()
        deadline = tw + self.step_timeout_s
        n_guidance = self.rec.guidance_count
        codec0 = self.split["codec"]
        while True:
            msg = self._receive(step, t, deadline)
            msg.timestamp = t
            name = self.msg_by_id.get(msg.arbitration_id)
            if name is not None:
                msg.data = self.faults.incoming(name, msg.data, step)
            self.rec.frame(msg, from_firmware=True)
            tc = time.perf_counter()
            d = self.checker.check(msg.arbitration_id, bytes(msg.data))
            self.split["codec"] += time.perf_counter() - tc
            if d.status == "ok" and self._apply(d) and int(d.values["step"]) == (step & 0xFFFF):
                self.split["firmware"] += d.values["cost"] * 1e-9
                self.answered = True
                break
        if self.lc is None:
            self.rec.event("CAN0", encode_batch(self.rx, FIRMWARE_NODE))
            self.rx.clear()
        # The firmware publishes one GUIDANCE message per step before STEP_DONE, from another
        # socket: make sure it is in, so the event log's order does not depend on timing.
        t_g = time.perf_counter()
        while self.lc is not None and self.rec.guidance_count == n_guidance and time.perf_counter() - t_g < 1.0:
            try:
                self.lc.handle_timeout(50)
            except OSError:  # interrupted by a signal (EINTR): try again
                pass
        self.split["bus"] += time.perf_counter() - tw - (self.split["codec"] - codec0)  # codec counted apart

    def rx_counts(self) -> dict:
        """The plant's counts of what reached it: frames by checker status, and LCM datagrams on
        CAN0 or GUIDANCE that were not their type (counted and dropped)."""
        bad = getattr(self.bus, "undecodable", 0) + self.rec.undecodable
        return self.checker.stats.as_dict() | {"malformed_datagrams": bad, "retransmits": self.retransmits}

    def publish_truth(self, data: bytes) -> None:
        self.lc is not None and self.lc.publish("TRUTH", data)

    def drain(self) -> None:
        """Dispatch what already arrived: after a repeated last step, its fresh GUIDANCE (counting the
        repeated frames) is still in the socket (the summary missed 6 of 41602, frame_loss_10pc)."""
        while self.lc is not None:
            try:
                if self.lc.handle_timeout(0) <= 0:
                    return
            except OSError:  # interrupted by a signal (EINTR): try again
                pass

    def close(self) -> None:
        stop(self.fw)
        self.bus.shutdown()
