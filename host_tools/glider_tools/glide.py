"""Glide to a target depth with a fixed strategy (section 3.3.3, Tables 3.3-3.5).

Strategies choose the lift coefficient from the local current:
  polar  - the exact polar-tangent optimum (polar.py)
  fit    - the seed's curve fits (3.10) or (3.26)/(3.27)
  ldmax  - the still-water (L/D)max glide, whatever the current
Steady figures integrate dx/dz and dt/dz of the local steady glide over depth; transient
figures integrate the point-mass model (pointmass.py) from an initial (V0, gamma0).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp, quad

from . import pointmass
from .polar import InfeasibleGlide, fit_horizontal, fit_vertical, ldmax_C_L, polar_optimum, steady_glide
from .vehicle import Vehicle

STRATEGIES = ("polar", "fit", "ldmax")
SEED_V0 = 0.356      # m/s, eq. (3.22)
SEED_GAMMA0 = -0.4060  # rad, eq. (3.22)


@dataclass(frozen=True)
class Current:
    """Horizontal current linear in depth (uniform when u_surface == u_bottom) plus a
    uniform vertical current. u(z) = u_surface + (u_bottom - u_surface) z / z_bottom."""
    u_surface: float = 0.0  # m/s, tail > 0
    u_bottom: float = 0.0   # m/s at z_bottom
    z_bottom: float = 100.0  # m
    w_c: float = 0.0        # m/s, downdraft > 0

    @classmethod
    def uniform(cls, u_c: float = 0.0, w_c: float = 0.0) -> "Current":
        return cls(u_c, u_c, 100.0, w_c)

    @property
    def is_uniform(self) -> bool:
        return self.u_surface == self.u_bottom

    def u(self, z):
        return self.u_surface + (self.u_bottom - self.u_surface) * z / self.z_bottom

    def check(self) -> None:
        for name in ("u_surface", "u_bottom", "z_bottom", "w_c"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"current {name} must be finite, got {getattr(self, name)}")
        if self.z_bottom <= 0:
            raise ValueError(f"current z_bottom must be positive, got {self.z_bottom}")


@dataclass(frozen=True)
class GlideResult:
    range_m: float
    time_s: float

    def as_dict(self) -> dict:
        return {"range_m": self.range_m, "time_s": self.time_s}


def strategy_C_L(v: Vehicle, strategy: str, current: Current, depth: float) -> Callable[[float], float]:
    """C_L as a function of depth z for a strategy in this current."""
    if strategy == "ldmax":
        c = ldmax_C_L(v)
        return lambda z: c
    if strategy == "fit":
        if current.w_c != 0.0 and (current.u_surface != 0.0 or current.u_bottom != 0.0):
            raise ValueError("the seed's curve fits are one-dimensional: give u_c or w_c, not both")
        if current.w_c != 0.0:
            c = fit_vertical(current.w_c)["C_L"]
            return lambda z: c
        return lambda z: float(np.clip(fit_horizontal(float(current.u(z)))["C_L"], v.C_L_min, v.C_L_max))
    if strategy == "polar":
        if current.is_uniform:
            c = polar_optimum(v, current.u_surface, current.w_c).C_L
            return lambda z: c
        zs = np.linspace(0.0, depth, 401)  # smooth in z: a fine table is exact to ~1e-7
        cls = np.array([polar_optimum(v, float(current.u(z)), current.w_c).C_L for z in zs])
        return lambda z: float(np.interp(z, zs, cls))
    raise ValueError(f"unknown strategy {strategy!r} (expected one of {', '.join(STRATEGIES)})")


def _check_depth(depth: float) -> None:
    if not (math.isfinite(depth) and depth > 0):
        raise InfeasibleGlide(f"target depth must be a positive number of metres, got {depth}")


def glide_steady(v: Vehicle, strategy: str, current: Current, depth: float) -> GlideResult:
    """Range and time to `depth` flying the local steady glide at every depth."""
    _check_depth(depth)
    current.check()
    C_L = strategy_C_L(v, strategy, current, depth)

    def glide(z: float):
        g = steady_glide(v, C_L(z), float(current.u(z)), current.w_c)
        if g.sink_rate <= 0:
            raise InfeasibleGlide(f"at z = {z:.1f} m the {strategy} glide does not descend "
                                  f"(sink rate {g.sink_rate:.4f} m/s): depth {depth} m is not reachable")
        return g

    if current.is_uniform:
        g = glide(0.0)
        return GlideResult(depth * g.range_per_depth, depth / g.sink_rate)
    opts = dict(limit=200, epsabs=1e-9, epsrel=1e-10)
    rng = quad(lambda z: glide(z).range_per_depth, 0.0, depth, **opts)[0]
    t = quad(lambda z: 1.0 / glide(z).sink_rate, 0.0, depth, **opts)[0]
    return GlideResult(rng, t)


def glide_transient(v: Vehicle, strategy: str, current: Current, depth: float,
                    V0: float = SEED_V0, gamma0: float = SEED_GAMMA0,
                    t_max: float | None = None) -> GlideResult:
    """Integrate the point-mass model from (V0, gamma0) at the surface until z = depth."""
    _check_depth(depth)
    current.check()
    if not (math.isfinite(V0) and V0 > 0 and math.isfinite(gamma0)):
        raise ValueError(f"initial state must have V0 > 0 and finite gamma0, got V0={V0}, gamma0={gamma0}")
    C_L = strategy_C_L(v, strategy, current, depth)
    p = pointmass.PointMassParams.of(v)

    def f(t, s):
        _, z, V, gam = s
        return pointmass.rhs(V, gam, C_L(z), current.u(z), current.w_c, p, m=math)

    def reached(t, s):
        return s[1] - depth
    reached.terminal, reached.direction = True, 1

    def stalled(t, s):  # speed lost: the point-mass model is meaningless below this
        return s[2] - 1e-3
    stalled.terminal, stalled.direction = True, -1

    if t_max is None:  # generous: 200 times the steady glide's time to depth
        t_max = 200.0 * glide_steady(v, strategy, current, depth).time_s
    sol = solve_ivp(f, (0.0, t_max), [0.0, 0.0, V0, gamma0], method="DOP853",
                    rtol=1e-10, atol=1e-10, events=(reached, stalled))
    if sol.t_events[0].size == 0:
        raise InfeasibleGlide(f"the {strategy} glide did not reach {depth} m within {t_max:.0f} s")
    x_end = sol.y_events[0][0][0]
    return GlideResult(float(x_end), float(sol.t_events[0][0]))
