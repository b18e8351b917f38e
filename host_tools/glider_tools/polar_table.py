"""The polar-tangent lookup table the firmware flies, and its Python reference lookup.

The table stores the optimal C_L over normalised currents (u_c / c, w_c / c), c = sqrt(W_m/R_m),
so it serves any net buoyancy (polar.py). It stores C_L only: the firmware recomputes alpha,
V and gamma from C_L with the exact steady relations, and because the range per depth is
flat at the optimum, an interpolation error in C_L costs range only to second order.

The u axis is uniform on each side of an exact zero node. The w axis is uniform in log(s_min + w_c/c), the distance to the updraft
that would make the glider float (s_min is the smallest normalised sink rate): near it the range
per depth grows like 1/(s_min + w_c/c), so a fixed relative spacing keeps a fixed relative
error. The grid is the smallest candidate whose bilinear lookup, flown at the exact current,
keeps the range per depth within half the 0.2 % budget on a dense off-grid check set.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .polar import InfeasibleGlide, PolarShape, optimum_C_L_normalised, range_per_depth_normalised
from .vehicle import Vehicle

RANGE_BUDGET = 2e-3      # relative range-per-depth loss allowed anywhere in the domain
DESIGN_FRACTION = 0.5    # the generator aims at half the budget
DOMAIN_MARGIN = 1.10     # normalised domain = m/s domain / c, widened 10 % (net mass drifts)
# The firmware stores C_L as uint16 counts of 2^-16 (C_L < 1: 0 <= counts <= 65535): half the flash of
# float32 (6.3 KiB for the Slocum's 49 x 33), and a count times 2^-16 is exact in float32, so the
# firmware's C_L is this module's to the bit. The table here is the quantised one, so its check (and
# every lookup the tests compare with the firmware's) is of what is flown.
C_L_STEP = 2.0 ** -16
_CANDIDATES = [(n_u, n_w) for n_u, n_w in
               ((9, 7), (13, 9), (17, 11), (21, 13), (25, 17), (33, 21), (41, 27), (49, 33), (65, 41))]


@dataclass
class PolarTable:
    un: np.ndarray      # normalised u_c axis, increasing
    wn: np.ndarray      # normalised w_c axis, increasing
    C_L: np.ndarray     # (len(wn), len(un)) optimal lift coefficient
    max_loss: float     # worst relative range loss on the generator's check set

    def lookup_normalised(self, un: float, wn: float) -> tuple[float, bool]:
        """Bilinear lookup; outside the grid it clamps and says so (the firmware does the same)."""
        cu = min(max(un, self.un[0]), self.un[-1])
        cw = min(max(wn, self.wn[0]), self.wn[-1])
        clamped = (cu != un) or (cw != wn)
        iu = min(int(np.searchsorted(self.un, cu, side="right")) - 1, len(self.un) - 2)
        iw = min(int(np.searchsorted(self.wn, cw, side="right")) - 1, len(self.wn) - 2)
        tu = (cu - self.un[iu]) / (self.un[iu + 1] - self.un[iu])
        tw = (cw - self.wn[iw]) / (self.wn[iw + 1] - self.wn[iw])
        c = self.C_L
        val = ((1 - tw) * ((1 - tu) * c[iw, iu] + tu * c[iw, iu + 1])
               + tw * ((1 - tu) * c[iw + 1, iu] + tu * c[iw + 1, iu + 1]))
        return float(val), clamped

    def lookup(self, v: Vehicle, u_c: float, w_c: float) -> tuple[float, bool]:
        s = v.speed_scale
        return self.lookup_normalised(u_c / s, w_c / s)


def normalised_domain(v: Vehicle) -> tuple[tuple[float, float], tuple[float, float]]:
    s = v.speed_scale
    (u0, u1), (w0, w1) = v.table_u_c, v.table_w_c
    return (DOMAIN_MARGIN * u0 / s, DOMAIN_MARGIN * u1 / s), (DOMAIN_MARGIN * w0 / s, DOMAIN_MARGIN * w1 / s)


def _split(lo: float, hi: float, n: int) -> tuple[int, int]:
    """Points on each side of zero (zero shared) for an axis [lo, hi] of n points."""
    if not lo < 0 < hi:
        raise ValueError(f"the table domain must contain zero current, got [{lo}, {hi}]")
    n_lo = min(max(2, int(round((n - 1) * -lo / (hi - lo))) + 1), n - 1)
    return n_lo, n - n_lo + 1


def u_axis(u0: float, u1: float, n: int) -> np.ndarray:
    """Uniform on each side of an exact 0 node: still water flies exactly the (L/D)max glide."""
    a, b = _split(u0, u1, n)
    return np.concatenate([np.linspace(u0, 0.0, a), np.linspace(0.0, u1, b)[1:]])


def w_axis(shape: PolarShape, w0: float, w1: float, n: int) -> np.ndarray:
    """Log-spaced in the distance to the floating limit, with an exact 0 node."""
    s_min = shape.min_sink()
    a, b = _split(w0, w1, n)
    lo = np.geomspace(s_min + w0, s_min, a) - s_min
    hi = np.geomspace(s_min, s_min + w1, b) - s_min
    lo[0], lo[-1], hi[0], hi[-1] = w0, 0.0, 0.0, w1  # exact nodes despite round-off
    return np.concatenate([lo, hi[1:]])


def _solve_grid(shape: PolarShape, un: np.ndarray, wn: np.ndarray) -> np.ndarray:
    return np.array([[optimum_C_L_normalised(shape, float(u), float(w)) for u in un] for w in wn])


def check_points(v: Vehicle, n_u: int = 67, n_w: int = 43) -> tuple[np.ndarray, np.ndarray]:
    """Dense off-grid check set over the m/s domain of the vehicle file (normalised)."""
    s = v.speed_scale
    (u0, u1), (w0, w1) = v.table_u_c, v.table_w_c
    # Irrational offsets keep the points off every candidate grid.
    fu = (np.arange(n_u) + 0.5 * (np.sqrt(5) - 1)) / n_u
    fw = (np.arange(n_w) + 0.5 * (np.sqrt(3) - 1)) / n_w
    return (u0 + (u1 - u0) * fu) / s, (w0 + (w1 - w0) * fw) / s


def relative_losses(table: PolarTable, shape: PolarShape, un: np.ndarray, wn: np.ndarray,
                    exact: np.ndarray | None = None) -> np.ndarray:
    """Relative range-per-depth loss of flying the looked-up C_L instead of the exact optimum."""
    if exact is None:
        exact = _solve_grid(shape, un, wn)
    looked = np.array([[table.lookup_normalised(float(u), float(w))[0] for u in un] for w in wn])
    U, W = np.meshgrid(un, wn)
    best = range_per_depth_normalised(shape, exact, U, W)
    got = range_per_depth_normalised(shape, looked, U, W)
    return (best - got) / np.abs(best)


def quantised(C_L: np.ndarray, shape: PolarShape) -> np.ndarray:
    """C_L rounded to whole counts of C_L_STEP, the firmware's storage, and kept inside the vehicle's
    [C_L_min, C_L_max] (a rounded-up C_L_max would sit 7.6e-6 beyond it)."""
    lo, hi = np.ceil(shape.C_L_min / C_L_STEP), np.floor(shape.C_L_max / C_L_STEP)
    if not (0 <= lo <= hi <= 0xFFFF):
        raise ValueError(f"C_L bounds [{shape.C_L_min}, {shape.C_L_max}] do not fit uint16 counts of 2^-16")
    return np.clip(np.round(np.asarray(C_L, dtype=float) / C_L_STEP), lo, hi) * C_L_STEP


def C_L_counts(table: PolarTable) -> np.ndarray:
    """The table's C_L as the firmware's uint16 counts."""
    return np.round(table.C_L / C_L_STEP).astype(np.uint16)


def build_table(v: Vehicle) -> PolarTable:
    shape = PolarShape.of(v)
    (nu0, nu1), (nw0, nw1) = normalised_domain(v)
    if shape.min_sink() + nw0 <= 0:
        raise InfeasibleGlide(
            f"{v.path}: [guidance] table_w_c_min = {v.table_w_c[0]} m/s is an updraft the glider "
            "cannot descend through at every admissible C_L; raise it")
    cu, cw = check_points(v)
    exact = _solve_grid(shape, cu, cw)
    for n_u, n_w in _CANDIDATES:
        un, wn = u_axis(nu0, nu1, n_u), w_axis(shape, nw0, nw1, n_w)
        table = PolarTable(un, wn, quantised(_solve_grid(shape, un, wn), shape), 0.0)
        table.max_loss = float(relative_losses(table, shape, cu, cw, exact).max())
        if table.max_loss <= DESIGN_FRACTION * RANGE_BUDGET:
            return table
    raise RuntimeError(f"no candidate grid meets the range budget (best loss {table.max_loss:.2e})")
