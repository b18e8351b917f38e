"""Point-mass glider model in a current: eqs. (2.51)-(2.52) and f1..f4 of section 3.3.2.

Written once, evaluated with numpy (integration) or CasADi (collocation): pass the math
module as `m`. Conventions (ERRATA): z positive down, gamma < 0 in a dive, u_c > 0 tail
current, w_c > 0 downdraft. Inertial velocity = flow-relative velocity + current, so
    x' = V cos(gamma)                 = V_r cos(gamma_r) + u_c
    z' = -V sin(gamma)                = -V_r sin(gamma_r) + w_c
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .vehicle import Vehicle


@dataclass(frozen=True)
class PointMassParams:
    R_m: float  # 1/m
    W_m: float  # m/s^2
    C_D0: float
    K: float

    @classmethod
    def of(cls, v: Vehicle) -> "PointMassParams":
        return cls(R_m=v.R_m, W_m=v.W_m, C_D0=v.C_D0, K=v.K)


def relative_flow(V, gamma, u_c, w_c, m=np):
    """Flow-relative velocity components (a forward, b up) and V_r."""
    a = V * m.cos(gamma) - u_c
    b = V * m.sin(gamma) + w_c
    return a, b, m.sqrt(a * a + b * b)


def rhs(V, gamma, C_L, u_c, w_c, p: PointMassParams, m=np):
    """(x', z', V', gamma') of the point-mass model.

    Lift is normal to the relative velocity and drag opposite to it; projecting both on the
    inertial velocity direction gives f3/f4 of section 3.3.2 with
    cos(dgamma) = (a cos(gamma) + b sin(gamma)) / V_r, sin(dgamma) = (a sin(gamma) - b cos(gamma)) / V_r.
    """
    cg, sg = m.cos(gamma), m.sin(gamma)
    a, b, V_r = relative_flow(V, gamma, u_c, w_c, m)
    C_D = p.C_D0 + p.K * C_L * C_L  # eq. (2.46)
    along = a * cg + b * sg          # V_r cos(dgamma)
    across = a * sg - b * cg         # V_r sin(dgamma)
    V_dot = p.R_m * V_r * (C_L * across - C_D * along) - p.W_m * sg
    gamma_dot = (p.R_m * V_r * (C_L * along + C_D * across) - p.W_m * cg) / V
    return V * cg, -V * sg, V_dot, gamma_dot


def steady_relative(C_L, p: PointMassParams):
    """Flow-relative steady glide at lift coefficient C_L, eqs. (3.1)-(3.2) in the flow frame:
    returns (V_r, gamma_r). Valid for C_L > 0 and W_m > 0 (a dive)."""
    C_D = p.C_D0 + p.K * C_L * C_L
    norm = math.hypot(C_L, C_D)
    V_r = math.sqrt(p.W_m / (p.R_m * norm))
    return V_r, -math.atan2(C_D, C_L)
