"""Moving-mass pitch control of section 5.3: U_q <-> mass position, and its limits (5.41).

The mass m_1 sits r1z below the centre of buoyancy and moves along the body x axis
(r1x > 0 forward pitches nose down). Its gravity moment is Mom = -m_1 g x_1h with the
effective arm x_1h = r1x cos(theta) + r1z sin(theta), so the added pitch acceleration is
U_q = -m_1 g (r1x cos(theta) + r1z sin(theta)) / I_q.
"""
from __future__ import annotations

import math

from . import rigidbody
from .vehicle import Vehicle


def _gain(v: Vehicle) -> float:
    return v.mm_mass * v.g / v.I_q  # 1/(m s^2)


def uq_from_mass(v: Vehicle, r1x: float, theta: float) -> float:
    return rigidbody.moving_mass_uq(r1x, theta, v, math)


def mass_from_uq(v: Vehicle, U_q: float, theta: float) -> float:
    """The mass position giving pitch acceleration U_q at pitch theta (|theta| < 90 deg)."""
    return (-U_q / _gain(v) - v.mm_r1z * math.sin(theta)) / math.cos(theta)


def uq_limits(v: Vehicle, theta: float) -> tuple[float, float]:
    """[U_min, U_max] reachable at pitch theta (5.41): full forward gives the minimum."""
    a, b = uq_from_mass(v, v.mm_r1x_max, theta), uq_from_mass(v, v.mm_r1x_min, theta)
    return min(a, b), max(a, b)


def max_pitch_accel(v: Vehicle) -> float:
    """Largest |U_q| over every pitch: full travel at the pitch where the arm is longest."""
    r = max(abs(v.mm_r1x_min), abs(v.mm_r1x_max))
    return _gain(v) * math.hypot(r, v.mm_r1z)
