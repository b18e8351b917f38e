"""What a run is judged by, updated step by step from the plant's truth: the modes as the plant
saw them, each dive leg's range to the target depth, the largest angle of attack under way,
stall, abort and surfacing, and when the mission is over."""
from __future__ import annotations

STALL_MIN_SPEED = 0.15  # m/s: below it the flow angle says nothing about the wing
UNDER_WAY_DEPTH = 1.0   # m: deeper than this the vehicle has left the surface
ABORT_WATCH_S = 300.0   # s of sim time an abort may go without rising ABORT_RISE_M before the run ends: a
                        # jammed mass's slow rise (firmware rise_without_pitch) first coasts down from
                        # its dive, 166 s before it rose 1 m with a 30 cc ballast error (plant sweep)
ABORT_RISE_M = 1.0


class Metrics:
    def __init__(self, target_depth: float, alpha_stall: float):
        self.target_depth, self.alpha_stall = target_depth, alpha_stall
        self.mode_changes: list[dict] = []
        self.dives: list[dict] = []
        self.range_m = self.time_s = None
        self.abort_t = None        # since when an abort has not risen ABORT_RISE_M
        self.abort_best_z = None
        self.max_alpha, self.stalled, self.aborted, self.surfaced = 0.0, False, False, False
        self.left_surface = False

    def on_mode(self, t: float, mode: str, x: float) -> None:
        """The mode the firmware reports at the start of a step (a DIVE starts a dive leg)."""
        if not self.mode_changes or self.mode_changes[-1]["mode"] != mode:
            self.mode_changes.append({"t": round(t, 3), "mode": mode})
            if mode == "DIVE":
                self.dives.append({"start_t": t, "start_x": x, "range_m": None, "time_s": None})

    def on_step(self, t: float, dt: float, before: tuple[float, float], s, mode: str) -> None:
        """After the plant moved from `before` (x, z) to state s over [t, t + dt]."""
        x_before, z_before = before
        target = self.target_depth
        if s.z >= target and z_before < target:  # a dive leg reaches the target depth
            f = (target - z_before) / (s.z - z_before)
            x_hit, t_hit = x_before + f * (s.x - x_before), t + f * dt
            if self.range_m is None:
                self.range_m, self.time_s = x_hit, t_hit
            if self.dives and self.dives[-1]["range_m"] is None:
                self.dives[-1]["range_m"] = x_hit - self.dives[-1]["start_x"]
                self.dives[-1]["time_s"] = t_hit - self.dives[-1]["start_t"]
        # alpha means something only under way: floating or nearly still, the flow angle is
        # undefined (issue 11: 148.8 deg was reported on the surface). A stall is |alpha| beyond
        # C_L_max / C_L_alpha in flight.
        if not s.floating and s.V_r > STALL_MIN_SPEED:
            self.max_alpha = max(self.max_alpha, abs(s.alpha))
            self.stalled = self.stalled or abs(s.alpha) > self.alpha_stall
        self.aborted = self.aborted or mode == "ABORT"
        # surfaced: floating again after leaving the surface (a dive that aborted surfaces too)
        self.left_surface = self.left_surface or s.z > UNDER_WAY_DEPTH
        self.surfaced = self.surfaced or (self.left_surface and s.floating)

    def finished(self, mode: str, s) -> bool:
        """The mission is over: complete, or aborted, and floating. An abort goes on while it
        rises (from 100 m at 0.2 m/s that is 500 s); one that has not risen ABORT_RISE_M from its
        deepest point in ABORT_WATCH_S (a downdraft beyond even the drop weight's climb) ends the run."""
        if mode == "ABORT":
            if self.abort_best_z is None or s.z < self.abort_best_z - ABORT_RISE_M:
                self.abort_t, self.abort_best_z = s.t, s.z  # it rose: the watch starts again
            else:  # the reference follows it down (the clock does not): a rise counts from the deepest
                self.abort_best_z = max(self.abort_best_z, s.z)
        return (mode in ("COMPLETE", "ABORT") and s.floating) or (
            self.abort_t is not None and s.t - self.abort_t >= ABORT_WATCH_S)
