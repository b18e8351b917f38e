"""Range-optimal glide to depth by direct collocation (section 3.3.2; the seed used DIDO).

States (x, z, V, gamma), control C_L in [C_L_min, C_L_max], free final time; maximise x(t_f)
subject to z(t_f) = depth. Terminal variants:
  free    - the end state is free (the glider may bleed speed in the last seconds);
  steady  - the glide ends on the steady polar-tangent optimum of the local current
            (V and gamma fixed), as the seed's (3.23) asks for gamma.
Radau collocation of degree 3 on a mesh clustered at both ends (the transients live there),
piecewise-constant C_L, CasADi + IPOPT. The model is pointmass.rhs, shared with the
integrator, so the two cannot disagree.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from . import pointmass
from .glide import SEED_GAMMA0, SEED_V0, Current
from .nlp import solve_nlp
from .polar import InfeasibleGlide, polar_optimum
from .vehicle import Vehicle

TERMINALS = ("free", "steady")
_DEGREE = 3


@dataclass
class OptimalGlide:
    range_m: float
    time_s: float
    t: np.ndarray        # mesh points, s
    states: np.ndarray   # (N+1, 4): x, z, V, gamma at mesh points
    C_L: np.ndarray      # (N,) per interval
    solve_s: float       # wall time of the NLP solve
    iterations: int

    def as_dict(self) -> dict:
        return {"range_m": self.range_m, "time_s": self.time_s}


def clustered_mesh(n: int) -> np.ndarray:
    """n intervals on [0, 1], Chebyshev-clustered at both ends."""
    return 0.5 * (1.0 - np.cos(np.pi * np.arange(n + 1) / n))


def solve_optimal(v: Vehicle, current: Current, depth: float, terminal: str = "steady",
                  V0: float = SEED_V0, gamma0: float = SEED_GAMMA0,
                  intervals: int = 80) -> OptimalGlide:
    if terminal not in TERMINALS:
        raise ValueError(f"unknown terminal {terminal!r} (expected one of {', '.join(TERMINALS)})")
    if not (math.isfinite(depth) and depth > 0):
        raise InfeasibleGlide(f"target depth must be a positive number of metres, got {depth}")
    current.check()
    p = pointmass.PointMassParams.of(v)
    start = polar_optimum(v, float(current.u(0.0)), current.w_c)
    end = polar_optimum(v, float(current.u(depth)), current.w_c)
    if end.sink_rate <= 0 or start.sink_rate <= 0:
        raise InfeasibleGlide("the steady optimum does not descend in this current")

    tau = clustered_mesh(intervals)
    colloc = np.append(0.0, ca.collocation_points(_DEGREE, "radau"))
    # Lagrange basis: C[j][r] = d/dtau of basis j at point r; D[j] = basis j at 1.
    C = np.zeros((_DEGREE + 1, _DEGREE + 1))
    D = np.zeros(_DEGREE + 1)
    for j in range(_DEGREE + 1):
        basis = np.poly1d([1.0])
        for r in range(_DEGREE + 1):
            if r != j:
                basis *= np.poly1d([1.0, -colloc[r]]) / (colloc[j] - colloc[r])
        D[j] = basis(1.0)
        dbasis = np.polyder(basis)
        for r in range(_DEGREE + 1):
            C[j, r] = dbasis(colloc[r])

    opti = ca.Opti()
    T = opti.variable()
    X = opti.variable(4, intervals + 1)
    Xc = [opti.variable(4, _DEGREE) for _ in range(intervals)]
    U = opti.variable(1, intervals)

    def f(xk, uk):
        out = pointmass.rhs(xk[2], xk[3], uk, current.u(xk[1]), current.w_c, p, m=ca)
        return ca.vertcat(*out)

    opti.subject_to(X[:, 0] == ca.DM([0.0, 0.0, V0, gamma0]))
    for k in range(intervals):
        h = T * (tau[k + 1] - tau[k])
        pts = [X[:, k]] + [Xc[k][:, j] for j in range(_DEGREE)]
        for r in range(1, _DEGREE + 1):
            deriv = sum(C[j, r] * pts[j] for j in range(_DEGREE + 1))
            opti.subject_to(deriv == h * f(pts[r], U[k]))
        opti.subject_to(X[:, k + 1] == sum(D[j] * pts[j] for j in range(_DEGREE + 1)))
    opti.subject_to(opti.bounded(v.C_L_min, U, v.C_L_max))
    opti.subject_to(X[2, :] >= 0.02)
    opti.subject_to(T >= 1.0)
    opti.subject_to(X[1, -1] == depth)
    if terminal == "steady":
        opti.subject_to(X[2, -1] == end.V)
        opti.subject_to(X[3, -1] == end.gamma)
    opti.minimize(-X[0, -1] / depth)

    # Initial guess: the steady polar glide (the answer on the long middle arc).
    T0 = depth / start.sink_rate
    opti.set_initial(T, T0)
    opti.set_initial(X[0, :], start.range_per_depth * depth * tau)
    opti.set_initial(X[1, :], depth * tau)
    opti.set_initial(X[2, :], start.V)
    opti.set_initial(X[3, :], start.gamma)
    for k in range(intervals):
        mid = tau[k] + (tau[k + 1] - tau[k]) * colloc[1:]
        opti.set_initial(Xc[k][0, :], start.range_per_depth * depth * mid)
        opti.set_initial(Xc[k][1, :], depth * mid)
        opti.set_initial(Xc[k][2, :], start.V)
        opti.set_initial(Xc[k][3, :], start.gamma)
    opti.set_initial(U, start.C_L)
    sol, solve_s = solve_nlp(opti, "collocation", tol=1e-10, max_iter=500, error=InfeasibleGlide)
    Tv = float(sol.value(T))
    Xv = np.asarray(sol.value(X)).T
    return OptimalGlide(range_m=float(Xv[-1, 0]), time_s=Tv, t=Tv * tau, states=Xv,
                        C_L=np.atleast_1d(np.asarray(sol.value(U))).ravel(), solve_s=solve_s,
                        iterations=int(opti.stats()["iter_count"]))
