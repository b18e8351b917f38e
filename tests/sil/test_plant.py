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
    s.r1x = brentq(lambda r: p._rhs(0, 10, s.theta, s.u, s.w, 0, r, mg)[0][5], -0.08, 0.08)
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


def _alpha_after_a_nudge(slocum, alpha, nudge, seconds=300.0):
    """alpha after `seconds` at the trimmed mass position of the steady glide at `alpha`, started
    `nudge` rad off it (same speed and pitch)."""
    p = trimmed(slocum, alpha)
    s = p.s
    V = s.V_r
    s.u, s.w = V * math.cos(alpha + nudge), V * math.sin(alpha + nudge)
    for _ in range(int(seconds / 0.1)):
        p.step(0.1)
    return p.s.alpha


def test_the_high_alpha_glide_is_a_saddle_and_the_low_one_is_stable(slocum):
    """Why pitch (or mass position) alone cannot hold a glide beyond the top of theta(alpha)
    (alpha_peak, 0.11 rad): the steady family folds there, and at a held mass position the glide
    beyond the fold diverges while the one before it returns (issue 10, measured on the plant: a
    nudge of 0.005 rad at alpha 0.14 grew to 0.02 rad in 200 s, then stalled or fell back to the
    low branch). Tolerances: the low glide returns to within a fifth of the nudge; the high one is
    at least four nudges away from where it started after 300 s, in the nudge's direction."""
    low, high, nudge = 0.0814, 0.14, 0.005
    for sign in (1.0, -1.0):
        assert abs(_alpha_after_a_nudge(slocum, low, sign * nudge) - low) < 0.2 * nudge
        assert sign * (_alpha_after_a_nudge(slocum, high, sign * nudge) - high) > 4 * nudge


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


# --- issue 12: the plant in three dimensions ---------------------------------------------------

def _gliding(slocum, current=None, heading=math.pi / 2):
    p = trimmed(slocum, 0.05)
    if current is not None:
        p.current, p._horizontal = current, current.horizontal
    p.s.psi = heading
    return p


def test_the_vertical_plane_flies_east_bit_for_bit_as_x(slocum):
    """Heading east, no north current, no rudder: east is x exactly and north stays 0 (the vertical
    plane's results are unchanged by the third dimension)."""
    p = _gliding(slocum, CurrentField(u_surface=-0.2, u_bottom=-0.1, z_bottom=100.0, w_c=0.02))
    for _ in range(4000):
        p.step(0.05)
    assert p.s.east == p.s.x and p.s.north == 0.0 and p.s.psi == math.pi / 2


def test_a_rudder_step_turns_at_the_first_order_rate(slocum):
    """turn_time r' + r = V_r rudder / turn_length: 63 % of the steady rate after one time constant,
    within 1 % after five; the vertical plane is the same as without the turn."""
    p, still = _gliding(slocum), _gliding(slocum)
    T, L = slocum.rudder_turn_time, slocum.rudder_turn_length
    p.s.rudder = 0.2
    dt, r_T = 0.01, None
    for i in range(int(5 * T / dt)):
        p.step(dt)
        still.step(dt)
        if r_T is None and p.s.t >= T - 1e-9:
            r_T = p.s.r
    steady = p.s.V_r * 0.2 / L
    assert r_T == pytest.approx((1 - math.exp(-1)) * steady, rel=0.01)
    assert p.s.r == pytest.approx(steady, rel=0.01)
    assert (p.s.z, p.s.theta, p.s.u, p.s.w) == pytest.approx((still.s.z, still.s.theta, still.s.u, still.s.w), abs=1e-12)
    assert p.s.psi < math.pi / 2 + 5 * T * steady and p.s.psi > math.pi / 2  # turned right (clockwise)


def test_a_full_turn_closes_a_circle_of_radius_v_over_r(slocum):
    """At a steady turn rate r the track is a circle of radius V_h / r: after 2 pi / r the vehicle
    is back within a few percent of the radius, heading as it started."""
    p = _gliding(slocum)
    p.s.rudder = slocum.rudder_angle_max
    for _ in range(int(6 * slocum.rudder_turn_time / 0.05)):
        p.step(0.05)  # the turn rate settles
    e0, n0, psi0 = p.s.east, p.s.north, p.s.psi
    r = p.s.r
    v_h = p.s.u * math.cos(p.s.theta) + p.s.w * math.sin(p.s.theta)
    t_turn = 2 * math.pi / r
    for _ in range(int(round(t_turn / 0.05))):
        p.step(0.05)
    radius = v_h / r
    assert math.hypot(p.s.east - e0, p.s.north - n0) < 0.05 * radius
    assert math.remainder(p.s.psi - psi0, 2 * math.pi) == pytest.approx(0.0, abs=0.05)


def test_a_cross_current_carries_the_track_and_varies_with_depth_and_position(slocum):
    """Heading north in an east current of 0.15 m/s: the track drifts east at the current's speed;
    a north current with shear is the depth-interpolated one; a gradient adds its share by position."""
    c = CurrentField(u_surface=0.15, u_bottom=0.15, z_bottom=100.0)
    c.v_surface = 0.0  # u only: the legacy field, heading north (general path)
    p = _gliding(slocum, c, heading=0.0)
    e0 = p.s.east
    for _ in range(2000):
        p.step(0.05)
    assert p.s.east - e0 == pytest.approx(0.15 * 100.0, rel=1e-6)
    sheared = CurrentField(v_surface=0.1, v_bottom=-0.1, z_bottom=100.0, gradient=(1e-4, 0.0, 0.0, -2e-4))
    assert sheared.horizontal
    u, v, w = sheared.at3(50.0, 1000.0, 500.0)
    assert u == pytest.approx(0.0 + 1e-4 * 1000.0) and v == pytest.approx(0.0 - 2e-4 * 500.0) and w == 0.0


def test_the_compass_draws_after_the_other_sensors(slocum):
    """A compass fitted adds its heading (and a north fix) without changing any other reading of
    the same seed: scenarios without one draw what they drew before it existed."""
    from glider_sil.sensors import SensorConfig, Sensors
    p = _gliding(slocum, heading=1.0)
    p.s.z = 0.0
    plain, fitted = Sensors(SensorConfig(), 5), Sensors(SensorConfig(compass=True), 5)
    for _ in range(30):
        a, b = plain.read(p.s), fitted.read(p.s)
        assert (a.depth, a.pitch, a.gps_x, a.mass_position) == (b.depth, b.pitch, b.gps_x, b.mass_position)
        assert a.heading is None and b.heading == pytest.approx(1.0, abs=0.1)
        assert (b.gps_north is None) == (b.gps_x is None)
        p.s.t += 0.1
        # the next reading starts from the same generator state only if the compass draws last
        plain.rng.setstate(fitted.rng.getstate())
