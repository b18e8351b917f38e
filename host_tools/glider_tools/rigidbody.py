"""Vertical-plane rigid-body glider of chapter 5 (model 5.9), the one copy of its equations.

Evaluated symbolically (sympy, for the singular-arc derivation), in CasADi (collocation) and
numerically (math/numpy): pass the module as `m` and a parameter object with the vehicle's
attribute names (a `Vehicle`, or a namespace of sympy symbols).
    V'     = -C_D R_m V^2 - W_m sin(gamma)                  (2.51)
    gamma' = C_L R_m V - W_m cos(gamma) / V                 (2.52)
    theta' = q
    q'     = C_M R_I V^2 + U_q                              (2.53)
with alpha = theta - gamma, C_L = C_L_alpha alpha, C_D = C_D0 + K C_L^2, C_M = C_m0 + C_m_alpha alpha + C_m_q q.
"""
from __future__ import annotations


def flight_rates(V, gamma, alpha, W_m, p, m):
    """(V', gamma') at angle of attack alpha, (2.51)-(2.52): the point-mass rows, also model (4.1)."""
    C_L = p.C_L_alpha * alpha
    C_D = p.C_D0 + p.K * C_L * C_L
    return (-C_D * p.R_m * V * V - W_m * m.sin(gamma),
            C_L * p.R_m * V - W_m / V * m.cos(gamma))


def rates(V, gamma, theta, q, W_m, U_q, p, m):
    alpha = theta - gamma
    C_M = p.C_m0 + p.C_m_alpha * alpha + p.C_m_q * q
    return (*flight_rates(V, gamma, alpha, W_m, p, m),
            q,
            C_M * p.R_I * V * V + U_q)


def moving_mass_uq(r1x, theta, p, m):
    """Added pitch acceleration of the moving mass (section 5.3): -m_1 g (r1x cos + r1z sin) / I_q."""
    return -p.mm_mass * p.g * (r1x * m.cos(theta) + p.mm_r1z * m.sin(theta)) / p.I_q


def trim_uq(alpha, V, p):
    """The trim control U_q* = -C_M R_I V^2 at q = 0 (5.37): what holds the pitch at alpha and V."""
    return -(p.C_m0 + p.C_m_alpha * alpha) * p.R_I * V * V
