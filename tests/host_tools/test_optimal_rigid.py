"""The achievable optimum: the range-optimal dive leg with pitch dynamics (5.9) and the servo.

Values measured here (Slocum file, 100 m, the seed's inertial start V0 = 0.356 m/s,
gamma0 = -0.4060 rad), with the point-mass optimum (optimal.py, terminal `steady`) beside them:
    current            rigid body   point mass
    still water        232.6498     232.6498   (the start is the steady (L/D)max glide)
    u_c = -0.2 m/s     107.029      107.044
    w_c = +0.2 m/s      99.521      101.474
"""
import pytest

from glider_tools import optimal_rigid
from glider_tools.glide import Current, glide_transient
from glider_tools.optimal import solve_optimal
from glider_tools.optimal_rigid import initial_rigid_state, solve_optimal_rigid
from glider_tools.polar import InfeasibleGlide

DOWN = Current.uniform(0.0, 0.2)
CURRENTS = {"still": Current.uniform(0.0, 0.0), "head-0.2": Current.uniform(-0.2, 0.0), "down+0.2": DOWN}


@pytest.fixture(scope="module")
def solved(slocum):
    """(rigid, point mass) per current, solved once (about 4 s per rigid solve)."""
    return {k: (solve_optimal_rigid(slocum, c, 100.0), solve_optimal(slocum, c, 100.0, "steady"))
            for k, c in CURRENTS.items()}


@pytest.fixture(scope="module")
def downdraft(solved):
    return solved["down+0.2"][0]


@pytest.mark.parametrize("name", list(CURRENTS))
def test_the_point_mass_is_a_relaxation_so_an_upper_bound(solved, name):
    rigid, point = solved[name]
    assert rigid.range_m <= point.range_m + 1e-4   # 0.1 mm: collocation tolerance of both
    assert rigid.range_m > 0.98 * point.range_m


def test_still_water_from_the_steady_best_glide_loses_nothing(solved):
    rigid, point = solved["still"]
    assert rigid.range_m == pytest.approx(point.range_m, abs=1e-4)  # both 232.6498
    assert rigid.servo_limited == 0.0


def test_downdraft_value_and_what_binds(downdraft):
    assert downdraft.range_m == pytest.approx(99.521, abs=0.01)  # measured 99.5211
    assert downdraft.time_s == pytest.approx(262.1, abs=0.5)
    assert downdraft.servo_limited > 0.3   # the 0.4 cm/s servo runs at full speed 40 % of the first 60 s
    theta = downdraft.states[:, 4]
    assert theta.min() < theta[-1] - 0.15   # it pitches well past the glide to gather speed, as the point mass does


def test_a_faster_servo_approaches_the_point_mass(slocum, solved, downdraft):
    fast3 = solve_optimal_rigid(slocum, DOWN, 100.0, speed_fraction=3.0)
    fast30 = solve_optimal_rigid(slocum, DOWN, 100.0, speed_fraction=30.0)
    point = solved["down+0.2"][1]
    assert downdraft.range_m < fast3.range_m < fast30.range_m < point.range_m
    assert fast30.range_m == pytest.approx(point.range_m, rel=3e-3)  # measured 101.27 vs 101.47 (pitch inertia)


def forward_range(v, sol, current, depth=100.0):
    """The collocation's servo-rate history flown forward by an independent integrator (scipy
    DOP853 on the same model 5.9, the rate interpolated linearly as Hermite-Simpson does), then
    the steady end glide: (range to depth, state at the horizon)."""
    import math

    import numpy as np
    from scipy.integrate import solve_ivp

    from glider_tools import rigidbody
    from glider_tools.polar import polar_optimum
    u_c, w_c = current.u_surface, current.w_c

    def rhs(t, y):
        x, z, V, g, th, q, r = y
        rate = np.interp(t, sol.t, sol.r1x_rate)
        dV, dg, dth, dq = rigidbody.rates(V, g, th, q, v.W_m, rigidbody.moving_mass_uq(r, th, v, math), v, math)
        return [V * math.cos(g) + u_c, -V * math.sin(g) + w_c, dV, dg, dth, dq, rate]
    ivp = solve_ivp(rhs, (0.0, sol.t[-1]), sol.states[0], method="DOP853", rtol=1e-11, atol=1e-12,
                    max_step=0.05)
    end = ivp.y[:, -1]
    return end[0] + (depth - end[1]) * polar_optimum(v, u_c, w_c).range_per_depth, end


def test_the_achievable_optimum_flies_forward_to_the_same_range(slocum, downdraft):
    """An independent check of the transcription: its control history, integrated forward, ends on
    the collocation's final state and reaches the same range (mm)."""
    R, end = forward_range(slocum, downdraft, DOWN)
    assert abs(end[0] - downdraft.states[-1, 0]) < 2e-3 and abs(end[1] - downdraft.states[-1, 1]) < 2e-3  # m
    assert abs(end[4] - downdraft.states[-1, 4]) < 1e-4                                                   # rad
    assert R == pytest.approx(downdraft.range_m, abs=5e-3)


def test_no_pitch_controller_captures_80_percent_of_the_point_mass_gain_in_the_downdraft(slocum, solved, downdraft):
    """The issue's downdraft target, judged against the physics: the best any controller can fly
    (flown forward from the collocation's controls, not the solver's own objective) captures about
    two thirds of the point-mass optimum's gain over the (L/D)max transient."""
    point = solved["down+0.2"][1].range_m
    ldmax = glide_transient(slocum, "ldmax", DOWN, 100.0).range_m  # 95.63
    flown, _ = forward_range(slocum, downdraft, DOWN)
    captured = (flown - ldmax) / (point - ldmax)
    assert captured < 0.80
    assert captured == pytest.approx(0.666, abs=0.01)  # regression pin: measured 0.666


@pytest.mark.slow
def test_mesh_horizon_and_smoothing_do_not_move_the_answer(slocum, downdraft, monkeypatch):
    assert solve_optimal_rigid(slocum, DOWN, 100.0, step=0.125).range_m == pytest.approx(downdraft.range_m, abs=1e-3)
    assert solve_optimal_rigid(slocum, DOWN, 100.0, horizon=90.0).range_m == pytest.approx(downdraft.range_m, abs=1e-3)
    monkeypatch.setattr(optimal_rigid, "MASS_SPEED_WEIGHT", 1e-3)
    assert solve_optimal_rigid(slocum, DOWN, 100.0).range_m == pytest.approx(downdraft.range_m, abs=1e-3)


def test_the_start_is_the_seed_glide_relative_to_the_water(slocum):
    V_r, gamma_r, theta, r1x = initial_rigid_state(slocum, 0.0, 0.2, 0.356, -0.4060)
    assert V_r == pytest.approx(0.332, abs=1e-3) and gamma_r == pytest.approx(0.180, abs=1e-3)  # rising in the water
    assert theta == pytest.approx(0.262, abs=1e-3)   # +15 deg nose up
    assert slocum.mm_r1x_min < r1x < 0.0


def test_bad_input(slocum):
    with pytest.raises(ValueError, match="uniform"):
        solve_optimal_rigid(slocum, Current(-0.3, 0.1, 100.0, 0.0), 100.0)
    with pytest.raises(InfeasibleGlide, match="depth"):
        solve_optimal_rigid(slocum, DOWN, -5.0)
    with pytest.raises(ValueError, match="speed_fraction"):
        solve_optimal_rigid(slocum, DOWN, 100.0, speed_fraction=0.0)
