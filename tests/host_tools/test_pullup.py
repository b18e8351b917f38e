"""Chapter 4: the point-mass pull-up TPBVP, and the flyable rigid-body schedule."""
import math

import numpy as np
import pytest

from glider_tools import pullup_flyable as pf
from glider_tools.pullup import PullupProblem, necessary_conditions, solve


@pytest.fixture(scope="module")
def tf_family(slocum):
    return {tf: solve(PullupProblem(slocum, tf, 1.0, 1.0)) for tf in (30.0, 40.0, 50.0, 60.0)}


@pytest.fixture(scope="module")
def ru_family(slocum):
    return {ru: solve(PullupProblem(slocum, 30.0, 1.0, ru)) for ru in (0.01, 1.0, 10.0, 100.0)}


def test_necessary_conditions_corrected_4_4():
    nc = necessary_conditions()
    import sympy as sp
    V, g, W, lV, lg, lW, CLa, CD0, K, Rm, Ra, Ru = nc["args"]
    # ERRATA (4.4): alpha = lambda_gamma C_La R_m V / (2 K C_La^2 R_m V^2 lambda_V - lambda_0 R_alpha/alpha_ref^2)
    assert sp.simplify(nc["a_star"] - lg * CLa * Rm * V / (2 * K * CLa**2 * Rm * V**2 * lV - Ra)) == 0
    assert sp.simplify(nc["U_star"] + lW / Ru) == 0               # (4.5)
    assert sp.simplify(nc["d2H"] - (Ra - 2 * K * CLa**2 * Rm * V**2 * lV)) == 0   # (4.6)


@pytest.mark.parametrize("which", ["tf", "ru"])
def test_tpbvp_residual_hamiltonian_second_order_and_direct_agree(tf_family, ru_family, which):
    for ind, direct in (tf_family if which == "tf" else ru_family).values():
        assert ind.bc_residual < 1e-6                       # boundary residual
        assert np.ptp(ind.H) < 1e-8 * max(1.0, abs(ind.H).max())  # fixed t_f: H constant
        assert ind.second_order_margin > 0                  # (4.6) holds everywhere
        # The indirect solution started from the direct one and both give the same cost:
        # the same (lower-cost) extremal family. 1e-4: Hermite-Simpson with 150 intervals.
        assert ind.J == pytest.approx(direct.J, rel=1e-4)


def test_section_4_2_trends_in_t_f(tf_family):
    s = {tf: ind.summary() for tf, (ind, _) in tf_family.items()}
    tfs = sorted(s)
    for a, b in zip(tfs, tfs[1:]):
        assert s[b]["J"] < s[a]["J"]                        # more time, cheaper
        assert s[b]["peak_V"] > s[a]["peak_V"]              # "longer t_f: larger peak velocities"
        assert s[b]["min_gamma"] < s[a]["min_gamma"]        # "... larger negative flight path angles"
        assert s[b]["peak_abs_U"] < s[a]["peak_abs_U"]      # "shorter time: larger peak pump rates"
    for tf in tfs:
        assert s[tf]["U0"] > 0                               # "pump rate initially positive" (heavier)
        assert abs(s[tf]["alpha0"]) < math.radians(1.0)      # "AoA begins near zero" (eq. is 4.7 deg)
        assert s[tf]["max_abs_alpha"] < 0.55 / 3.2           # "well below the stall value"
        # ERRATA: W_m crosses zero 10-14 s before t_f (not "in the last ten seconds")
        assert 10.0 <= tf - s[tf]["t_Wm_zero"] <= 14.5
    # ERRATA: the point-mass optimum dives to -70..-83 deg with peak speeds 0.85-1.2 m/s
    assert -83 <= math.degrees(s[60.0]["min_gamma"]) <= math.degrees(s[30.0]["min_gamma"]) <= -69
    assert 0.84 <= s[30.0]["peak_V"] < s[60.0]["peak_V"] <= 1.2


def test_section_4_2_trends_in_R_U(ru_family):
    s = {ru: ind.summary() for ru, (ind, _) in ru_family.items()}
    rus = sorted(s)
    for a, b in zip(rus, rus[1:]):
        assert s[b]["peak_abs_U"] < s[a]["peak_abs_U"]       # larger R_U/R_alpha: smaller pump rates
        assert s[b]["max_abs_alpha"] > s[a]["max_abs_alpha"]  # ... and larger AoA excursions
        assert s[b]["peak_V"] < s[a]["peak_V"]               # lower peak velocities
        assert s[b]["min_gamma"] > s[a]["min_gamma"]         # shallower paths
    # "a constant pump rate approximates the extremal pump history as R_U/R_alpha grows"
    ind100 = ru_family[100.0][0]
    ind1 = ru_family[1.0][0]
    spread = lambda sol: np.std(sol.U) / abs(np.mean(sol.U))  # noqa: E731
    assert spread(ind100) < spread(ind1)


def test_bad_pullup_problems(slocum):
    with pytest.raises(ValueError, match="R_U"):
        PullupProblem(slocum, 30.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="t_f"):
        PullupProblem(slocum, float("nan"))


@pytest.fixture(scope="module")
def schedules(slocum):
    return pf.solve_schedule_set(slocum)


def test_flyable_schedules_respect_every_limit(slocum, schedules):
    lim = pf.Limits.of(slocum)
    for s in schedules:
        X, eps = s.states, 1e-6
        assert np.all(np.abs(s.alpha) <= lim.alpha_max + eps)                 # below stall, with margin
        assert np.all(np.abs(s.alpha) < slocum.alpha_stall)
        assert np.all(np.abs(X[:, 2]) <= lim.theta_max + eps)                 # pitch the mass can hold
        assert np.all((X[:, 5] >= slocum.mm_r1x_min - eps) & (X[:, 5] <= slocum.mm_r1x_max + eps))
        assert np.all(np.abs(s.r_dot) <= slocum.mm_speed_max * pf.RATE_AUTHORITY + eps)
        assert np.all(np.abs(s.pump_rate(slocum)) <= slocum.pump_rate_max * pf.RATE_AUTHORITY + 1e-9)
        vol = -X[:, 4] * slocum.m_eff / (slocum.rho * slocum.g)
        assert np.all((vol >= slocum.pump_volume_min - 1e-9) & (vol <= slocum.pump_volume_max + 1e-9))


def test_flyable_schedule_flown_open_loop_meets_end_conditions(slocum, schedules):
    # Integrated with the rigid-body model and the schedule's own (piecewise-linear) controls,
    # the end state is the climb equilibrium within: 1e-3 m/s, 1e-3 rad, 1e-3 rad/s, 1e-4 m/s^2
    # of W_m, 0.1 mm of mass travel; and no limit is crossed on the way.
    target = pf.equilibrium_state(slocum, climb=True)
    for s in schedules:
        X = pf.integrate_open_loop(slocum, s)
        err = np.abs(X[-1] - target)
        assert np.all(err <= [1e-3, 1e-3, 1e-3, 1e-3, 1e-4, 1e-4]), (s.t_f, s.R_U, err)
        assert np.all(np.abs(X[:, 2] - X[:, 1]) < slocum.stall_margin * slocum.alpha_stall + 1e-4)


def test_default_schedule_rationale_still_holds(slocum, schedules):
    # The reasons written at DEFAULT_SCHEDULE, as checks: it sinks under 1 m below where it
    # started (0.67 m measured), never reaches the pump-volume limit, and costs within 2 % of
    # the cheapest schedule with the same weights.
    lim = pf.Limits.of(slocum)
    d = next(s for s in schedules if (s.t_f, s.R_U / s.R_alpha) == pf.DEFAULT_SCHEDULE)
    assert np.max(pf.depth_change(d)) < 1.0
    assert np.max(np.abs(d.states[:, 4])) < 0.99 * lim.W_max
    assert d.J <= 1.02 * min(s.J for s in schedules if s.R_U / s.R_alpha == pf.DEFAULT_SCHEDULE[1])
