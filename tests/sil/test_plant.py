"""The plant on its own: its steady glide is the point-mass equilibrium of Table 3.2."""
import math

import pytest
from scipy.optimize import brentq

from glider_sil import actuators
from glider_sil.plant import CurrentField, Plant
from glider_sil.plant.currents import ScenarioError


def trimmed(slocum, alpha, munk=False):
    from glider_tools.polar import steady_glide
    g = steady_glide(slocum, slocum.C_L_alpha * alpha)
    p = Plant(slocum, CurrentField(), munk_moment=munk)
    s = p.s
    s.theta, s.u, s.w = g.gamma + alpha, g.V * math.cos(alpha), g.V * math.sin(alpha)
    s.pump_volume = -slocum.m_net / slocum.rho
    mg = p.m_net(s.pump_volume) * slocum.g
    s.r1x = brentq(lambda r: p._rhs(0, 10, s.theta, s.u, s.w, 0, r, mg)[5], -0.08, 0.08)
    return p


def test_steady_glide_matches_table_3_2(slocum):
    from glider_tools.polar import polar_optimum
    p = trimmed(slocum, polar_optimum(slocum).alpha)
    for _ in range(20 * 600):  # 10 minutes at 20 Hz
        p.step(0.05)
    V, gamma = p.inertial_velocity()
    # Table 3.2: V* = 0.356 m/s, gamma* = -0.4060 rad, theta* = -0.3245 rad, alpha* = 0.0814 rad.
    # The plant's equilibrium is a force balance, independent of m_u, m_w: agreement to the
    # printed digits (tolerance: half a unit of the last printed digit).
    assert V == pytest.approx(0.356, abs=5e-4)
    assert gamma == pytest.approx(-0.4060, abs=5e-5)
    assert p.s.theta == pytest.approx(-0.3245, abs=5e-5)
    assert p.s.alpha == pytest.approx(0.0814, abs=5e-5)
    assert p.s.r1x == pytest.approx(0.0266, abs=5e-5)  # same mass position as sec. 5.3 (no Munk term)


def test_munk_moment_makes_the_pitch_mode_unstable(slocum):
    # Why it is off by default (plant/dynamics.py): with it, a 0.01 rad pitch kick grows.
    import numpy as np
    out = {}
    for munk in (False, True):
        p = trimmed(slocum, 0.0814, munk)
        p.s.theta += 0.01
        th0 = p.s.theta
        dev = []
        for k in range(20 * 200):
            p.step(0.05)
            dev.append(abs(p.s.theta - th0 + 0.01))
        out[munk] = max(dev[-400:])
    assert out[True] > 10 * out[False]


def test_rk4_converges_fourth_order(slocum):
    def final(dt):
        p = trimmed(slocum, 0.07)
        p.s.r1x += 0.01  # a transient
        for _ in range(int(round(60 / dt))):
            p.step(dt)
        return p.s.theta
    e1, e2 = abs(final(0.1) - final(0.0125)), abs(final(0.05) - final(0.0125))
    assert e2 < e1 / 8  # ~16x for 4th order; 8x leaves room for the reference's own error


def test_actuators_respect_travel_and_rate(slocum):
    m = actuators.moving_mass(slocum, 0.0)
    m.set_command(1.0)
    for _ in range(10):
        m.step(0.1)
    assert m.position == pytest.approx(10 * 0.1 * slocum.mm_speed_max)
    for _ in range(1000):
        m.step(0.1)
    assert m.position == slocum.mm_r1x_max
    m.set_command(float("nan"))  # ignored
    assert m.command == slocum.mm_r1x_max
    m.jammed = True
    m.set_command(0.0)
    m.step(1.0)
    assert m.position == slocum.mm_r1x_max


def test_current_profiles(tmp_path):
    lin = CurrentField(-0.3, 0.15, 100.0, 0.05)
    assert lin.at(0.0) == (-0.3, 0.05) and lin.at(50.0) == pytest.approx((-0.075, 0.05))
    csv = tmp_path / "p.csv"
    csv.write_text("depth_m,u_c,w_c\n0,-0.2,0\n50,0.0,0.01\n100,0.1,0\n")
    prof = CurrentField.from_csv(csv)
    assert prof.at(25.0) == pytest.approx((-0.1, 0.005))
    assert prof.at(500.0) == (0.1, 0.0)
    csv.write_text("depth_m,u_c\n0,1\n")
    with pytest.raises(ScenarioError, match="depth_m, u_c, w_c"):
        CurrentField.from_csv(csv)
    with pytest.raises(ScenarioError, match="not found"):
        CurrentField.from_csv(tmp_path / "missing.csv")
