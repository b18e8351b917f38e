"""The dive-to-climb pull-up of chapter 4: a fixed-time optimal control problem.

Model (4.1): V' = -C_D R_m V^2 - W_m sin(gamma), gamma' = C_L R_m V - W_m cos(gamma) / V, W_m' = U,
controls alpha (C_L = C_L_alpha alpha) and the pump rate U, cost (4.2)
J = 1/2 int (R_alpha (alpha/alpha_ref)^2 + R_U (U/U_ref)^2) dt with alpha_ref = 1 rad, U_ref = 1 m/s^3,
boundary conditions of Table 4.1 from the best glide (Table 3.2) to the mirrored climb.

Two independent solutions, compared:
- direct: Hermite-Simpson collocation (CasADi + IPOPT) from a naive guess; it finds the
  low-cost family reliably (ERRATA: a cold-started shooting solver can land on a worse one);
- indirect: the necessary conditions derived with sympy (adjoints, the corrected (4.4),
  (4.5)), solved as a TPBVP with scipy's solve_bvp, started from the direct solution with
  costates recovered from its controls. Its boundary residual, H = const and the second-order
  condition (4.6) are checked.
"""
from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field
from types import SimpleNamespace

import casadi as ca
import numpy as np
import sympy as sp
from scipy.integrate import solve_bvp

from . import rigidbody
from .nlp import solve_nlp
from .polar import polar_optimum
from .vehicle import Vehicle

ALPHA_REF = 1.0  # rad
U_REF = 1.0      # m/s^3


@dataclass
class PullupSolution:
    t: np.ndarray
    V: np.ndarray
    gamma: np.ndarray
    W_m: np.ndarray
    alpha: np.ndarray
    U: np.ndarray
    J: float
    method: str
    lambdas: np.ndarray | None = None   # (3, n): lambda_V, lambda_gamma, lambda_W (indirect)
    H: np.ndarray | None = None
    bc_residual: float = float("nan")
    second_order_margin: float = float("nan")  # min over t of (4.6): R_alpha/alpha_ref^2 - 2 K C_La^2 R_m V^2 lambda_V
    solve_s: float = 0.0
    extra: dict = field(default_factory=dict)

    def summary(self) -> dict:
        t_zero = _first_crossing(self.t, self.W_m)
        return {"J": self.J, "peak_V": float(self.V.max()), "min_gamma": float(self.gamma.min()),
                "peak_abs_U": float(np.abs(self.U).max()), "U0": float(self.U[0]), "alpha0": float(self.alpha[0]),
                "max_abs_alpha": float(np.abs(self.alpha).max()), "t_Wm_zero": t_zero}


def _first_crossing(t, y) -> float:
    idx = np.nonzero(np.sign(y[:-1]) != np.sign(y[1:]))[0]
    if idx.size == 0:
        return float("nan")
    i = idx[0]
    return float(t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i]))


@dataclass(frozen=True)
class PullupProblem:
    vehicle: Vehicle
    t_f: float          # s
    R_alpha: float = 1.0
    R_U: float = 1.0

    def __post_init__(self):
        for name in ("t_f", "R_alpha", "R_U"):
            val = getattr(self, name)
            if not (math.isfinite(val) and val > 0):
                raise ValueError(f"pull-up {name} must be positive and finite, got {val} "
                                 "(ERRATA: R_U = 0 is ill-posed, use a small R_U)")

    @property
    def boundary(self):
        """(V0, gamma0, W0) and (Vf, gamma_f, Wf) of Table 4.1."""
        o = polar_optimum(self.vehicle)
        W0 = self.vehicle.W_m
        return (o.V, o.gamma, W0), (o.V, -o.gamma, -W0)


def rates(V, gamma, W_m, alpha, U, p, m):
    """(V', gamma', W_m') of model (4.1): the point-mass rows of the rigid body (rigidbody.flight_rates)
    with alpha as a control and the pump rate U; sympy (`m` = sympy) or CasADi (`m` = casadi)."""
    return (*rigidbody.flight_rates(V, gamma, alpha, W_m, p, m), U)


# --- necessary conditions, derived once --------------------------------------------------

@functools.lru_cache(maxsize=1)
def necessary_conditions():
    """Sympy: Hamiltonian, adjoint rates, the stationary controls and (4.6), as numpy functions
    of (V, gamma, W, lambda_V, lambda_gamma, lambda_W, C_L_alpha, C_D0, K, R_m, R_alpha, R_U)."""
    V, g, W, lV, lg, lW, a, U = sp.symbols("V gamma W_m lambda_V lambda_gamma lambda_W alpha U", real=True)
    CLa, CD0, K, Rm, Ra, Ru = sp.symbols("C_L_alpha C_D0 K R_m R_alpha R_U", positive=True)
    f = list(rates(V, g, W, a, U, SimpleNamespace(C_L_alpha=CLa, C_D0=CD0, K=K, R_m=Rm), sp))  # (4.1)
    H = lV * f[0] + lg * f[1] + lW * U + sp.Rational(1, 2) * (Ra * (a / ALPHA_REF)**2 + Ru * (U / U_REF)**2)
    lam_dot = [-sp.diff(H, s) for s in (V, g, W)]                                         # (4.3)
    a_star = sp.solve(sp.diff(H, a), a)[0]       # corrected (4.4): lambda_gamma in the numerator
    U_star = sp.solve(sp.diff(H, U), U)[0]       # (4.5)
    d2H = sp.diff(H, a, 2)                       # (4.6): must be >= 0
    args = (V, g, W, lV, lg, lW, CLa, CD0, K, Rm, Ra, Ru)
    sub = {a: a_star, U: U_star}
    rhs = [e.subs(sub) for e in f + lam_dot]
    return {"args": args, "a_star": a_star, "U_star": U_star, "d2H": d2H,
            "rhs": sp.lambdify(args, rhs, "numpy"), "controls": sp.lambdify(args, [a_star, U_star], "numpy"),
            "H": sp.lambdify(args, H.subs(sub), "numpy"), "d2H_fn": sp.lambdify(args, d2H, "numpy")}


def _params(p: PullupProblem):
    v = p.vehicle
    return (v.C_L_alpha, v.C_D0, v.K, v.R_m, p.R_alpha, p.R_U)


# --- direct collocation ------------------------------------------------------------------

def solve_direct(p: PullupProblem, intervals: int = 150) -> PullupSolution:
    v = p.vehicle
    (V0, g0, W0), (Vf, gf, Wf) = p.boundary
    N, h = intervals, p.t_f / intervals
    opti = ca.Opti()
    X = opti.variable(3, N + 1)
    A = opti.variable(1, N + 1)
    U = opti.variable(1, N + 1)

    def f(x, a, u):
        return ca.vertcat(*rates(x[0], x[1], x[2], a, u, v, ca))

    def L(a, u):
        return 0.5 * (p.R_alpha * (a / ALPHA_REF)**2 + p.R_U * (u / U_REF)**2)

    J = 0
    for k in range(N):  # Hermite-Simpson, compressed form
        fk, fk1 = f(X[:, k], A[k], U[k]), f(X[:, k + 1], A[k + 1], U[k + 1])
        am, um = 0.5 * (A[k] + A[k + 1]), 0.5 * (U[k] + U[k + 1])
        xm = 0.5 * (X[:, k] + X[:, k + 1]) + h / 8 * (fk - fk1)
        opti.subject_to(X[:, k + 1] - X[:, k] == h / 6 * (fk + 4 * f(xm, am, um) + fk1))
        J += h / 6 * (L(A[k], U[k]) + 4 * L(am, um) + L(A[k + 1], U[k + 1]))
    opti.subject_to(X[:, 0] == ca.DM([V0, g0, W0]))
    opti.subject_to(X[:, N] == ca.DM([Vf, gf, Wf]))
    opti.subject_to(X[0, :] >= 0.05)
    tt = np.linspace(0.0, p.t_f, N + 1)
    # Naive guess: constant speed, linear glide angle and net weight.
    opti.set_initial(X[0, :], V0)
    opti.set_initial(X[1, :], g0 + (gf - g0) * tt / p.t_f)
    opti.set_initial(X[2, :], W0 + (Wf - W0) * tt / p.t_f)
    opti.set_initial(U, (Wf - W0) / p.t_f)
    opti.minimize(J)
    s, solve_s = solve_nlp(opti, "pull-up collocation", tol=1e-12, max_iter=1000)
    Xv = np.asarray(s.value(X))
    return PullupSolution(tt, Xv[0], Xv[1], Xv[2], np.asarray(s.value(A)).ravel(), np.asarray(s.value(U)).ravel(),
                          float(s.value(J)), "direct", solve_s=solve_s)


# --- indirect: TPBVP ---------------------------------------------------------------------

def costates_from_controls(p: PullupProblem, sol: PullupSolution) -> np.ndarray:
    """Recover (lambda_V, lambda_gamma, lambda_W) from a direct solution's controls: dH/dalpha = 0
    and lambda_W' = lambda_V sin(gamma) + lambda_gamma cos(gamma)/V with lambda_W = -R_U U (4.5)."""
    v = p.vehicle
    dU = np.gradient(sol.U, sol.t)
    lam = np.zeros((3, sol.t.size))
    for i in range(sol.t.size):
        V, g, a = sol.V[i], sol.gamma[i], sol.alpha[i]
        M = np.array([[-2 * v.K * v.C_L_alpha**2 * a * v.R_m * V**2, v.C_L_alpha * v.R_m * V],
                      [math.sin(g), math.cos(g) / V]])
        rhs = np.array([-p.R_alpha * a / ALPHA_REF**2, -p.R_U * dU[i] / U_REF**2])
        lam[:2, i] = np.linalg.solve(M, rhs)
    lam[2] = -p.R_U * sol.U / U_REF**2
    return lam


def solve_indirect(p: PullupProblem, guess: PullupSolution, tol: float = 1e-9) -> PullupSolution:
    nc = necessary_conditions()
    prm = _params(p)
    (V0, g0, W0), (Vf, gf, Wf) = p.boundary

    def ode(t, y):
        return np.vstack(nc["rhs"](*y, *prm))

    def bc(ya, yb):
        return np.array([ya[0] - V0, ya[1] - g0, ya[2] - W0, yb[0] - Vf, yb[1] - gf, yb[2] - Wf])

    y0 = np.vstack([guess.V, guess.gamma, guess.W_m, costates_from_controls(p, guess)])
    t0 = time.perf_counter()
    res = solve_bvp(ode, bc, guess.t, y0, tol=tol, max_nodes=20000)
    if not res.success:
        raise RuntimeError(f"pull-up TPBVP did not converge: {res.message}")
    t = np.linspace(0.0, p.t_f, 601)
    y = res.sol(t)
    a, U = nc["controls"](*y, *prm)
    a, U = np.broadcast_to(a, t.shape).astype(float), np.broadcast_to(U, t.shape).astype(float)
    L = 0.5 * (p.R_alpha * (a / ALPHA_REF)**2 + p.R_U * (U / U_REF)**2)
    J = float(np.trapezoid(L, t))  # dense uniform mesh on the smooth solution: ~1e-7 relative
    out = PullupSolution(t, y[0], y[1], y[2], a, U, J, "indirect", lambdas=y[3:],
                         H=np.asarray(nc["H"](*y, *prm), dtype=float),
                         bc_residual=float(np.max(np.abs(bc(res.sol(0.0), res.sol(p.t_f))))),
                         second_order_margin=float(np.min(nc["d2H_fn"](*y, *prm))),
                         solve_s=time.perf_counter() - t0)
    out.extra["bvp_nodes"] = int(res.x.size)
    return out


def solve(p: PullupProblem) -> tuple[PullupSolution, PullupSolution]:
    """Direct and indirect solutions of the same problem; the indirect one starts from the
    direct (lower-cost) family. Returns (indirect, direct)."""
    direct = solve_direct(p)
    return solve_indirect(p, direct), direct
