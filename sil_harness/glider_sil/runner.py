"""The lockstep loop: the plant owns the clock. Each step it reads the sensors, sends their
frames and SIM_TICK, waits for the firmware's STEP_DONE (the firmware runs exactly one step per
tick, so results do not depend on wall time; a wall-clock guard fails loudly instead of
hanging), applies the commands and integrates the plant. Everything crosses a real python-can
bus in DBC frames; truth and telemetry go on LCM and into the run's event log.
"""
from __future__ import annotations

import math
import os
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

from . import actuators
from .faults import FaultInjector
from .plant import Plant
from .scenario import Scenario
from .sensors import Sensors

FIRMWARE = REPO_ROOT / "build" / "host" / "platform" / "host" / "glider_fw"
PLANT_NODE, FIRMWARE_NODE = 1, 2
STALL_MIN_SPEED = 0.15  # m/s: below it the flow angle says nothing about the wing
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

    @property
    def speed_factor(self) -> float:
        return self.sim_time / self.wall_time if self.wall_time > 0 else float("inf")


def _initial_state(plant: Plant, sc: Scenario) -> None:
    """The seed's initial glide (inertial V0, gamma0 at the surface, trimmed for the seed model,
    at dive volume), or at rest at the surface, light."""
    from glider_tools import moving_mass
    from glider_tools.polar import ldmax_C_L
    v, s = plant.v, plant.s
    if sc.initial == "surface_rest":
        s.pump_volume, s.theta, s.floating = v.pump_volume_max, 0.0, True
        s.r1x = v.mm_r1x_min
        return
    from .scenario import inertial_start
    alpha = ldmax_C_L(v) / v.C_L_alpha
    u_c, w_c = sc.current.at(0.0)
    V0, gamma0 = inertial_start(sc)
    vx, vz = V0 * math.cos(gamma0) - u_c, -V0 * math.sin(gamma0) - w_c  # relative to the water, z down
    theta = math.atan2(-vz, vx) + alpha
    s.theta = theta
    s.u = vx * math.cos(theta) - vz * math.sin(theta)
    s.w = vx * math.sin(theta) + vz * math.cos(theta)
    s.pump_volume = v.dive_volume
    trim = -(v.C_m0 + v.C_m_alpha * alpha) * v.R_I * (vx * vx + vz * vz)
    s.r1x = moving_mass.mass_from_uq(v, trim, theta)


def _start_firmware(sc: Scenario, guidance: str, firmware: Path, lcm_url: str | None, log_path: Path):
    if not firmware.exists():
        raise SilError(f"firmware binary not found: {firmware} (run `make firmware`)")
    args = [str(firmware), "--can", "lcm:CAN0", "--target-depth", str(sc.target_depth), "--dives", str(sc.dives),
            "--guidance", guidance, "--node-id", str(FIRMWARE_NODE), "--idle-exit", "20"]
    if lcm_url:
        args += ["--lcm-url", lcm_url]
    return subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=log_path.open("w"))


def run(sc: Scenario, out_dir: str | Path, guidance: str | None = None, firmware: Path = FIRMWARE,
        lcm_url: str | None = None, step_timeout_s: float = 5.0, max_steps: int | None = None,
        pace_s: float = 0.0) -> RunResult:
    """pace_s: minimum wall time per step (to show that a slower run gives the same result)."""
    guidance = guidance or sc.guidance
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    v = load_vehicle(sc.vehicle)
    db = load_db()
    enc, checker = Encoder(db), Checker(db)
    plant = Plant(v, sc.current, munk_moment=sc.munk_moment)
    _initial_state(plant, sc)
    mass = actuators.moving_mass(v, plant.s.r1x)
    pump = actuators.pump(v, plant.s.pump_volume)
    sensors = Sensors(sc.sensors, sc.seed)
    faults = FaultInjector(sc.faults, sc.seed)
    msg_by_id = {m.frame_id: m for m in db.messages}

    bus = can.Bus(interface="lcm", channel="CAN0", lcm_url=lcm_url, node_id=PLANT_NODE)
    tele = lcm.LCM(lcm_url) if lcm_url else lcm.LCM()
    event_log = lcm.EventLog(str(out / "run.lcmlog"), "w", overwrite=True)
    candump = can.Logger(str(out / "can.log"))
    sim_us = [0]

    def log_event(channel, data):
        event_log.write_event(sim_us[0], channel, data)

    from gg_lcm import can_frame_t

    def log_can(msg, sender):
        m = can_frame_t()
        m.utime, m.sender, m.id, m.dlc = sim_us[0], sender, msg.arbitration_id, msg.dlc
        m.data, m.is_error = bytes(msg.data).ljust(8, b"\0"), msg.is_error_frame
        log_event("CAN0", m.encode())

    guidance_msgs, fw_steps = [], [0]

    def on_guidance(channel, data):
        log_event(channel, data)
        guidance_msgs.append(data)
    tele.subscribe("GUIDANCE", on_guidance)

    fw = _start_firmware(sc, guidance, Path(firmware), lcm_url, out / "firmware.log")
    trace, mode_changes, dives = Trace(), [], []
    status = {"mode": 0, "theta_target": 0.0, "u_c_est": 0.0, "w_c_est": 0.0}
    commands = {"mass": plant.s.r1x, "pump": plant.s.pump_volume}
    delayed: list = []
    split = {"plant": 0.0, "codec": 0.0, "bus": 0.0, "firmware": 0.0}
    dt, sub = sc.dt, sc.plant_substeps
    steps = max_steps or int(sc.max_sim_time / dt)
    wall0 = time.perf_counter()
    range_m = time_s = None
    max_alpha, stalled, aborted, surfaced = 0.0, False, False, False
    step = 0

    def send(name, values, step, t):
        tc = time.perf_counter()
        fid, data = enc.encode(name, values)
        action = faults.frame_action(name, step)
        split["codec"] += time.perf_counter() - tc
        if action == "drop":
            return
        if action == "corrupt":
            data = bytearray(data)
            data[0] ^= 0x04
            data = bytes(data)
        msg = can.Message(timestamp=t, arbitration_id=fid, data=data, is_extended_id=False)
        if action == "delay":
            delayed.append(msg)
            return
        tb = time.perf_counter()
        bus.send(msg)
        candump.on_message_received(msg)
        log_can(msg, PLANT_NODE)
        split["bus"] += time.perf_counter() - tb

    try:
        time.sleep(0.05)  # let the firmware subscribe (frames sent before that are lost)
        for step in range(steps):
            s = plant.s
            t = step * dt
            sim_us[0] = int(round(t * 1e6))
            # 1. Sensors -> frames, then the tick.
            r = sensors.read(s)
            depth = faults.sensor("depth", r.depth, step)
            pitch = faults.sensor("pitch", r.pitch, step)
            prate = faults.sensor("pitch_rate", r.pitch_rate, step)
            for msg in delayed:
                bus.send(msg)
            delayed.clear()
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

            # 2. Wait for STEP_DONE of this step (wall-clock guard).
            tw = time.perf_counter()
            deadline = tw + step_timeout_s
            done = False
            while not done:
                left = deadline - time.perf_counter()
                if left <= 0:
                    raise SilError(f"firmware did not answer step {step} (t = {t:.1f} s) within {step_timeout_s} s"
                                   + ("" if fw.poll() is None else f"; it exited with code {fw.returncode}"))
                msg = bus.recv(timeout=min(left, 0.2))
                if msg is None:
                    if fw.poll() is not None:
                        raise SilError(f"firmware exited with code {fw.returncode} at step {step} (t = {t:.1f} s)")
                    continue
                msg.timestamp = t
                name = msg_by_id.get(msg.arbitration_id)
                if name is not None and faults.corrupt_rx(name.name, step):
                    msg.data = bytearray(msg.data)
                    msg.data[1] ^= 0x10
                candump.on_message_received(msg)
                log_can(msg, FIRMWARE_NODE)
                tc = time.perf_counter()
                d = checker.check(msg.arbitration_id, bytes(msg.data))
                split["codec"] += time.perf_counter() - tc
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
                    done = True
                    split["firmware"] += d.values["cost"] * 1e-9
            # The firmware publishes one GUIDANCE message per step before STEP_DONE, on another
            # socket: wait for it so the event log's order does not depend on timing.
            t_g = time.perf_counter()
            while len(guidance_msgs) < fw_steps[0] + 1 and time.perf_counter() - t_g < 1.0:
                tele.handle_timeout(50)
            fw_steps[0] = len(guidance_msgs)
            split["bus"] += time.perf_counter() - tw
            mode = MODES[status["mode"]] if status["mode"] < len(MODES) else str(status["mode"])
            if not mode_changes or mode_changes[-1]["mode"] != mode:
                mode_changes.append({"t": round(t, 3), "mode": mode})
                if mode == "DIVE":
                    dives.append({"start_t": t, "start_x": s.x, "range_m": None, "time_s": None})

            # 3. Commands -> actuators -> plant.
            tp = time.perf_counter()
            mass.jammed = faults.jammed("mass", step)
            pump.jammed = faults.jammed("pump", step)
            mass.set_command(commands["mass"])
            pump.set_command(commands["pump"])
            z_before, x_before = s.z, s.x
            for _ in range(sub):
                s.r1x = mass.step(dt / sub)
                s.pump_volume = pump.step(dt / sub)
                plant.step(dt / sub)
            split["plant"] += time.perf_counter() - tp
            if s.z >= sc.target_depth and z_before < sc.target_depth:  # a dive leg reaches the target depth
                f = (sc.target_depth - z_before) / (s.z - z_before)
                x_hit, t_hit = x_before + f * (s.x - x_before), t + f * dt
                if range_m is None:
                    range_m, time_s = x_hit, t_hit
                if dives and dives[-1]["range_m"] is None:
                    dives[-1]["range_m"] = x_hit - dives[-1]["start_x"]
                    dives[-1]["time_s"] = t_hit - dives[-1]["start_t"]
            max_alpha = max(max_alpha, abs(s.alpha))
            # A stall is |alpha| beyond C_L_max / C_L_alpha in flight; leaving the surface from rest
            # the flow angle is undefined (speed ~0) and is not counted.
            stalled = stalled or (not s.floating and s.V_r > STALL_MIN_SPEED and abs(s.alpha) > v.alpha_stall)
            aborted = aborted or mode == "ABORT"
            surfaced = surfaced or (range_m is not None and s.floating)
            u_c, w_c = sc.current.at(s.z)
            V, gamma = plant.inertial_velocity()
            truth = plant_truth_t()
            truth.utime, truth.sim_time, truth.step = sim_us[0], s.t, step
            truth.s_x, truth.s_depth, truth.s_theta, truth.s_q = s.x, s.z, s.theta, s.q
            truth.s_u, truth.s_w, truth.s_V_r, truth.s_gamma_r, truth.s_alpha = s.u, s.w, s.V_r, s.gamma_r, s.alpha
            truth.s_V, truth.s_gamma, truth.s_u_c, truth.s_w_c = V, gamma, u_c, w_c
            truth.s_mass_position, truth.s_pump_volume = s.r1x, s.pump_volume
            truth.s_m_net, truth.s_stalled = plant.m_net(s.pump_volume), abs(s.alpha) > v.alpha_stall
            data = truth.encode()
            log_event("TRUTH", data)
            tele.publish("TRUTH", data)
            for name, val in (("t", s.t), ("x", s.x), ("z", s.z), ("theta", s.theta), ("theta_target", status["theta_target"]),
                              ("alpha", s.alpha), ("r1x", s.r1x), ("pump", s.pump_volume), ("u_c", u_c), ("w_c", w_c),
                              ("u_c_est", status["u_c_est"]), ("w_c_est", status["w_c_est"]), ("mode", mode)):
                getattr(trace, name).append(val)
            if mode in ("COMPLETE", "ABORT") and s.floating:
                break
            if pace_s:
                while time.perf_counter() - tw < pace_s:
                    pass
    finally:
        wall = time.perf_counter() - wall0
        fw.terminate()
        try:
            fw.wait(timeout=5)
        except subprocess.TimeoutExpired:
            fw.kill()
        bus.shutdown()
        candump.stop()
        event_log.close()
    fw_rx = _firmware_rx(guidance_msgs)
    return RunResult(sc.name, guidance, trace, mode_changes, range_m, time_s, max_alpha, stalled, aborted, surfaced,
                     step + 1, plant.s.t, wall, checker.stats.as_dict(), fw_rx, dict(faults.injected), split, str(out),
                     dives)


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
