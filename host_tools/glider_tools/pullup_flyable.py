"""A pull-up the vehicle can fly: chapter 4's transition solved for the rigid-body model.

The point-mass optimum (pullup.py) dives to -70..-80 deg, which the moving mass cannot hold.
Here the same transition, dive equilibrium to the mirrored climb, is solved with the pitch
dynamics (5.9) and the moving-mass moment of section 5.3, by Hermite-Simpson collocation,
with the limits of the vehicle file:
  mass travel r1x_min..r1x_max and speed <= speed_max (the mass position is a state, its
  speed the control); pump volume within volume_min..volume_max (neutral at zero volume)
  and rate <= rate_max; |alpha| <= stall_margin * C_L_max / C_L_alpha; |theta| within what
  full mass travel can hold against the pendulum moment (90 % of atan(r1x_max / r1z)).
Cost: (4.2) plus a small penalty on mass speed (keeps the schedule smooth).
The collocation nodes are the schedule's fixed step (SCHEDULE_STEP).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

from . import moving_mass, rigidbody
from .nlp import solve_nlp
from .polar import polar_optimum
from .pullup import ALPHA_REF, U_REF
from .vehicle import Vehicle

MASS_SPEED_WEIGHT = 1e-3   # relative weight of (r1x' / speed_max)^2 in the cost
PITCH_HOLD_FRACTION = 0.9
# The schedule plans with part of each actuator held back, so the firmware's tracking loop has
# authority left: at full servo speed the 0.4 cm/s mass drive is the binding limit on 50-95 %
# of every schedule (measured), which would leave none.
RATE_AUTHORITY = 0.8       # of mass speed and pump rate
VOLUME_AUTHORITY = 0.9     # of pump displacement
SCHEDULE_STEP = 0.5        # s


@dataclass(frozen=True)
class Limits:
    alpha_max: float   # rad
    theta_max: float   # rad
    W_min: float       # m/s^2 (pump full light)
    W_max: float       # m/s^2 (pump full heavy)
    U_max: float       # m/s^3 (pump rate)
    r_min: float
    r_max: float
    r_speed: float

    @classmethod
    def of(cls, v: Vehicle) -> "Limits":
        k = -v.net_mass(1.0) * v.g / v.m_eff  # W_m lost per m^3 pumped (more volume = lighter)
        return cls(alpha_max=v.stall_margin * v.alpha_stall,
                   theta_max=PITCH_HOLD_FRACTION * math.atan2(min(abs(v.mm_r1x_min), v.mm_r1x_max), v.mm_r1z),
                   W_min=-k * VOLUME_AUTHORITY * v.pump_volume_max, W_max=-k * VOLUME_AUTHORITY * v.pump_volume_min,
                   U_max=k * RATE_AUTHORITY * v.pump_rate_max,
                   r_min=v.mm_r1x_min, r_max=v.mm_r1x_max, r_speed=RATE_AUTHORITY * v.mm_speed_max)


def equilibrium_state(v: Vehicle, climb: bool) -> np.ndarray:
    """(V, gamma, theta, q, W_m, r1x) of the best glide, diving or (mirrored) climbing."""
    o = polar_optimum(v)
    s = -1.0 if climb else 1.0
    gamma, alpha = s * o.gamma, s * o.alpha
    theta = gamma + alpha
    U_trim = rigidbody.trim_uq(alpha, o.V, v)   # (5.37)
    return np.array([o.V, gamma, theta, 0.0, s * v.W_m, moving_mass.mass_from_uq(v, U_trim, theta)])


@dataclass
class FlyableSchedule:
    t_f: float
    R_alpha: float
    R_U: float
    t: np.ndarray        # s, at SCHEDULE_STEP
    states: np.ndarray   # (n, 6): V, gamma, theta, q, W_m, r1x
    r_dot: np.ndarray    # m/s
    U: np.ndarray        # W_m' (m/s^3); pump volume rate = -U m_eff / (rho g)
    J: float
    solve_s: float

    @property
    def alpha(self):
        return self.states[:, 2] - self.states[:, 1]

    def pump_rate(self, v: Vehicle) -> np.ndarray:  # m^3/s
        return self.U * v.m_eff / (v.net_mass(1.0) * v.g)

    def summary(self) -> dict:
        V, g = self.states[:, 0], self.states[:, 1]
        W = self.states[:, 4]
        idx = np.nonzero(np.sign(W[:-1]) != np.sign(W[1:]))[0]
        t_zero = float(self.t[idx[0]]) if idx.size else float("nan")
        return {"J": self.J, "peak_V": float(V.max()), "min_gamma": float(g.min()),
                "peak_abs_U": float(np.abs(self.U).max()), "U0": float(self.U[0]), "alpha0": float(self.alpha[0]),
                "max_abs_alpha": float(np.abs(self.alpha).max()), "t_Wm_zero": t_zero,
                "max_abs_theta": float(np.abs(self.states[:, 2]).max())}


def _f(v: Vehicle, x, r_dot, U, m):
    V, g, th, q, W, r = (x[i] for i in range(6))
    Uq = rigidbody.moving_mass_uq(r, th, v, m)
    dV, dg, dth, dq = rigidbody.rates(V, g, th, q, W, Uq, v, m)
    return dV, dg, dth, dq, U, r_dot


def solve_flyable(v: Vehicle, t_f: float, R_alpha: float = 1.0, R_U: float = 1.0) -> FlyableSchedule:
    """Best of two starts (a straight pitch-up guess, and one that dives first): ERRATA warns
    of several extremal families, so the lower J is kept."""
    if not (math.isfinite(t_f) and t_f > 0 and R_alpha > 0 and R_U > 0):
        raise ValueError(f"need t_f, R_alpha, R_U > 0, got {t_f}, {R_alpha}, {R_U}")
    best, errors = None, []
    for dip in (0.0, 0.4):
        try:
            cand = _solve_once(v, t_f, R_alpha, R_U, dip)
        except RuntimeError as e:
            errors.append(str(e))
            continue
        if best is None or cand.J < best.J:
            best = cand
    if best is None:
        raise RuntimeError("; ".join(errors))
    return best


def _solve_once(v: Vehicle, t_f: float, R_alpha: float, R_U: float, dip: float) -> FlyableSchedule:
    lim = Limits.of(v)
    x0, xf = equilibrium_state(v, False), equilibrium_state(v, True)
    # The collocation nodes are the schedule samples, so the firmware flies exactly the
    # piecewise-linear controls the solver optimised.
    N = max(int(round(t_f / SCHEDULE_STEP)), 4)
    h = t_f / N
    opti = ca.Opti()
    X = opti.variable(6, N + 1)
    R = opti.variable(1, N + 1)  # mass speed
    U = opti.variable(1, N + 1)  # W_m rate

    def f(x, rd, u):
        return ca.vertcat(*_f(v, x, rd, u, ca))

    def L(x, rd, u):
        a = x[2] - x[1]
        return 0.5 * (R_alpha * (a / ALPHA_REF)**2 + R_U * (u / U_REF)**2
                      + MASS_SPEED_WEIGHT * R_alpha * (rd / lim.r_speed)**2 * 1e-2)

    J = 0
    for k in range(N):
        fk, fk1 = f(X[:, k], R[k], U[k]), f(X[:, k + 1], R[k + 1], U[k + 1])
        rm, um = 0.5 * (R[k] + R[k + 1]), 0.5 * (U[k] + U[k + 1])
        xm = 0.5 * (X[:, k] + X[:, k + 1]) + h / 8 * (fk - fk1)
        opti.subject_to(X[:, k + 1] - X[:, k] == h / 6 * (fk + 4 * f(xm, rm, um) + fk1))
        opti.subject_to(opti.bounded(-lim.alpha_max, xm[2] - xm[1], lim.alpha_max))
        J += h / 6 * (L(X[:, k], R[k], U[k]) + 4 * L(xm, rm, um) + L(X[:, k + 1], R[k + 1], U[k + 1]))
    opti.subject_to(X[:, 0] == ca.DM(x0))
    opti.subject_to(X[:, N] == ca.DM(xf))
    opti.subject_to(opti.bounded(-lim.alpha_max, X[2, :] - X[1, :], lim.alpha_max))
    opti.subject_to(opti.bounded(-lim.theta_max, X[2, :], lim.theta_max))
    opti.subject_to(opti.bounded(lim.W_min, X[4, :], lim.W_max))
    opti.subject_to(opti.bounded(lim.r_min, X[5, :], lim.r_max))
    opti.subject_to(opti.bounded(-lim.r_speed, R, lim.r_speed))
    opti.subject_to(opti.bounded(-lim.U_max, U, lim.U_max))
    opti.subject_to(X[0, :] >= 0.1)
    tt = np.linspace(0.0, t_f, N + 1)
    for i in range(6):
        opti.set_initial(X[i, :], x0[i] + (xf[i] - x0[i]) * tt / t_f)
    bump = np.sin(np.pi * tt / t_f)
    opti.set_initial(X[1, :], x0[1] + (xf[1] - x0[1]) * tt / t_f - dip * bump)  # dive first
    opti.set_initial(X[2, :], x0[2] + (xf[2] - x0[2]) * tt / t_f - dip * bump)
    opti.set_initial(U, (xf[4] - x0[4]) / t_f)
    opti.set_initial(R, (xf[5] - x0[5]) / t_f)
    opti.minimize(J)
    s, solve_s = solve_nlp(opti, f"flyable pull-up (t_f={t_f}, R_U/R_alpha={R_U / R_alpha})", tol=1e-10, max_iter=3000)
    Xv, Rv, Uv = np.asarray(s.value(X)), np.asarray(s.value(R)).ravel(), np.asarray(s.value(U)).ravel()
    return FlyableSchedule(t_f, R_alpha, R_U, tt, Xv.T, Rv, Uv, float(s.value(J)), solve_s)


def integrate_open_loop(v: Vehicle, sched: FlyableSchedule) -> np.ndarray:
    """Fly the schedule's controls (linear between samples) in the rigid-body model from the
    dive equilibrium; returns the states at the schedule times."""
    def rhs(t, x):
        rd, u = np.interp(t, sched.t, sched.r_dot), np.interp(t, sched.t, sched.U)
        return list(_f(v, x, rd, u, math))
    sol = solve_ivp(rhs, (0.0, sched.t_f), sched.states[0], t_eval=sched.t, rtol=1e-10, atol=1e-12, max_step=0.05)
    return sol.y.T


# The schedule set the firmware carries, and its default (see DEFAULT_SCHEDULE).
SCHEDULE_SET = tuple((t_f, ratio) for t_f in (40.0, 50.0, 60.0) for ratio in (1.0, 10.0))
# Default: t_f = 60 s, R_U/R_alpha = 1. Measured on the set (Slocum file): every schedule drives
# the mass at its planning speed most of the time (74-95 %), and 30 s is infeasible at 80 %
# servo speed. The 60 s / 1 schedule spends the least time there (74 %), never reaches the pump
# volume limit, uses the full pump rate only 9 % of the time, and climbs 8.9 m during the
# manoeuvre, sinking at most 0.7 m below where it was triggered (the R_U/R_alpha = 10 ones sink
# 9-13 m first). Its cost is within 1 % of the cheapest (50 s / 1).
DEFAULT_SCHEDULE = (60.0, 1.0)


def _solve_entry(args):
    v, t_f, ratio = args
    return solve_flyable(v, t_f, 1.0, ratio)


def solve_schedule_set(v: Vehicle, processes: int = 2) -> list[FlyableSchedule]:
    """All schedules of SCHEDULE_SET, solved in parallel (each solve is independent)."""
    jobs = [(v, t_f, ratio) for t_f, ratio in SCHEDULE_SET]
    if processes <= 1:
        return [_solve_entry(j) for j in jobs]
    import multiprocessing as mp
    with mp.get_context("fork").Pool(processes) as pool:
        return pool.map(_solve_entry, jobs)


def depth_change(sched: FlyableSchedule) -> np.ndarray:
    """z(t) - z(0) along the schedule (trapezoid on z' = -V sin(gamma)), m, positive = deeper."""
    zdot = -sched.states[:, 0] * np.sin(sched.states[:, 1])
    return np.concatenate([[0.0], np.cumsum(0.5 * (zdot[1:] + zdot[:-1]) * np.diff(sched.t))])
