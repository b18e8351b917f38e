"""Sensors: pressure depth, attitude (pitch, pitch rate), water-relative velocity (optional, like
an ADCP), GPS at the surface, actuator feedback, and a compass (optional, issue 12; with it the GPS
fix has a north coordinate too). Noise, bias and rate from the scenario, with a seeded generator
(same seed, same run). The compass's and the north fix's draws come after all the others, so a
scenario without a compass draws the same numbers as before there was one."""
from __future__ import annotations

import math
import random
from dataclasses import dataclass


@dataclass
class SensorConfig:
    depth_sigma: float = 0.01      # m
    depth_bias: float = 0.0        # m
    pitch_sigma: float = 0.002     # rad
    pitch_rate_sigma: float = 0.0005  # rad/s
    flow: bool = False             # water-relative velocity sensor fitted
    flow_sigma: float = 0.005      # m/s and rad
    gps_sigma: float = 3.0         # m
    gps_depth: float = 0.3         # m: fix available shallower than this
    gps_period: float = 1.0        # s
    actuator_sigma: float = 1e-5   # m of mass position; pump 1e-7 m^3
    pump_bias: float = 0.0         # m^3: the pump's reading minus the true volume (a mis-zeroed pump)
    compass: bool = False          # heading sensor fitted (and the GPS fix gives north as well as east)
    heading_sigma: float = 0.02    # rad (about 1 deg: a calibrated glider compass)


@dataclass
class Readings:
    depth: float
    pitch: float
    pitch_rate: float
    flow: tuple[float, float] | None
    gps_x: float | None
    mass_position: float
    pump_volume: float
    heading: float | None = None     # rad, from north clockwise, in [0, 2 pi)
    gps_north: float | None = None   # m, with gps_x (east), when the compass is fitted


class Sensors:
    def __init__(self, cfg: SensorConfig, seed: int):
        self.cfg = cfg
        self.rng = random.Random(seed)
        self._next_gps = 0.0

    def read(self, s) -> Readings:
        c, g = self.cfg, self.rng.gauss
        gps = None
        if s.z < c.gps_depth and s.t + 1e-9 >= self._next_gps:
            gps = s.east + g(0.0, c.gps_sigma)  # east: the vertical plane's x when it flies east
            self._next_gps = s.t + c.gps_period
        flow = (s.V_r + g(0.0, c.flow_sigma), s.alpha + g(0.0, c.flow_sigma)) if c.flow else None
        r = Readings(depth=s.z + c.depth_bias + g(0.0, c.depth_sigma),
                     pitch=s.theta + g(0.0, c.pitch_sigma),
                     pitch_rate=s.q + g(0.0, c.pitch_rate_sigma),
                     flow=flow, gps_x=gps,
                     mass_position=s.r1x + g(0.0, c.actuator_sigma),
                     pump_volume=s.pump_volume + c.pump_bias + g(0.0, c.actuator_sigma * 1e-2))
        if c.compass:
            r.heading = (s.psi + g(0.0, c.heading_sigma)) % (2.0 * math.pi)
            if gps is not None:
                r.gps_north = s.north + g(0.0, c.gps_sigma)
        return r
