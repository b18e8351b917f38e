"""The lockstep loop: the plant owns the clock. Each step it reads the sensors, sends their
frames and SIM_TICK (one batch on the bus), waits for the firmware's STEP_DONE (the firmware
runs exactly one step per tick, so results do not depend on wall time; a wall-clock guard fails
loudly instead of hanging), applies the commands and integrates the plant. Everything crosses a
real python-can bus in DBC frames; truth and telemetry go on LCM and into the run's event log.
"""
from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

import can
import lcm

from glider_tools.can_codec import Checker, Encoder, load_db
from glider_tools.vehicle import REPO_ROOT, load_vehicle
from gg_lcm import plant_truth_t

from .bus.lcm_can import encode_batch

from . import actuators
from .faults import FaultInjector
from .plant import Plant
from .scenario import Scenario
from .sensors import Sensors

FIRMWARE = REPO_ROOT / "build" / "host" / "platform" / "host" / "glider_fw"
FLIGHT_IMAGE = REPO_ROOT / "build" / "arm" / "platform" / "cortex_m" / "gg_fw.elf"
# The Cortex-M flight image flies the firmware's default mission (gg::Config in
# firmware/core/mission.hpp; tests/sil/test_pil.py checks these against it).
FLIGHT_IMAGE_MISSION = {"target_depth": 100.0, "dives": 1, "guidance": "optimal"}
TARGETS = ("host", "qemu")
PLANT_NODE, FIRMWARE_NODE = 1, 2
STALL_MIN_SPEED = 0.15  # m/s: below it the flow angle says nothing about the wing
ABORT_WATCH_S = 120.0   # s of sim time the run goes on after an abort that does not surface
MODES = ["INIT", "DIVE", "GLIDE_DOWN", "PULLUP", "GLIDE_UP", "PUSHOVER", "SURFACE", "ABORT", "COMPLETE"]


class SilError(RuntimeError):
    """The run could not finish: the message says why; the logs so far are kept."""


@dataclass
class Trace:
    """Per-step records for the summary and the plots."""
    t: list = field(default_factory=list)
    x: list = field(default_factory=list)
    z: list = field(default_factory=list)
    theta: list = field(default_factory=list)
    theta_target: list = field(default_factory=list)
    alpha: list = field(default_factory=list)
    r1x: list = field(default_factory=list)
    pump: list = field(default_factory=list)
    u_c: list = field(default_factory=list)
    w_c: list = field(default_factory=list)
    u_c_est: list = field(default_factory=list)
    w_c_est: list = field(default_factory=list)
    mode: list = field(default_factory=list)


@dataclass
class RunResult:
    scenario: str
    guidance: str
    trace: Trace
    mode_changes: list
    range_m: float | None
    time_s: float | None
    max_alpha: float
    stalled: bool
    aborted: bool
    surfaced: bool
    steps: int
    sim_time: float
    wall_time: float
    plant_rx: dict
    firmware_rx: dict
    faults: dict
    wall_split: dict
    out_dir: str
    dives: list  # per dive leg: {"start_t", "start_x", "range_m", "time_s"} (range from where it left the surface)
    transitions: list = field(default_factory=list)  # the firmware's own log: {"t", "from", "to", "reason"}
    target: str = "host"  # host: glider_fw on LCM; qemu: the flight image under QEMU (PIL)

    @property
    def speed_factor(self) -> float:
        return self.sim_time / self.wall_time if self.wall_time > 0 else float("inf")


def _initial_state(plant: Plant, sc: Scenario) -> None:
    """The seed's initial glide (inertial V0, gamma0 at the surface, the (L/D)max angle of attack,
    mass at trim, dive volume: glider_tools.optimal_rigid.initial_rigid_state, the start the
    achievable optimum uses too), or at rest at the surface, light."""
    from glider_tools.optimal_rigid import initial_rigid_state
    v, s = plant.v, plant.s
    if sc.initial == "surface_rest":
        s.pump_volume, s.theta, s.floating = v.pump_volume_max, 0.0, True
        s.r1x = v.mm_r1x_min
        return
    from .scenario import inertial_start
    u_c, w_c = sc.current.at(0.0)
    V0, gamma0 = inertial_start(sc)
    V_r, gamma_r, theta, r1x = initial_rigid_state(v, u_c, w_c, V0, gamma0)
    vx, vz = V_r * math.cos(gamma_r), -V_r * math.sin(gamma_r)  # relative to the water, z down
    s.theta = theta
    s.u = vx * math.cos(theta) - vz * math.sin(theta)
    s.w = vx * math.sin(theta) + vz * math.cos(theta)
    s.pump_volume = v.dive_volume
    s.r1x = r1x


def _start_firmware(sc: Scenario, guidance: str, firmware: Path, lcm_url: str | None, log_path: Path):
    args = [str(firmware), "--can", "lcm:CAN0", "--target-depth", str(sc.target_depth), "--dives", str(sc.dives),
            "--guidance", guidance, "--node-id", str(FIRMWARE_NODE), "--idle-exit", "20"]
    if lcm_url:
        args += ["--lcm-url", lcm_url]
    with log_path.open("w") as log:  # the child keeps its own copy of the descriptor
        return subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=log)


def _start_qemu(image: Path, log_path: Path):
    """QEMU mps2-an386 running the flight image, its UART on a loopback TCP socket, and
    python-can's `slcan` bus on that socket (shared/notes: interrupt-driven RX on the board)."""
    import socket
    if shutil.which("qemu-system-arm") is None:
        raise SilError("qemu-system-arm not found (run `make setup`)")
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    with log_path.open("w") as log:
        qemu = subprocess.Popen(["qemu-system-arm", "-M", "mps2-an386", "-nographic", "-monitor", "none",
                                 "-chardev", f"socket,id=c0,host=127.0.0.1,port={port},server=on,wait=off,nodelay=on",
                                 "-serial", "chardev:c0", "-kernel", str(image)],
                                stdout=subprocess.DEVNULL, stderr=log)
    for _ in range(100):
        try:
            bus = can.Bus(interface="slcan", channel=f"socket://127.0.0.1:{port}", sleep_after_open=0)
        except (can.CanError, OSError):
            if qemu.poll() is not None:
                break
            time.sleep(0.05)
            continue
        # pyserial's socket:// leaves Nagle on: the second small write of a step then waits for
        # QEMU's delayed ACK, 44 ms a step (measured). Its socket is private; set it if it is there.
        sock = getattr(getattr(bus, "serialPortOrig", None), "_socket", None)
        if sock is not None:
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        return qemu, bus
    qemu.kill()
    raise SilError(f"QEMU's serial socket on port {port} did not open (see {log_path})")


class _Lockstep:
    """One SIL run. Per step k: wait for STEP_DONE k, apply the commands, integrate, send the
    sensor frames and SIM_TICK of step k+1, and only then record step k (truth, trace, logs):
    the bookkeeping overlaps the firmware's turn instead of lengthening the loop. The order of
    everything that reaches the plant or the firmware is that of strict lockstep."""

    def __init__(self, sc: Scenario, out: Path, guidance: str, firmware: Path, lcm_url: str | None,
                 step_timeout_s: float, target: str = "host"):
        self.sc, self.out, self.step_timeout_s, self.target = sc, out, step_timeout_s, target
        self.v = v = load_vehicle(sc.vehicle)
        db = load_db()
        self.enc, self.checker = Encoder(db), Checker(db)
        self.msg_by_id = {m.frame_id: m.name for m in db.messages}
        self.plant = Plant(v, sc.current, munk_moment=sc.munk_moment)
        _initial_state(self.plant, sc)
        self.mass = actuators.moving_mass(v, self.plant.s.r1x)
        self.pump = actuators.pump(v, self.plant.s.pump_volume)
        self.sensors = Sensors(sc.sensors, sc.seed)
        self.faults = FaultInjector(sc.faults, sc.seed)
        self.event_log = lcm.EventLog(str(out / "run.lcmlog"), "w", overwrite=True)
        self.candump = can.Logger(str(out / "can.log"))
        self.sim_us = 0  # stamp of the events logged as they arrive
        self.guidance_msgs: list = []
        if target == "host":
            # One LCM socket for the CAN channel and the telemetry: messages are dispatched in the
            # order they were sent, and a step costs one datagram per direction on CAN0 (a batch).
            self.lc = lcm.LCM(lcm_url) if lcm_url else lcm.LCM()
            self.bus = can.Bus(interface="lcm", channel="CAN0", lcm_instance=self.lc, node_id=PLANT_NODE)
            self.lc.subscribe("GUIDANCE", self._on_guidance)
            self.lc.subscribe("CAN0", self._log_event)  # the bus as it is, both directions (our own batches loop back)
            self.fw = _start_firmware(sc, guidance, firmware, lcm_url, out / "firmware.log")
        else:  # processor in the loop: the flight image under QEMU, SLCAN on its UART, no LCM
            self.lc = None
            self.fw, self.bus = _start_qemu(firmware, out / "firmware.log")
        self.rx: list = []  # the firmware's frames of this step (logged as one batch, PIL)
        self.trace, self.mode_changes, self.dives = Trace(), [], []
        self.status = {"mode": 0, "theta_target": 0.0, "u_c_est": 0.0, "w_c_est": 0.0}
        self.commands = {"mass": self.plant.s.r1x, "pump": self.plant.s.pump_volume}
        self.tx: list = []       # the frames of the step being sent, SIM_TICK last
        self.delayed: list = []  # held back one step by a "delay" fault
        self.split = {"plant": 0.0, "codec": 0.0, "bus": 0.0, "firmware": 0.0, "record": 0.0}
        self.range_m = self.time_s = None
        self.abort_t = None
        self.max_alpha, self.stalled, self.aborted, self.surfaced = 0.0, False, False, False

    def _log_event(self, channel, data):
        self.event_log.write_event(self.sim_us, channel, data)

    def _on_guidance(self, channel, data):
        self._log_event(channel, data)
        self.guidance_msgs.append(data)

    # 1. Sensors -> frames, then the tick, as one batch.
    def _frame(self, name, values, step, t):
        tc = time.perf_counter()
        fid, data = self.enc.encode(name, values)
        action = self.faults.frame_action(name, step)
        self.split["codec"] += time.perf_counter() - tc
        if action == "drop":
            return
        if action == "corrupt":
            data = bytes((data[0] ^ 0x04,)) + data[1:]
        msg = can.Message(timestamp=t, arbitration_id=fid, data=data, is_extended_id=False)
        (self.delayed if action == "delay" else self.tx).append(msg)

    def send_sensors(self, step: int) -> None:
        sc, s, faults, send = self.sc, self.plant.s, self.faults, self._frame
        t = step * sc.dt
        self.sim_us = int(round(t * 1e6))
        r = self.sensors.read(s)
        depth = faults.sensor("depth", r.depth, step)
        pitch = faults.sensor("pitch", r.pitch, step)
        prate = faults.sensor("pitch_rate", r.pitch_rate, step)
        for msg in self.delayed:  # held back one step: they go out first
            msg.timestamp = t
            self.tx.append(msg)
        self.delayed.clear()
        ok = lambda x: x == x  # noqa: E731  (NaN is sent as invalid)
        send("NAV_DEPTH", {"depth": min(max(depth if ok(depth) else 0.0, -10.0), 645.0), "valid": int(ok(depth))}, step, t)
        send("NAV_ATTITUDE", {"pitch": pitch if ok(pitch) else 0.0, "pitch_rate": min(max(prate if ok(prate) else 0.0, -0.65), 0.65),
                              "valid": int(ok(pitch) and ok(prate))}, step, t)
        if r.flow is not None:
            send("NAV_FLOW", {"speed": min(max(r.flow[0], 0.0), 6.5), "aoa": r.flow[1], "valid": 1}, step, t)
        if r.gps_x is not None:
            send("NAV_GPS", {"x": r.gps_x, "valid": 1}, step, t)
        send("ACT_FEEDBACK", {"mass_position": r.mass_position, "pump_volume": r.pump_volume, "valid": 1}, step, t)
        if sc.current_hint and step % 100 == 0:
            u_c, w_c = sc.current.at(s.z)
            send("CURRENT_HINT", {"u_c": u_c, "w_c": w_c, "sigma": sc.hint_sigma, "valid_u": 1, "valid_w": 1}, step, t)
        send("SIM_TICK", {"sim_time_ms": int(round(t * 1000)), "step": step & 0xFFFF}, step, t)
        tb = time.perf_counter()
        if self.lc is not None:
            self.bus.send_batch(self.tx)
        else:  # SLCAN: frame by frame; the log gets the batch as it would be on CAN0
            for msg in self.tx:
                self.bus.send(msg)
            self._log_event("CAN0", encode_batch(self.tx, PLANT_NODE))
        for msg in self.tx:
            self.candump.on_message_received(msg)
        self.tx.clear()
        self.split["bus"] += time.perf_counter() - tb

    # 2. Wait for STEP_DONE of this step (wall-clock guard).
    def await_step_done(self, step: int) -> None:
        t = step * self.sc.dt
        tw = time.perf_counter()
        deadline = tw + self.step_timeout_s
        n_guidance = len(self.guidance_msgs)
        status, commands, fw = self.status, self.commands, self.fw
        codec0 = self.split["codec"]
        while True:
            left = deadline - time.perf_counter()
            if left <= 0:
                raise SilError(f"firmware did not answer step {step} (t = {t:.1f} s) within {self.step_timeout_s} s"
                               + ("" if fw.poll() is None else f"; it exited with code {fw.returncode}"))
            msg = self.bus.recv(timeout=min(left, 0.2))
            if msg is None:
                if fw.poll() is not None:
                    raise SilError(f"firmware exited with code {fw.returncode} at step {step} (t = {t:.1f} s)")
                continue
            if self.lc is None:
                if msg.arbitration_id == 0 and msg.dlc == 0:
                    continue  # python-can's slcan returns the firmware's acknowledgements as empty frames
                self.rx.append(msg)
            msg.timestamp = t
            name = self.msg_by_id.get(msg.arbitration_id)
            if name is not None and self.faults.corrupt_rx(name, step):
                msg.data = bytearray(msg.data)
                msg.data[1] ^= 0x10
            self.candump.on_message_received(msg)
            tc = time.perf_counter()
            d = self.checker.check(msg.arbitration_id, bytes(msg.data))
            self.split["codec"] += time.perf_counter() - tc
            if d.status != "ok":
                continue
            if d.name == "CMD_MASS":
                commands["mass"] = d.values["mass_position"]
            elif d.name == "CMD_PUMP":
                commands["pump"] = d.values["pump_volume"]
            elif d.name == "GUIDANCE_STATUS":
                status["mode"], status["theta_target"] = int(d.values["mode"]), d.values["theta_target"]
            elif d.name == "GUIDANCE_EST":
                status["u_c_est"], status["w_c_est"] = d.values["u_c_est"], d.values["w_c_est"]
            elif d.name == "STEP_DONE" and int(d.values["step"]) == (step & 0xFFFF):
                self.split["firmware"] += d.values["cost"] * 1e-9
                break
        if self.lc is None:
            self._log_event("CAN0", encode_batch(self.rx, FIRMWARE_NODE))
            self.rx.clear()
        # The firmware publishes one GUIDANCE message per step before STEP_DONE, from another
        # socket: make sure it is in, so the event log's order does not depend on timing.
        t_g = time.perf_counter()
        while self.lc is not None and len(self.guidance_msgs) == n_guidance and time.perf_counter() - t_g < 1.0:
            self.lc.handle_timeout(50)
        self.split["bus"] += time.perf_counter() - tw - (self.split["codec"] - codec0)  # codec counted apart

    @property
    def mode(self) -> str:
        m = self.status["mode"]
        return MODES[m] if m < len(MODES) else str(m)

    # 3. Commands -> actuators -> plant.
    def integrate(self, step: int) -> tuple[float, float]:
        """Returns (x, z) before the step."""
        sc, s, mass, pump = self.sc, self.plant.s, self.mass, self.pump
        t = step * sc.dt
        mode = self.mode
        if not self.mode_changes or self.mode_changes[-1]["mode"] != mode:
            self.mode_changes.append({"t": round(t, 3), "mode": mode})
            if mode == "DIVE":
                self.dives.append({"start_t": t, "start_x": s.x, "range_m": None, "time_s": None})
        tp = time.perf_counter()
        mass.jammed = self.faults.jammed("mass", step)
        pump.jammed = self.faults.jammed("pump", step)
        mass.set_command(self.commands["mass"])
        pump.set_command(self.commands["pump"])
        before = (s.x, s.z)
        h = sc.dt / sc.plant_substeps
        for _ in range(sc.plant_substeps):
            s.r1x = mass.step(h)
            s.pump_volume = pump.step(h)
            self.plant.step(h)
        self.split["plant"] += time.perf_counter() - tp
        return before

    def finished(self) -> bool:
        """The mission is over: complete, or aborted, and floating; an abort that cannot reach
        the surface (a downdraft beyond the climb rate) ends the run ABORT_WATCH_S later."""
        mode, s = self.mode, self.plant.s
        if mode == "ABORT" and self.abort_t is None:
            self.abort_t = s.t
        return (mode in ("COMPLETE", "ABORT") and s.floating) or (
            self.abort_t is not None and s.t - self.abort_t >= ABORT_WATCH_S)

    # 4. The step's record: dive legs, limits, truth on LCM and in the log, the trace.
    def record(self, step: int, before: tuple[float, float]) -> None:
        tr0 = time.perf_counter()
        sc, v, plant, s, status, mode = self.sc, self.v, self.plant, self.plant.s, self.status, self.mode
        t = step * sc.dt
        x_before, z_before = before
        if s.z >= sc.target_depth and z_before < sc.target_depth:  # a dive leg reaches the target depth
            f = (sc.target_depth - z_before) / (s.z - z_before)
            x_hit, t_hit = x_before + f * (s.x - x_before), t + f * sc.dt
            if self.range_m is None:
                self.range_m, self.time_s = x_hit, t_hit
            if self.dives and self.dives[-1]["range_m"] is None:
                self.dives[-1]["range_m"] = x_hit - self.dives[-1]["start_x"]
                self.dives[-1]["time_s"] = t_hit - self.dives[-1]["start_t"]
        self.max_alpha = max(self.max_alpha, abs(s.alpha))
        # A stall is |alpha| beyond C_L_max / C_L_alpha in flight; leaving the surface from rest
        # the flow angle is undefined (speed ~0) and is not counted.
        self.stalled = self.stalled or (not s.floating and s.V_r > STALL_MIN_SPEED and abs(s.alpha) > v.alpha_stall)
        self.aborted = self.aborted or mode == "ABORT"
        self.surfaced = self.surfaced or (self.range_m is not None and s.floating)
        u_c, w_c = sc.current.at(s.z)
        V, gamma = plant.inertial_velocity()
        truth = plant_truth_t()
        truth.utime, truth.sim_time, truth.step = int(round(t * 1e6)), s.t, step
        truth.s_x, truth.s_depth, truth.s_theta, truth.s_q = s.x, s.z, s.theta, s.q
        truth.s_u, truth.s_w, truth.s_V_r, truth.s_gamma_r, truth.s_alpha = s.u, s.w, s.V_r, s.gamma_r, s.alpha
        truth.s_V, truth.s_gamma, truth.s_u_c, truth.s_w_c = V, gamma, u_c, w_c
        truth.s_mass_position, truth.s_pump_volume = s.r1x, s.pump_volume
        truth.s_m_net, truth.s_stalled = plant.m_net(s.pump_volume), abs(s.alpha) > v.alpha_stall
        data = truth.encode()
        self.event_log.write_event(truth.utime, "TRUTH", data)
        if self.lc is not None:
            self.lc.publish("TRUTH", data)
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
        self.split["record"] += time.perf_counter() - tr0

    def close(self) -> None:
        self.fw.terminate()
        try:
            self.fw.wait(timeout=5)
        except subprocess.TimeoutExpired:
            self.fw.kill()
        self.bus.shutdown()
        self.candump.stop()
        self.event_log.close()


def run(sc: Scenario, out_dir: str | Path, guidance: str | None = None, firmware: Path | None = None,
        lcm_url: str | None = None, step_timeout_s: float = 5.0, max_steps: int | None = None,
        pace_s: float = 0.0, target: str = "host") -> RunResult:
    """pace_s: minimum wall time per step (to show that a slower run gives the same result).
    target: "host" (glider_fw on LCM) or "qemu" (processor in the loop: the Cortex-M flight image
    under QEMU over SLCAN; it flies its built-in mission, FLIGHT_IMAGE_MISSION)."""
    guidance = guidance or sc.guidance
    if target not in TARGETS:
        raise SilError(f"unknown target {target!r} (host or qemu)")
    firmware = Path(firmware or (FIRMWARE if target == "host" else FLIGHT_IMAGE))
    if target == "qemu":
        asked = {"target_depth": sc.target_depth, "dives": sc.dives, "guidance": guidance}
        if asked != FLIGHT_IMAGE_MISSION:
            raise SilError(f"the flight image flies its built-in mission {FLIGHT_IMAGE_MISSION}; "
                           f"the scenario asks for {asked}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if not firmware.exists():
        raise SilError(f"firmware binary not found: {firmware} (run `make firmware`"
                       + (" firmware-arm`)" if target == "qemu" else "`)"))
    ls = _Lockstep(sc, out, guidance, firmware, lcm_url, step_timeout_s, target)
    steps = max_steps or int(sc.max_sim_time / sc.dt)
    step = 0
    wall0 = time.perf_counter()
    try:
        time.sleep(0.05 if target == "host" else 0.3)  # let the firmware subscribe / boot
        wall0 = time.perf_counter()
        ls.send_sensors(0)
        for step in range(steps):
            t_step = time.perf_counter()
            ls.await_step_done(step)
            before = ls.integrate(step)
            last = ls.finished() or step + 1 == steps
            if not last:
                ls.send_sensors(step + 1)  # the firmware's turn starts now ...
            ls.record(step, before)        # ... and the record of this step overlaps it
            if last:
                break
            while pace_s and time.perf_counter() - t_step < pace_s:
                pass
    finally:
        wall = time.perf_counter() - wall0
        ls.close()
    return RunResult(sc.name, guidance, ls.trace, ls.mode_changes, ls.range_m, ls.time_s, ls.max_alpha, ls.stalled,
                     ls.aborted, ls.surfaced, step + 1, ls.plant.s.t, wall, ls.checker.stats.as_dict(),
                     _firmware_rx(ls.guidance_msgs), dict(ls.faults.injected), ls.split, str(out), ls.dives,
                     _firmware_transitions(out / "firmware.log"), target)


_TRANSITION = re.compile(r"^glider_fw: t = ([-0-9.]+) s: (\w+) -> (\w+) \((.*)\)$")


def _firmware_transitions(log_path: Path) -> list:
    """Mode transitions with their reasons, as glider_fw wrote them to its stderr (firmware.log)."""
    try:
        lines = log_path.read_text().splitlines()
    except OSError:
        return []
    return [{"t": float(m[1]), "from": m[2], "to": m[3], "reason": m[4]}
            for m in map(_TRANSITION.match, lines) if m]


def _firmware_rx(msgs) -> dict:
    if not msgs:
        return {}
    from gg_lcm import guidance_state_t
    m = guidance_state_t.decode(msgs[-1])
    return {"ok": m.rx_ok, "bad_crc": m.rx_bad_crc, "repeat": m.rx_repeat, "gap": m.rx_gap,
            "unknown_id": m.rx_unknown, "bad_length": m.rx_bad_length}


def netns_ready() -> bool:
    """True inside a private network namespace with multicast routed on loopback."""
    try:  # /proc/net/dev lists the interfaces of this process's network namespace
        lines = open("/proc/net/dev").read().splitlines()[2:]
    except OSError:
        return False
    ifaces = sorted(line.split(":")[0].strip() for line in lines)
    return ifaces == ["lo"] and shutil.which("ip") is not None
