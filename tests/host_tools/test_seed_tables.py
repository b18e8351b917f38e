"""Tables 3.3, 3.4 and 3.5 of the seed: gliding to 100 m in currents.

What the columns are (established by reproducing them, see ERRATA and issue notes):
- Polar: the STEADY glide at the polar tangent ("two steady glide conditions were also
  calculated", sec. 3.3.3.1). Tail-current rows and Table 3.5 reproduce within 0.8 m; the
  head-current rows come out 2.9-5.8 m longer than printed (ERRATA: 2-6 m).
- (L/D)max: the TRANSIENT from the stated inertial initial state V0 = 0.356 m/s,
  gamma0 = -0.4060 rad, holding C_L* (tail rows within 0.4 m, Table 3.5 to the second; head
  rows again 2.9-5.9 m long).
- DIDO: the range-optimal control (optimal.py); see test_optimal.py.
"""
import pytest

from glider_tools.glide import Current, glide_steady, glide_transient

DEPTH = 100.0

# u_c: (Polar range, time), ((L/D)max range, time)   -- Table 3.3
TABLE_3_3 = {
    -0.25: ((77, 482), (53, 710)), -0.20: ((102, 541), (88, 708)),
    -0.15: ((130, 592), (123, 705)), -0.10: ((160, 634), (158, 703)),
    -0.05: ((192, 669), (192, 701)), 0.00: ((233, 709), (233, 711)),
    0.05: ((268, 734), (267, 709)), 0.10: ((306, 755), (301, 706)),
    0.15: ((344, 771), (335, 704)), 0.20: ((383, 786), (369, 702)),
}
# w_c: (Polar range, time), ((L/D)max range, time)   -- Table 3.5
TABLE_3_5 = {
    -0.10: ((1303, 5851), (806, 2462)), -0.05: ((372, 1268), (361, 1103)),
    0.00: ((233, 710), (233, 711)), 0.05: ((173, 494), (171, 525)),
    0.10: ((140, 377), (136, 417)), 0.15: ((118, 306), (112, 345)),
    0.20: ((103, 259), (96, 295)),
}
TAIL_TOL_M = 1.5            # tail rows and Table 3.5: printed to the metre, +-1.5 m
HEAD_EXCESS_M = (1.0, 7.0)  # head rows: ours - printed, ERRATA says 2-6 m (we find 2.9-5.9)


def _check_range(ours, printed, head):
    if head:
        assert HEAD_EXCESS_M[0] <= ours - printed <= HEAD_EXCESS_M[1], (ours, printed)
    else:
        assert ours == pytest.approx(printed, abs=TAIL_TOL_M)


@pytest.mark.parametrize("u_c", sorted(TABLE_3_3))
def test_table_3_3_polar_column_steady(slocum, u_c):
    (R, T), _ = TABLE_3_3[u_c]
    r = glide_steady(slocum, "polar", Current.uniform(u_c), DEPTH)
    _check_range(r.range_m, R, u_c < 0)
    assert r.time_s == pytest.approx(T, rel=0.02)  # worst 1.3 % (head rows)


@pytest.mark.parametrize("u_c", sorted(TABLE_3_3))
def test_table_3_3_ldmax_column_transient(slocum, u_c):
    _, (R, T) = TABLE_3_3[u_c]
    r = glide_transient(slocum, "ldmax", Current.uniform(u_c), DEPTH)
    _check_range(r.range_m, R, u_c < 0)
    assert r.time_s == pytest.approx(T, rel=0.02 if u_c < 0 else 0.002)


@pytest.mark.parametrize("w_c", sorted(TABLE_3_5))
def test_table_3_5_polar_column_steady(slocum, w_c):
    (R, T), _ = TABLE_3_5[w_c]
    r = glide_steady(slocum, "polar", Current.uniform(0.0, w_c), DEPTH)
    _check_range(r.range_m, R, head=False)
    # The -0.10 row's printed Polar time (5851 s) disagrees with its own DIDO cell (6028 s);
    # we get 6032 s. Elsewhere the times agree within 1 %.
    assert r.time_s == pytest.approx(T, rel=0.035 if w_c == -0.10 else 0.01)


@pytest.mark.parametrize("w_c", sorted(TABLE_3_5))
def test_table_3_5_ldmax_column_transient(slocum, w_c):
    _, (R, T) = TABLE_3_5[w_c]
    r = glide_transient(slocum, "ldmax", Current.uniform(0.0, w_c), DEPTH)
    _check_range(r.range_m, R, head=False)
    assert r.time_s == pytest.approx(T, abs=1.5)


def test_table_3_4_linear_current(slocum):
    # -0.3 m/s head current at the surface, +0.15 m/s tail at 100 m: Polar 182 (623),
    # (L/D)max 173 (704). Here the transient polar glide (C_L following the local current)
    # reproduces: 183.8 m (630 s); (L/D)max transient 172.7 m (703 s).
    c = Current(-0.3, 0.15, 100.0, 0.0)
    polar = glide_transient(slocum, "polar", c, DEPTH)
    ldmax = glide_transient(slocum, "ldmax", c, DEPTH)
    assert polar.range_m == pytest.approx(182, abs=2.0)
    assert polar.time_s == pytest.approx(623, rel=0.015)
    assert ldmax.range_m == pytest.approx(173, abs=TAIL_TOL_M)
    assert ldmax.time_s == pytest.approx(704, abs=2.0)
    # The seed's claim for this case: optimising for the current gains about 5 % range in
    # 12 % less time.
    assert polar.range_m / ldmax.range_m - 1 == pytest.approx(0.05, abs=0.02)
    assert 1 - polar.time_s / ldmax.time_s == pytest.approx(0.12, abs=0.02)


@pytest.mark.parametrize("u_c, w_c", [(-0.2, 0.0), (0.1, 0.0), (0.0, 0.1), (0.0, -0.05)])
def test_transient_polar_beats_ldmax_and_settles_to_steady(slocum, u_c, w_c):
    c = Current.uniform(u_c, w_c)
    polar_t = glide_transient(slocum, "polar", c, DEPTH)
    assert polar_t.range_m >= glide_transient(slocum, "ldmax", c, DEPTH).range_m
    # The start transient costs or gains a few metres at most; on a 10x deeper dive the
    # per-depth figures agree to 0.5 %.
    deep_t = glide_transient(slocum, "polar", c, 10 * DEPTH)
    deep_s = glide_steady(slocum, "polar", c, 10 * DEPTH)
    assert deep_t.range_m == pytest.approx(deep_s.range_m, rel=0.005)


def test_fit_strategy_close_to_polar(slocum):
    # The seed's fits are within their residual of the exact optimum: flying them costs
    # under 0.5 % of the range in Table 3.3's currents.
    for u_c in (-0.25, -0.1, 0.1, 0.2):
        c = Current.uniform(u_c)
        assert glide_transient(slocum, "fit", c, DEPTH).range_m == pytest.approx(
            glide_transient(slocum, "polar", c, DEPTH).range_m, rel=0.005)


def test_infeasible_depth_and_bad_strategy(slocum):
    from glider_tools.polar import InfeasibleGlide
    with pytest.raises(InfeasibleGlide, match="positive"):
        glide_steady(slocum, "polar", Current.uniform(), -5.0)
    with pytest.raises(InfeasibleGlide, match="positive"):
        glide_transient(slocum, "polar", Current.uniform(), float("nan"))
    with pytest.raises(InfeasibleGlide, match="does not descend"):
        glide_steady(slocum, "ldmax", Current.uniform(0.0, -0.3), DEPTH)
    with pytest.raises(ValueError, match="unknown strategy"):
        glide_steady(slocum, "fastest", Current.uniform(), DEPTH)
    with pytest.raises(ValueError, match="one-dimensional"):
        glide_steady(slocum, "fit", Current.uniform(-0.1, 0.1), DEPTH)
