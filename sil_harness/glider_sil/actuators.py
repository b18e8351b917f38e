"""Actuators with the vehicle file's limits: a moving-mass servo (travel, speed) and a buoyancy
pump (displacement, rate). Each moves toward its command at no more than its rate; a jam
fault freezes it."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass
class RateLimited:
    position: float
    lo: float
    hi: float
    rate: float          # units per second
    command: float = 0.0
    jammed: bool = False

    def __post_init__(self):
        self.command = self.position

    def set_command(self, value: float) -> None:
        if value == value:  # a NaN command is ignored (the actuator holds)
            self.command = min(max(value, self.lo), self.hi)

    def step(self, dt: float) -> float:
        if not self.jammed:
            d = self.command - self.position
            lim = self.rate * dt
            self.position += max(-lim, min(lim, d))
        return self.position


def moving_mass(v, position: float) -> RateLimited:
    return RateLimited(position, v.mm_r1x_min, v.mm_r1x_max, v.mm_speed_max)


def pump(v, volume: float) -> RateLimited:
    return RateLimited(volume, v.pump_volume_min, v.pump_volume_max, v.pump_rate_max)


def rudder(v) -> RateLimited:
    """The rudder fin (issue 12): centred at the start, +-angle_max, rate_max."""
    return RateLimited(0.0, -v.rudder_angle_max, v.rudder_angle_max, v.rudder_rate_max)
