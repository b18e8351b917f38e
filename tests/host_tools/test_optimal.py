"""Range-optimal glide by direct collocation (the seed's DIDO problem, section 3.3.2)."""
import numpy as np
import pytest

from glider_tools.glide import Current, glide_transient
from glider_tools.optimal import solve_optimal
from glider_tools.polar import InfeasibleGlide, polar_optimum

# Our converged values (terminal `free`, 80 Radau-3 intervals; doubling the mesh moves them by
# under 1 cm), and the seed's DIDO cells. ERRATA: DIDO is not fully converged, about +-5 m.
#   current: (ours range m, ours time s, DIDO range m)
CONVERGED_U = {-0.25: (82.38, 490.5, 78), -0.20: (107.82, 551.5, 103), -0.15: (136.11, 606.5, 132),
               -0.10: (166.84, 652.5, 164), -0.05: (199.57, 689.3, 197), 0.00: (233.84, 718.0, 232),
               0.05: (269.32, 740.1, 269), 0.10: (305.73, 757.3, 301), 0.15: (342.89, 770.8, 344),
               0.20: (380.69, 781.6, 383)}
CONVERGED_W = {-0.10: (1310.76, 6057.6, 1304), -0.05: (374.55, 1285.9, 372), 0.05: (173.93, 498.2, 173),
               0.10: (140.02, 382.4, 140), 0.15: (117.92, 311.2, 118), 0.20: (102.24, 263.2, 103)}
DIDO_NOISE_M, DIDO_NOISE_REL = 5.0, 0.006  # +-5 m, or 0.6 % on the 1300 m updraft row
RECORD_TOL_M, RECORD_TOL_S = 0.02, 0.2      # recorded to 2 decimals


def _check(r, ours, dido):
    R, T, D = ours
    assert r.range_m == pytest.approx(R, abs=RECORD_TOL_M)
    assert r.time_s == pytest.approx(T, abs=RECORD_TOL_S)
    assert abs(r.range_m - D) <= max(DIDO_NOISE_M, DIDO_NOISE_REL * D)


@pytest.mark.parametrize("u_c", [-0.20, 0.00, 0.10])
def test_dido_column_table_3_3_fast_rows(slocum, u_c):
    _check(solve_optimal(slocum, Current.uniform(u_c), 100.0, "free"), CONVERGED_U[u_c], CONVERGED_U[u_c][2])


@pytest.mark.parametrize("w_c", [-0.10, 0.20])
def test_dido_column_table_3_5_fast_rows(slocum, w_c):
    _check(solve_optimal(slocum, Current.uniform(0.0, w_c), 100.0, "free"), CONVERGED_W[w_c], CONVERGED_W[w_c][2])


@pytest.mark.slow
@pytest.mark.parametrize("key", [("u", u) for u in CONVERGED_U] + [("w", w) for w in CONVERGED_W])
def test_dido_columns_every_row(slocum, key):
    kind, c = key
    cur = Current.uniform(c) if kind == "u" else Current.uniform(0.0, c)
    rec = (CONVERGED_U if kind == "u" else CONVERGED_W)[c]
    _check(solve_optimal(slocum, cur, 100.0, "free"), rec, rec[2])


@pytest.mark.parametrize("terminal", ["free", "steady"])
def test_mesh_converged_and_middle_arc_is_polar_tangent(slocum, terminal):
    cur = Current.uniform(-0.2)
    coarse = solve_optimal(slocum, cur, 100.0, terminal, intervals=80)
    fine = solve_optimal(slocum, cur, 100.0, terminal, intervals=160)
    assert abs(fine.range_m - coarse.range_m) < 0.01  # doubling the mesh: < 1 cm
    # The long middle arc flies the exact polar-tangent C_L (to 1e-4; we see ~3e-6).
    t_mid = 0.5 * (fine.t[:-1] + fine.t[1:])
    middle = (t_mid > 0.2 * fine.time_s) & (t_mid < 0.8 * fine.time_s)
    assert np.max(np.abs(fine.C_L[middle] - polar_optimum(slocum, -0.2).C_L)) < 1e-4


def test_optimum_ordering(slocum):
    # free end >= steady end >= any strategy that ends (nearly) steady, from the same start.
    cur = Current.uniform(0.1)
    free = solve_optimal(slocum, cur, 100.0, "free")
    steady = solve_optimal(slocum, cur, 100.0, "steady")
    polar = glide_transient(slocum, "polar", cur, 100.0)
    assert free.range_m >= steady.range_m >= polar.range_m - 0.05
    # the steady variant ends on the polar optimum of the current
    end = polar_optimum(slocum, 0.1)
    assert steady.states[-1, 2] == pytest.approx(end.V, abs=1e-9)
    assert steady.states[-1, 3] == pytest.approx(end.gamma, abs=1e-9)


@pytest.mark.slow
def test_table_3_4_dido(slocum):
    # Table 3.4 DIDO: 184 m (629 s). Ours: free 185.64 m (631.8 s), steady 184.19 m (626.6 s).
    r = solve_optimal(slocum, Current(-0.3, 0.15, 100.0, 0.0), 100.0, "steady")
    assert r.range_m == pytest.approx(184.19, abs=RECORD_TOL_M)
    assert abs(r.range_m - 184) <= DIDO_NOISE_M


def test_bad_requests(slocum):
    with pytest.raises(ValueError, match="unknown terminal"):
        solve_optimal(slocum, Current.uniform(), 100.0, "loose")
    with pytest.raises(InfeasibleGlide, match="positive"):
        solve_optimal(slocum, Current.uniform(), 0.0)
    with pytest.raises(InfeasibleGlide, match="updraft"):
        solve_optimal(slocum, Current.uniform(0.0, -0.3), 100.0)
