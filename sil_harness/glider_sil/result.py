"""What a SIL run returns: the per-step trace and a typed result (the summary is built from it)."""
from __future__ import annotations

from dataclasses import dataclass, field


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
    east: list = field(default_factory=list)    # m (the vertical plane's x when it flies east)
    north: list = field(default_factory=list)   # m
    psi: list = field(default_factory=list)     # rad, heading from north
    cur_east: list = field(default_factory=list)   # m/s, the true current at the vehicle (east, north)
    cur_north: list = field(default_factory=list)
    waypoint: list = field(default_factory=list)   # the firmware's active waypoint (GUIDANCE_NAV)
    dac_east: list = field(default_factory=list)   # m/s, the firmware's DAC estimate (GUIDANCE_DAC)
    dac_north: list = field(default_factory=list)
    dac_count: list = field(default_factory=list)  # surfacings with a DAC estimate so far


@dataclass(kw_only=True)
class RunResult:
    scenario: str
    guidance: str
    target: str                 # host: glider_fw on LCM; qemu: the flight image under QEMU (PIL)
    out_dir: str
    lcm_url: str | None         # the run's own LCM URL (host target): attach telemetry tools with it
    ended: str                  # "mission over" (complete, or aborted and floating), "max_steps", or the time limit
    trace: Trace
    mode_changes: list[dict]    # as the plant saw them: {"t", "mode"}
    transitions: list[dict]     # the firmware's own: {"t", "from", "to", "reason"} (GUIDANCE messages)
    dives: list[dict]           # per dive leg: {"start_t", "start_x", "range_m", "time_s"} (from the surface)
    range_m: float | None       # first dive leg to the target depth
    time_s: float | None
    max_alpha: float            # rad, largest |alpha| under way
    stalled: bool
    aborted: bool
    surfaced: bool
    weight_dropped_at: float | None  # s: the firmware released the drop weight (an abort that could not rise)
    steps: int
    sim_time: float
    wall_time: float
    plant_rx: dict              # the plant's checker counts of the firmware's frames
    firmware_rx: dict           # the firmware's counts of the plant's frames (last GUIDANCE message)
    plant_tx: dict              # {"frames"}: frames the plant put on the bus (what firmware_rx must add up to);
                                # {"before_first_answer"}: of them, those sent before a (re)started firmware
                                # first answered (only these may have gone unheard: it was not listening yet)
    firmware_restarts: int      # times a restart fault killed and restarted the firmware
    command_audit: dict         # {"commands", "non_finite", "out_of_limits"}: the firmware's commands, audited
    faults: dict                # injected, by kind:name
    wall_split: dict            # s of wall time per part of the loop
    energy: dict = None         # the energy budget (plant/energy.py): Wh by consumer, per dive, m per Wh
    current: object = None      # the plant's CurrentField (the plan view draws it)
    mission: object = None      # the scenario's Mission (waypoints; issue 12)

    @property
    def speed_factor(self) -> float:
        return self.sim_time / self.wall_time if self.wall_time > 0 else float("inf")
