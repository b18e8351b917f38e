"""The order-2 singular arc of the rigid-body glide (chapter 5), derived with sympy.

Model (5.9): states (x, z, V, gamma, theta, q), control U_q entering q' only, alpha = theta - gamma.
Hamiltonian (5.15), adjoints lambda' = -dH/dchi (they contain no U_q). The switching function is
S = lambda_q (5.23); its time derivatives along the state-adjoint flow are taken symbolically
until U_q appears (in S^(4): order k = 2), and the generalised Legendre-Clebsch condition
(5.8) is (-1)^2 dS^(4)/dU_q >= 0.

On the singular surface lambda_x = -1, lambda_theta = lambda_q = 0 (5.18, 5.25). H, S'' and S''' are
linear in (lambda_z, lambda_V, lambda_gamma); solving H = S'' = S''' = 0 for them at a state, and
then S^(4) = 0 for U_q, gives U_q,sing as a pure state feedback of (V, gamma, theta, q).

In a uniform current the states are flow-relative (V_r, gamma_r): the flow-relative dynamics and
the adjoint equations are unchanged, and the current enters only through H = 0, which gains
lambda_x u_c + lambda_z w_c (since x' = V_r cos(gamma_r) + u_c, z' = -V_r sin(gamma_r) + w_c).
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
import sympy as sp


from . import moving_mass, rigidbody
from .polar import polar_optimum
from .vehicle import Vehicle

PARAM_NAMES = ("C_L_alpha", "C_D0", "K", "C_m0", "C_m_alpha", "C_m_q", "R_m", "R_I")


@dataclass(frozen=True)
class Derivation:
    states: tuple          # V, gamma, theta, q  (x, z are cyclic)
    lambdas: tuple         # lambda_x, lambda_z, lambda_V, lambda_gamma, lambda_theta, lambda_q
    U: sp.Symbol
    params: tuple          # symbols named PARAM_NAMES, then W_m
    currents: tuple        # u_c, w_c
    f: tuple               # drift of (V, gamma, theta, q)
    H: sp.Expr             # Hamiltonian with U_q, without current terms
    lambda_dot: tuple      # six adjoint rates
    S: tuple               # S, S', S'', S''', S''''
    order: int


@functools.lru_cache(maxsize=1)
def derive() -> Derivation:
    x, z, V, g, th, q = sp.symbols("x z V gamma theta q", real=True)
    lam = sp.symbols("lambda_x lambda_z lambda_V lambda_gamma lambda_theta lambda_q", real=True)
    U = sp.Symbol("U_q", real=True)
    CLa, CD0, K, Cm0, Cma, Cmq, Rm, RI = sp.symbols(" ".join(PARAM_NAMES), real=True)
    Wm = sp.Symbol("W_m", real=True)
    uc, wc = sp.symbols("u_c w_c", real=True)
    sym = SimpleNamespace(C_L_alpha=CLa, C_D0=CD0, K=K, C_m0=Cm0, C_m_alpha=Cma, C_m_q=Cmq, R_m=Rm, R_I=RI)
    chi = (x, z, V, g, th, q)
    f = (V * sp.cos(g), -V * sp.sin(g)) + tuple(rigidbody.rates(V, g, th, q, Wm, 0, sym, sp))  # (5.9)
    G = (0, 0, 0, 0, 0, 1)
    H = sum(l * (fi + gi * U) for l, fi, gi in zip(lam, f, G))   # (5.15)
    lam_dot = tuple(-sp.diff(H, s) for s in chi)                   # (5.16)
    Z = chi + lam
    F = tuple(fi + gi * U for fi, gi in zip(f, G)) + lam_dot      # (5.17)

    def ddt(e):
        return sp.expand(sum(sp.diff(e, zi) * Fi for zi, Fi in zip(Z, F)))

    S = [lam[5]]                                                   # (5.23)
    while sp.diff(S[-1], U) == 0:
        S.append(ddt(S[-1]))
        if len(S) > 7:
            raise RuntimeError("control does not appear in the switching-function derivatives")
    order = (len(S) - 1) // 2
    return Derivation(states=(V, g, th, q), lambdas=lam, U=U, params=(CLa, CD0, K, Cm0, Cma, Cmq, Rm, RI, Wm),
                      currents=(uc, wc), f=f[2:], H=H, lambda_dot=lam_dot, S=tuple(S), order=order)


def surface_rows(d: Derivation):
    """Coefficient rows over (lambda_x, lambda_z, lambda_V, lambda_gamma) on the surface
    lambda_theta = lambda_q = 0: H (with current terms, U_q-free since lambda_q = 0), S'', S''',
    and S'''' split as a + U_q b. Every expression is linear in the lambdas."""
    lx, lz, lV, lg, lth, lq = d.lambdas
    uc, wc = d.currents
    on = {lth: 0, lq: 0}
    H_c = sp.expand(d.H.subs(on)) + lx * uc + lz * wc
    S4 = sp.expand(d.S[4].subs(on))
    S4b = sp.diff(S4, d.U)
    S4a = sp.expand(S4 - d.U * S4b)
    exprs = (H_c, sp.expand(d.S[2].subs(on)), sp.expand(d.S[3].subs(on)), S4a, sp.expand(S4b))
    return [[sp.expand(e).coeff(l) for l in (lx, lz, lV, lg)] for e in exprs]


def param_values(v: Vehicle, W_m: float | None = None) -> list[float]:
    return [v.C_L_alpha, v.C_D0, v.K, v.C_m0, v.C_m_alpha, v.C_m_q, v.R_m, v.R_I,
            v.W_m if W_m is None else W_m]


@functools.lru_cache(maxsize=1)
def _rows_fn():
    d = derive()
    return sp.lambdify(d.states + d.params + d.currents, surface_rows(d), "math")


def singular_feedback(v: Vehicle, state, u_c: float = 0.0, w_c: float = 0.0,
                      W_m: float | None = None) -> tuple[float, np.ndarray]:
    """U_q,sing and the surface adjoints (lambda_x..lambda_gamma) at a flow-relative state."""
    M = np.array(_rows_fn()(*state, *param_values(v, W_m), u_c, w_c), dtype=float)
    lam = np.r_[-1.0, np.linalg.solve(M[:3, 1:], M[:3, 0])]  # lambda_x = -1 (5.18)
    return float(-(M[3] @ lam) / (M[4] @ lam)), lam


@dataclass
class SingularEquilibrium:
    state: np.ndarray      # V_r, gamma_r, theta, q at the polar-tangent optimum of the current
    lambdas: np.ndarray    # lambda_x, lambda_z, lambda_V, lambda_gamma (lambda_theta = lambda_q = 0)
    U_q: float             # rad/s^2, from S'''' = 0
    U_q_trim: float        # -C_M R_I V^2, eq. (5.37)
    legendre_clebsch: float  # (-1)^k dS^(2k)/dU_q, must be >= 0


def equilibrium(v: Vehicle, u_c: float = 0.0, w_c: float = 0.0) -> SingularEquilibrium:
    o = polar_optimum(v, u_c, w_c)
    state = np.array([o.V_r, o.gamma_r, o.gamma_r + o.alpha, 0.0])
    U, lam = singular_feedback(v, state, u_c, w_c)
    d = derive()
    M = np.array(_rows_fn()(*state, *param_values(v), u_c, w_c), dtype=float)
    lc = (-1) ** d.order * float(M[4] @ lam)
    return SingularEquilibrium(state, lam, U, rigidbody.trim_uq(o.alpha, o.V_r, v), lc)


def closed_loop_rhs(v: Vehicle, state, u_c=0.0, w_c=0.0, W_m=None) -> np.ndarray:
    """(V, gamma, theta, q)' of the flow-relative model under U_q,sing."""
    U, _ = singular_feedback(v, state, u_c, w_c, W_m)
    return np.array(rigidbody.rates(*state, v.W_m if W_m is None else W_m, U, v, math))


def _jacobian(fun, x0, h=1e-6):
    x0 = np.asarray(x0, float)
    cols = []
    for i in range(len(x0)):
        e = np.zeros_like(x0)
        e[i] = h
        cols.append((fun(x0 + e) - fun(x0 - e)) / (2 * h))
    return np.array(cols).T


@functools.lru_cache(maxsize=1)
def _full_system():
    """Jacobians of the state-adjoint system (5.17) over Z = (V, gamma, theta, q, lambda x6), with
    U_q = U_q(Z) from S'''' = 0 (the seed's 5.33 form), as numeric functions."""
    d = derive()
    Zs = d.states + d.lambdas
    F = sp.Matrix([fi + (d.U if i == 3 else 0) for i, fi in enumerate(d.f)] + list(d.lambda_dot))
    S4 = d.S[4]
    Uz = -sp.expand(S4.subs(d.U, 0)) / sp.diff(S4, d.U)
    args = Zs + (d.U,) + d.params
    return (sp.lambdify(args, F.jacobian(Zs), "numpy"), sp.lambdify(args, F.diff(d.U), "numpy"),
            sp.lambdify(Zs + d.params, sp.Matrix([Uz]).jacobian(Zs), "numpy"))


@dataclass
class Linearisation:
    A: np.ndarray              # 10x10, correct: the adjoint rows carry no dU_q/dZ
    A_printed: np.ndarray      # with the seed's extra -dU_q/d(V, gamma, theta, q) in the lambda_q column
    eig: np.ndarray
    eig_printed: np.ndarray
    eig_surface: np.ndarray    # the closed-loop (V, gamma, theta, q) under the state feedback


def linearise(v: Vehicle, u_c: float = 0.0, w_c: float = 0.0) -> Linearisation:
    eq = equilibrium(v, u_c, w_c)
    dF, dFdU, dU = _full_system()
    Z0 = list(eq.state) + list(eq.lambdas) + [0.0, 0.0]
    pv = param_values(v)
    du = np.array(dU(*Z0, *pv), dtype=float)
    A = np.array(dF(*Z0, eq.U_q, *pv), dtype=float) + np.array(dFdU(*Z0, eq.U_q, *pv), dtype=float) @ du
    B = A.copy()
    B[6:10, 9] -= du[0, :4]  # rows lambda_V..lambda_q, column lambda_q: the printed (5.43)-(5.44)
    J = _jacobian(lambda s: closed_loop_rhs(v, s, u_c, w_c), eq.state)
    srt = lambda e: e[np.lexsort((e.imag, e.real))]  # noqa: E731
    return Linearisation(A, B, srt(np.linalg.eigvals(A)), srt(np.linalg.eigvals(B)), srt(np.linalg.eigvals(J)))


def report(v: Vehicle, u_c: float = 0.0, w_c: float = 0.0) -> dict:
    """The `glider-tools singular` figures."""
    eq = equilibrium(v, u_c, w_c)
    lin = linearise(v, u_c, w_c)
    theta = float(eq.state[2])
    lo, hi = moving_mass.uq_limits(v, theta)
    return {"lambda_x": eq.lambdas[0], "lambda_z": eq.lambdas[1], "lambda_V": eq.lambdas[2],
            "lambda_gamma": eq.lambdas[3], "Uq_star": eq.U_q, "Uq_limits": [lo, hi],
            "mass_position_m": moving_mass.mass_from_uq(v, eq.U_q, theta),
            "max_pitch_accel": moving_mass.max_pitch_accel(v),
            "theta": theta, "order": derive().order, "legendre_clebsch": eq.legendre_clebsch,
            "eigenvalues_surface": [[float(e.real), float(e.imag)] for e in lin.eig_surface],
            "eigenvalues_printed_form": [[float(e.real), float(e.imag)] for e in lin.eig_printed]}
