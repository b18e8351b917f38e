"""One SIL run: the plant owns the clock. Each step the plant's sensors go to the firmware as
frames with SIM_TICK (lockstep.py), the firmware answers with its commands and STEP_DONE, the
actuators and the plant integrate, and the step is recorded (recording.py) and judged
(metrics.py). The firmware runs exactly one step per tick, so results do not depend on wall time.

The parts: targets.py (the host process or QEMU), lockstep.py (the plant's side of the protocol),
faults.py (what is injected), metrics.py, recording.py, result.py (the typed result).
"""
from __future__ import annotations

import math
import time
from pathlib import Path

from .scenario import plant_vehicle

from . import actuators, stopping
from .cpu_pair import CpuClaim
from .faults import FaultInjector
from .lockstep import PlantLockstep
from .metrics import Metrics
from .netns import private_lcm_url
from .plant import Plant
from .plant.energy import EnergyBudget
from .recording import Recorder
from .result import RunResult, SilError
from .scenario import Scenario, time_limit
from .targets import FIRMWARE, FLIGHT_IMAGE, TARGETS


def initial_state(plant: Plant, sc: Scenario) -> None:
    """The seed's initial glide (inertial V0, gamma0 at the surface, the (L/D)max angle of attack,
    mass at trim, dive volume: glider_tools.optimal_rigid.initial_rigid_state, the start the
    achievable optimum uses too), or at rest at the surface, light."""
    from glider_tools.optimal_rigid import initial_rigid_state

    from .scenario import inertial_start
    v, s = plant.v, plant.s
    s.psi = sc.heading0
    if sc.initial == "surface_rest":
        s.pump_volume, s.theta, s.floating = v.pump_volume_max, 0.0, True
        s.r1x = v.mm_r1x_min
        return
    u_c, w_c = sc.current.at(0.0)
    if sc.current.horizontal or sc.heading0 != math.pi / 2:  # the current along the initial heading
        u_e, v_n, w_c = sc.current.at3(0.0, 0.0, 0.0)
        u_c = u_e * math.sin(sc.heading0) + v_n * math.cos(sc.heading0)
    V0, gamma0 = inertial_start(sc)
    V_r, gamma_r, theta, r1x = initial_rigid_state(v, u_c, w_c, V0, gamma0)
    vx, vz = V_r * math.cos(gamma_r), -V_r * math.sin(gamma_r)  # relative to the water, z down
    s.theta = theta
    s.u = vx * math.cos(theta) - vz * math.sin(theta)
    s.w = vx * math.sin(theta) + vz * math.cos(theta)
    s.pump_volume = v.dive_volume
    s.r1x = min(max(r1x - plant.trim_offset, v.mm_r1x_min), v.mm_r1x_max)  # the actuator where the trimmed glide needs it


class _Run:
    """The plant, its actuators, the protocol, the records and the metrics of one run."""

    def __init__(self, sc: Scenario, out: Path, guidance: str, firmware: Path, lcm_url: str | None,
                 step_timeout_s: float, target: str):
        self.sc, self.v = sc, plant_vehicle(sc)
        self.plant = Plant(self.v, sc.current, munk_moment=sc.munk_moment, ballast_offset=sc.ballast_offset,
                           trim_offset=sc.trim_offset)
        initial_state(self.plant, sc)
        s = self.plant.s
        self.mass = actuators.moving_mass(self.v, s.r1x)
        self.pump = actuators.pump(self.v, s.pump_volume)
        self.rudder = actuators.rudder(self.v) if self.v.has_rudder else None
        self.faults = FaultInjector(sc.faults, sc.seed, sc.dt)
        self.rec = Recorder(out, sc.epoch_s)
        self.energy = EnergyBudget(self.v)
        self._last_mode = "INIT"
        self._energy_recorded = 0.0  # J at the last TRUTH (its power is the step's mean)
        self.x0 = s.x
        self.metrics = Metrics(sc.target_depth, self.v.alpha_stall)
        self.over = False  # the mission ended (complete, or an abort that floats or makes no way)
        self.ls = PlantLockstep(sc, out, guidance, firmware, lcm_url, step_timeout_s, target, self.rec, self.faults,
                                {"mass": s.r1x, "pump": s.pump_volume, "rudder": 0.0},
                                {"mass": (self.v.mm_r1x_min, self.v.mm_r1x_max),
                                 "pump": (self.v.pump_volume_min, self.v.pump_volume_max),
                                 "rudder": (-self.v.rudder_angle_max, self.v.rudder_angle_max)})

    def integrate(self, step: int) -> tuple[float, float]:
        """Commands -> actuators -> plant over one step; returns (x, z) before it."""
        sc, s, mass, pump, ls = self.sc, self.plant.s, self.mass, self.pump, self.ls
        self.metrics.on_mode(step * sc.dt, ls.mode, s.x)
        tp = time.perf_counter()
        mass.jammed = self.faults.jammed("mass", step)
        pump.jammed = self.faults.jammed("pump", step)
        mass.set_command(ls.commands["mass"])
        pump.set_command(ls.commands["pump"])
        rudder = self.rudder
        if rudder is not None:
            rudder.jammed = self.faults.jammed("rudder", step)
            rudder.set_command(ls.commands["rudder"])
        if ls.commands.get("drop"):
            self.plant.drop_weight()
        before = (s.x, s.z)
        h = sc.dt / sc.plant_substeps
        if ls.mode == "DIVE" and self._last_mode != "DIVE":  # a dive leaves the surface: its energy from here
            self.energy.per_dive_J.append(0.0)
        self._last_mode = ls.mode
        for _ in range(sc.plant_substeps):
            r1x, vol = s.r1x, s.pump_volume
            s.r1x = mass.step(h)
            s.pump_volume = pump.step(h)
            if rudder is not None:
                s.rudder = rudder.step(h)
            drawn = self.energy.step(h, s.z, s.theta, s.pump_volume - vol, s.r1x - r1x)
            if self.energy.per_dive_J:
                self.energy.per_dive_J[-1] += drawn
            self.plant.step(h)
        ls.split["plant"] += time.perf_counter() - tp
        return before

    def record(self, step: int, before: tuple[float, float]) -> None:
        """The step's record: metrics, truth on LCM and in the log, the trace."""
        tr0 = time.perf_counter()
        sc, s, ls, mode = self.sc, self.plant.s, self.ls, self.ls.mode
        t = step * sc.dt
        self.metrics.on_step(t, sc.dt, before, s, mode)
        u_c, w_c = sc.current.at(s.z)
        e = self.energy.total_J
        cur = sc.current.at3(s.z, s.east, s.north) if sc.mission.active else None
        ls.publish_truth(self.rec.truth(step, t, self.plant, u_c, w_c, self.v.alpha_stall, e,
                                        (e - self._energy_recorded) / sc.dt, cur[1] if cur else 0.0))
        self._energy_recorded = e
        self.rec.trace_step(s, ls.status, u_c, w_c, mode, cur)
        ls.split["record"] += time.perf_counter() - tr0

    def loop(self, steps: int, pace_s: float) -> int:
        """Per step k: wait for STEP_DONE k, integrate, send the frames of step k+1, and only then
        record step k: the bookkeeping overlaps the firmware's turn instead of lengthening the
        loop. The order of everything that reaches the plant or the firmware is strict lockstep."""
        ls, s = self.ls, self.plant.s
        ls.send_sensors(0, s)
        step = 0
        for step in range(steps):
            stopping.check()  # a signal's stop request, here where the cleanup is safe
            t_step = time.perf_counter()
            ls.await_step_done(step)
            before = self.integrate(step)
            self.over = self.metrics.finished(ls.mode, s)
            last = self.over or step + 1 == steps
            if not last:
                ls.send_sensors(step + 1, s)  # the firmware's turn starts now ...
            self.record(step, before)         # ... and the record of this step overlaps it
            if last:
                break
            while pace_s and time.perf_counter() - t_step < pace_s:
                pass
        return step + 1

    def close(self) -> None:
        self.ls.drain()  # the firmware's last GUIDANCE, when the last step was sent again
        self.ls.close()
        self.rec.close()

    def result(self, guidance: str, target: str, out: Path, steps: int, wall: float, lcm_url: str | None,
               ended: str) -> RunResult:
        m, ls = self.metrics, self.ls
        return RunResult(scenario=self.sc.name, guidance=guidance, target=target, out_dir=str(out), lcm_url=lcm_url,
                         ended=ended,
                         trace=self.rec.trace, mode_changes=m.mode_changes, transitions=self.rec.transitions,
                         dives=m.dives, range_m=m.range_m, time_s=m.time_s, max_alpha=m.max_alpha,
                         stalled=m.stalled, aborted=m.aborted, surfaced=m.surfaced,
                         weight_dropped_at=self.plant.weight_dropped_at, steps=steps,
                         sim_time=self.plant.s.t, wall_time=wall, plant_rx=ls.rx_counts(),
                         plant_tx={"frames": ls.frames_sent, "before_first_answer": ls.frames_unanswered},
                         firmware_restarts=ls.restarts, command_audit=dict(ls.command_audit),
                         firmware_rx=self.rec.firmware_rx(), faults=dict(self.faults.injected), wall_split=ls.split,
                         energy=self.energy.summary(self.plant.s.x - self.x0, self.plant.s.t), current=self.sc.current,
                         mission=self.sc.mission)


def run(sc: Scenario, out_dir: str | Path, guidance: str | None = None, firmware: Path | None = None,
        lcm_url: str | None = None, step_timeout_s: float = 5.0, max_steps: int | None = None,
        pace_s: float = 0.0, target: str = "host", cpu: str | int = "auto") -> RunResult:
    """pace_s: minimum wall time per step (to show that a slower run gives the same result).
    target: "host" (glider_fw on LCM) or "qemu" (processor in the loop: the Cortex-M flight image
    under QEMU over SLCAN). Both are given the scenario's mission over the bus before the first step
    (mission_upload.py); a refusal raises SilError with the firmware's reason.
    cpu: where the plant and the firmware fly (cpu_pair.py): "auto" (one free CPU for the pair;
    the host target only), "none" (let the kernel place them), or a CPU number. Results never
    depend on it."""
    guidance = guidance or sc.guidance
    if target not in TARGETS:
        raise SilError(f"unknown target {target!r} (host or qemu)")
    firmware = Path(firmware or (FIRMWARE if target == "host" else FLIGHT_IMAGE))
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if not firmware.exists():
        raise SilError(f"firmware binary not found: {firmware} (run `make firmware`"
                       + (" firmware-arm`)" if target == "qemu" else "`)"))
    held = None
    if target == "host" and lcm_url is None:  # every run on its own LCM port: runs never cross-talk
        held, lcm_url = private_lcm_url()
    # Before the firmware starts: it inherits the CPU. QEMU only when asked (cpu=N): with all its
    # threads on one CPU it flew 3000 PIL steps at 30-33x against 14-28x placed by the kernel, but
    # beside a CPU hog a step's answer came late (3 retransmissions in a default PIL mission).
    claim = CpuClaim("none" if target == "qemu" and cpu == "auto" else cpu)
    try:
        r = _Run(sc, out, guidance, firmware, lcm_url, step_timeout_s, target)
        steps, wall0 = 0, time.perf_counter()
        try:
            time.sleep(0.05 if target == "host" else 0.3)  # let the firmware subscribe / boot
            r.ls.upload_mission()
            wall0 = time.perf_counter()
            limit = max_steps or int(round(time_limit(sc) / sc.dt))
            steps = r.loop(limit, pace_s)
        finally:
            wall = time.perf_counter() - wall0
            r.close()
    finally:
        claim.release()
        if held is not None:
            held.close()
    ended = "mission over" if r.over else (
        "max_steps" if max_steps else f"time limit ({time_limit(sc):.0f} s of sim time)")
    return r.result(guidance, target, out, steps, wall, lcm_url, ended)
