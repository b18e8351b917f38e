"""The range-optimal dive leg a real vehicle can fly: optimal.py's problem with the pitch
dynamics of model 5.9 and the moving-mass servo.

The point-mass optimum (optimal.py) changes C_L instantly. A glider changes it by pitching, and
pitch follows the moving mass, whose servo has a speed limit (0.4 cm/s on the Slocum file).
From a start far from the best glide (the seed's inertial start in a downdraft is 15 deg nose
up, the glide wants -22 deg) that limit costs range no controller can win back. This problem
says how much: it is what any pitch controller can achieve at best, so a SIL result can be
judged against the physics as well as against the point mass.

Formulation (uniform currents):
  states  x, z (inertial), V_r, gamma_r, theta, q (model 5.9, relative to the water) and the
          mass position r1x; control: the mass speed r1x' (|r1x'| <= speed_max, r1x within
          travel), moment of the moving mass from section 5.3;
  start   the scenario's initial glide: V_r, gamma_r from the inertial V0, gamma0 and the
          current, pitch at the (L/D)max angle of attack, q = 0, mass at trim
          (initial_rigid_state, shared with the SIL plant's start);
  admissible C_L_min <= C_L_alpha alpha <= C_L_max, the point-mass problem's bounds, so the
          point mass is a relaxation of this problem and its range an upper bound;
  end     after a horizon T (default 60 s) the vehicle is in the rigid-body equilibrium of the
          polar optimum for the current, and flies it to the target depth; objective
          x(T) + (depth - z(T)) dx/dz of that glide.
Hermite-Simpson collocation at 0.25 s; a tiny penalty on mass speed keeps the servo trace
smooth (it moves the range by well under a millimetre, tested).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from . import moving_mass, rigidbody
from .glide import Current
from .nlp import solve_nlp
from .optimal import SEED_GAMMA0, SEED_V0, InfeasibleGlide
from .polar import ldmax_C_L, polar_optimum
from .vehicle import Vehicle

STEP = 0.25                # s, collocation interval
MASS_SPEED_WEIGHT = 1e-4   # of mean((r1x' / speed_max)^2) against metres of range


def initial_rigid_state(v: Vehicle, u_c: float, w_c: float, V0: float, gamma0: float) -> tuple:
    """(V_r, gamma_r, theta, r1x) of a vehicle with inertial velocity (V0, gamma0) in a uniform
    current, flying the (L/D)max angle of attack, its mass at the trim of that flight (5.37)."""
    alpha = ldmax_C_L(v) / v.C_L_alpha
    vx, vz = V0 * math.cos(gamma0) - u_c, -V0 * math.sin(gamma0) - w_c  # relative to the water, z down
    V_r, gamma_r = math.hypot(vx, vz), math.atan2(-vz, vx)
    theta = gamma_r + alpha
    return V_r, gamma_r, theta, moving_mass.mass_from_uq(v, rigidbody.trim_uq(alpha, V_r, v), theta)


@dataclass
class RigidOptimalGlide:
    range_m: float
    time_s: float
    horizon_s: float
    t: np.ndarray         # s, the collocation nodes over the horizon
    states: np.ndarray    # (n, 7): x, z, V_r, gamma_r, theta, q, r1x
    r1x_rate: np.ndarray  # m/s
    servo_limited: float  # fraction of the horizon at full servo speed
    solve_s: float

    @property
    def alpha(self) -> np.ndarray:
        return self.states[:, 4] - self.states[:, 3]

    def as_dict(self) -> dict:
        return {"range_m": self.range_m, "time_s": self.time_s}


def solve_optimal_rigid(v: Vehicle, current: Current, depth: float, V0: float = SEED_V0,
                        gamma0: float = SEED_GAMMA0, horizon: float = 60.0, speed_fraction: float = 1.0,
                        step: float = STEP) -> RigidOptimalGlide:
    if not (math.isfinite(depth) and depth > 0):
        raise InfeasibleGlide(f"target depth must be a positive number of metres, got {depth}")
    current.check()
    if not current.is_uniform:
        raise ValueError("the rigid-body optimum is solved for uniform currents only")
    if not (horizon > 0 and speed_fraction > 0 and step > 0):
        raise ValueError(f"need horizon, speed_fraction, step > 0, got {horizon}, {speed_fraction}, {step}")
    u_c, w_c = current.u_surface, current.w_c
    end = polar_optimum(v, u_c, w_c)
    if end.sink_rate <= 0:
        raise InfeasibleGlide("the steady optimum does not descend in this current")
    T = min(horizon, 0.5 * depth / end.sink_rate)  # the end glide must start above the target
    Vr0, gr0, th0, r0 = initial_rigid_state(v, u_c, w_c, V0, gamma0)
    thf = end.gamma_r + end.alpha
    rf = moving_mass.mass_from_uq(v, rigidbody.trim_uq(end.alpha, end.V_r, v), thf)
    speed = speed_fraction * v.mm_speed_max

    N = max(int(round(T / step)), 8)
    h = T / N
    opti = ca.Opti()
    X = opti.variable(7, N + 1)
    R = opti.variable(1, N + 1)

    def f(x, rd):
        Vr, g, th, q, r = x[2], x[3], x[4], x[5], x[6]
        dV, dg, dth, dq = rigidbody.rates(Vr, g, th, q, v.W_m, rigidbody.moving_mass_uq(r, th, v, ca), v, ca)
        return ca.vertcat(Vr * ca.cos(g) + u_c, -Vr * ca.sin(g) + w_c, dV, dg, dth, dq, rd)

    for k in range(N):
        fk, fk1 = f(X[:, k], R[k]), f(X[:, k + 1], R[k + 1])
        xm = 0.5 * (X[:, k] + X[:, k + 1]) + h / 8 * (fk - fk1)
        opti.subject_to(X[:, k + 1] - X[:, k] == h / 6 * (fk + 4 * f(xm, 0.5 * (R[k] + R[k + 1])) + fk1))
        opti.subject_to(opti.bounded(v.C_L_min, v.C_L_alpha * (xm[4] - xm[3]), v.C_L_max))
    opti.subject_to(X[:, 0] == ca.DM([0.0, 0.0, Vr0, gr0, th0, 0.0, r0]))
    opti.subject_to(X[2:, N] == ca.DM([end.V_r, end.gamma_r, thf, 0.0, rf]))
    opti.subject_to(opti.bounded(-speed, R, speed))
    opti.subject_to(opti.bounded(v.mm_r1x_min, X[6, :], v.mm_r1x_max))
    # the start may sit outside the C_L bounds (it flies the (L/D)max alpha): bound from node 1
    opti.subject_to(opti.bounded(v.C_L_min, v.C_L_alpha * (X[4, 1:] - X[3, 1:]), v.C_L_max))
    opti.subject_to(X[2, :] >= 0.05)
    tt = np.linspace(0.0, T, N + 1)
    opti.set_initial(X[0, :], tt * end.sink_rate * end.range_per_depth)
    opti.set_initial(X[1, :], tt * end.sink_rate)
    for i, val in ((2, end.V_r), (3, end.gamma_r), (4, thf), (6, rf)):
        opti.set_initial(X[i, :], val)
    J = X[0, N] + (depth - X[1, N]) * end.range_per_depth
    opti.minimize(-J + MASS_SPEED_WEIGHT * ca.sumsqr(R / speed) / N)
    sol, solve_s = solve_nlp(opti, "rigid-body collocation", tol=1e-9, max_iter=3000, error=InfeasibleGlide)
    Xv, Rv = np.asarray(sol.value(X)).T, np.asarray(sol.value(R)).ravel()
    z_T = float(Xv[-1, 1])
    return RigidOptimalGlide(range_m=float(sol.value(J)), time_s=T + (depth - z_T) / end.sink_rate, horizon_s=T,
                             t=tt, states=Xv, r1x_rate=Rv,
                             servo_limited=float(np.mean(np.abs(Rv) > 0.99 * speed)), solve_s=solve_s)
