"""Exact polar-tangent optimum in currents (section 3.3.1), and the seed's curve fits.

At fixed net weight the steady glide at lift coefficient C_L has, in the flow frame,
V_r = sqrt(W_m / R_m) (C_L^2 + C_D^2)^(-1/4) and tan(gamma_r) = -C_D / C_L (eqs. 3.1-3.2, no
small-angle approximation). With c = sqrt(W_m / R_m), the flow-relative horizontal speed is
c * C_L n and the sink rate c * C_D n, n = (C_L^2 + C_D^2)^(-3/4). The ground distance per depth
    dx/dz = (C_L n + u_c / c) / (C_D n + w_c / c)
depends on the currents only through u_c / c and w_c / c: one normalised table serves any
net buoyancy. The optimum maximises dx/dz over C_L in [C_L_min, C_L_max].
"""
from __future__ import annotations

import math
from dataclasses import dataclass, asdict

import numpy as np
from scipy.optimize import brentq

from .vehicle import Vehicle


class InfeasibleGlide(ValueError):
    """No steady descent exists (or range per depth is unbounded) for these currents."""


@dataclass(frozen=True)
class PolarShape:
    """What the normalised optimum depends on: the drag polar and the C_L bounds."""
    C_D0: float
    K: float
    C_L_min: float
    C_L_max: float

    @classmethod
    def of(cls, v: Vehicle) -> "PolarShape":
        return cls(v.C_D0, v.K, v.C_L_min, v.C_L_max)

    def speeds(self, C_L):
        """Normalised flow-relative (horizontal speed, sink rate) at C_L (array or scalar)."""
        C_D = self.C_D0 + self.K * C_L * C_L
        n = (C_L * C_L + C_D * C_D) ** -0.75
        return C_L * n, C_D * n

    def min_sink(self) -> float:
        """Smallest normalised sink rate over the admissible C_L (checked on a fine grid;
        for the exact polar it is at C_L_max, see ERRATA)."""
        cl = np.linspace(self.C_L_min, self.C_L_max, 2001)
        return float(np.min(self.speeds(cl)[1]))


def _stationarity(C_L: float, shape: PolarShape, un: float, wn: float) -> float:
    """Numerator of d(dx/dz)/dC_L: h'(s + wn) - (h + un) s'. Its root is the tangent point;
    solving it (not maximising a flat objective) gives C_L to machine precision."""
    C_D = shape.C_D0 + shape.K * C_L * C_L
    dC_D = 2.0 * shape.K * C_L
    N = C_L * C_L + C_D * C_D
    n = N ** -0.75
    dn = -0.75 * N ** -1.75 * (2.0 * C_L + 2.0 * C_D * dC_D)
    h, s = C_L * n, C_D * n
    dh, ds = n + C_L * dn, dC_D * n + C_D * dn
    return dh * (s + wn) - (h + un) * ds


def range_per_depth_normalised(shape: PolarShape, C_L, un, wn):
    h, s = shape.speeds(C_L)
    return (h + un) / (s + wn)


_SCAN = 48  # coarse scan to bracket the tangent point; the objective is unimodal but this is cheap


def optimum_C_L_normalised(shape: PolarShape, un: float, wn: float) -> float:
    """The C_L that maximises dx/dz for normalised currents (un, wn)."""
    if not (math.isfinite(un) and math.isfinite(wn)):
        raise ValueError(f"currents must be finite, got u_c/c={un}, w_c/c={wn}")
    if shape.min_sink() + wn <= 0.0:
        raise InfeasibleGlide(
            f"updraft w_c/c = {wn:.4f} reaches the minimum sink rate {shape.min_sink():.4f} "
            "(normalised): the glider does not descend at every admissible C_L and the range "
            "per depth is unbounded")
    cl = np.linspace(shape.C_L_min, shape.C_L_max, _SCAN)
    i = int(np.argmax(range_per_depth_normalised(shape, cl, un, wn)))
    best = float(cl[i])
    for lo, hi in ((cl[max(i - 1, 0)], best), (best, cl[min(i + 1, _SCAN - 1)])):
        if lo < hi and _stationarity(lo, shape, un, wn) * _stationarity(hi, shape, un, wn) <= 0:
            return float(brentq(_stationarity, lo, hi, args=(shape, un, wn), xtol=1e-15, rtol=1e-15))
    return best  # no stationary point beside the best scan point: it is a bound


@dataclass(frozen=True)
class SteadyGlide:
    C_L: float
    alpha: float           # rad
    V: float               # inertial speed, m/s
    gamma: float           # inertial glide angle, rad
    V_r: float             # flow-relative speed, m/s
    gamma_r: float         # flow-relative glide angle, rad
    range_per_depth: float  # dx/dz, m/m
    sink_rate: float       # inertial dz/dt, m/s
    at_C_L_limit: bool     # the optimum sits on a C_L bound

    def as_dict(self) -> dict:
        return asdict(self)


def steady_glide(v: Vehicle, C_L: float, u_c: float = 0.0, w_c: float = 0.0,
                 at_limit: bool = False) -> SteadyGlide:
    """The steady dive at lift coefficient C_L in a uniform current (u_c, w_c)."""
    shape = PolarShape.of(v)
    c = v.speed_scale
    h, s = shape.speeds(C_L)
    C_D = v.C_D(C_L)
    V_r = c * math.hypot(C_L, C_D) ** -0.5
    gamma_r = -math.atan2(C_D, C_L)
    vx, sink = c * h + u_c, c * s + w_c  # inertial horizontal speed and dz/dt
    return SteadyGlide(C_L=C_L, alpha=C_L / v.C_L_alpha, V=math.hypot(vx, sink),
                       gamma=math.atan2(-sink, vx), V_r=V_r, gamma_r=gamma_r,
                       range_per_depth=vx / sink, sink_rate=sink, at_C_L_limit=at_limit)


def polar_optimum(v: Vehicle, u_c: float = 0.0, w_c: float = 0.0) -> SteadyGlide:
    """Exact polar-tangent optimum for uniform currents u_c, w_c (m/s)."""
    shape = PolarShape.of(v)
    c = v.speed_scale
    if math.isfinite(w_c) and shape.min_sink() + w_c / c <= 0.0:
        raise InfeasibleGlide(
            f"updraft w_c = {w_c} m/s is at least the minimum sink rate {c * shape.min_sink():.4f} m/s "
            f"at net mass {v.m_net} kg: the range per depth is unbounded (the glider can float)")
    C_L = optimum_C_L_normalised(shape, u_c / c, w_c / c)
    tol = 1e-9
    at_limit = C_L <= v.C_L_min + tol or C_L >= v.C_L_max - tol
    return steady_glide(v, C_L, u_c, w_c, at_limit)


def ldmax_C_L(v: Vehicle) -> float:
    """C_L of the still-water best glide, C_D0 = K C_L^2 (section 3.1)."""
    return math.sqrt(v.C_D0 / v.K)


# --- The seed's second-order curve fits (Slocum only; for comparison, not for flight) ---
# Per ERRATA they give C_L and the INERTIAL V, gamma as functions of the signed current.

def fit_horizontal(u_c: float) -> dict:
    """Eqs. (3.10)-(3.12), fitted on u_c in [-0.40, 0.20] m/s."""
    return {"C_L": -0.161 * u_c**2 + 0.396 * u_c + 0.259,
            "V": 1.206 * u_c**2 + 0.591 * u_c + 0.349,
            "gamma": -3.000 * u_c**2 + 1.243 * u_c - 0.399}


def fit_vertical(w_c: float) -> dict:
    """Eqs. (3.26)-(3.29), fitted on w_c in [-0.10, 0.20] m/s (updraft < 0 uses 3.26)."""
    C_L = (26.411 * w_c**2 + 0.319 * w_c + 0.270) if w_c < 0 else (1.519 * w_c**2 - 0.755 * w_c + 0.259)
    return {"C_L": C_L,
            "V": -0.657 * w_c**2 + 1.120 * w_c + 0.353,
            "gamma": 4.303 * w_c**2 - 2.672 * w_c - 0.401}
