"""The one way the host tools call IPOPT on a CasADi Opti problem."""
from __future__ import annotations

import time

import casadi as ca


def solve_nlp(opti: ca.Opti, what: str, tol: float, max_iter: int, error: type[Exception] = RuntimeError):
    """Quiet IPOPT; returns (solution, seconds). On failure raises `error` naming `what` and
    IPOPT's return status."""
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes", "tol": tol, "max_iter": max_iter})
    t0 = time.perf_counter()
    try:
        sol = opti.solve()
    except RuntimeError as e:
        raise error(f"{what} did not converge: {opti.stats().get('return_status', e)}") from None
    return sol, time.perf_counter() - t0
