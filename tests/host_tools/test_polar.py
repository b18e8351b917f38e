"""Exact polar-tangent optimum: Table 3.2, the curve fits, other vehicles, bad input."""
import math

import numpy as np
import pytest

from glider_tools.polar import (InfeasibleGlide, PolarShape, fit_horizontal, fit_vertical,
                                ldmax_C_L, optimum_C_L_normalised, polar_optimum)
from glider_tools.vehicle import load_vehicle


def test_table_3_2_best_glide(slocum):
    o = polar_optimum(slocum, 0.0, 0.0)
    C_D = slocum.C_D(o.C_L)
    # (seed value, tolerance = half a unit of the printed last digit)
    assert o.V == pytest.approx(0.356, abs=5e-4)
    assert o.gamma == pytest.approx(-0.4060, abs=5e-5)
    assert math.degrees(o.gamma) == pytest.approx(-23.3, abs=0.05)
    assert o.alpha == pytest.approx(0.0814, abs=5e-5)
    assert math.degrees(o.alpha) == pytest.approx(4.7, abs=0.05)
    theta = o.gamma + o.alpha  # eq. (3.6)
    assert theta == pytest.approx(-0.3245, abs=5e-5)
    assert math.degrees(theta) == pytest.approx(-18.6, abs=0.05)
    assert o.C_L == pytest.approx(0.261, abs=5e-4)
    assert C_D == pytest.approx(0.112, abs=5e-4)
    assert o.C_L / C_D == pytest.approx(2.33, abs=5e-3)
    # In still water the tangent optimum is the (L/D)max point C_D0 = K C_L^2 (sec. 3.1),
    # and (3.4) holds with the minus sign of ERRATA.
    assert o.C_L == pytest.approx(ldmax_C_L(slocum), abs=1e-8)
    assert o.gamma == pytest.approx(-math.atan(2 * math.sqrt(slocum.K * slocum.C_D0)), abs=1e-9)
    assert (o.V, o.gamma) == (o.V_r, o.gamma_r)


def test_erratum_3_26_3_27_do_not_meet(slocum):
    # ERRATA: (3.26) and (3.27) give 0.270 and 0.259 at w_c = 0; the exact optimum is 0.2606.
    assert fit_vertical(-1e-12)["C_L"] == pytest.approx(0.270, abs=1e-6)
    assert fit_vertical(0.0)["C_L"] == pytest.approx(0.259, abs=1e-6)
    assert polar_optimum(slocum).C_L == pytest.approx(0.2606, abs=5e-5)


# The fits are second-order polynomials through the seed's own computed points, so they carry
# a fit residual. Tolerances below are 1.5x the worst residual found over each fit's domain
# (documented per quantity), i.e. they check that our optimum is the one the seed fitted.
@pytest.mark.parametrize("u_c", np.linspace(-0.25, 0.20, 10))
def test_horizontal_fits_3_10_to_3_12(slocum, u_c):
    o, f = polar_optimum(slocum, u_c, 0.0), fit_horizontal(u_c)
    assert o.C_L == pytest.approx(f["C_L"], abs=0.005)    # worst residual 3.4e-3 on [-0.25, 0.2]
    assert o.V == pytest.approx(f["V"], abs=0.015)        # inertial speed; worst 1.0e-2
    assert o.gamma == pytest.approx(f["gamma"], abs=0.02)  # inertial angle; worst 1.5e-2


@pytest.mark.parametrize("w_c", [-0.10, -0.075, -0.05, -0.025, 0.025, 0.05, 0.1, 0.15, 0.2])
def test_vertical_fits_3_26_to_3_29(slocum, w_c):
    o, f = polar_optimum(slocum, 0.0, w_c), fit_vertical(w_c)
    assert o.C_L == pytest.approx(f["C_L"], abs=0.025)     # worst 2.2e-2 at the -0.10 updraft end
    assert o.V == pytest.approx(f["V"], abs=0.02)          # worst 1.8e-2
    assert o.gamma == pytest.approx(f["gamma"], abs=0.02)  # worst 1.4e-2


def test_fits_are_inertial_not_relative(slocum):
    # ERRATA: the fits give the INERTIAL V and gamma. In a -0.2 m/s head current the relative
    # speed is much larger than the fit; the inertial one agrees.
    o, f = polar_optimum(slocum, -0.2, 0.0), fit_horizontal(-0.2)
    assert abs(o.V - f["V"]) < 0.015 < abs(o.V_r - f["V"])


def test_optimum_beats_every_other_C_L(slocum):
    shape = PolarShape.of(slocum)
    cl = np.linspace(slocum.C_L_min, slocum.C_L_max, 4001)
    for u_c, w_c in [(-0.4, 0.0), (-0.2, 0.1), (0.2, -0.08), (0.1, 0.2), (0.0, -0.1)]:
        o = polar_optimum(slocum, u_c, w_c)
        h, s = shape.speeds(cl)
        c = slocum.speed_scale
        rpd = (c * h + u_c) / (c * s + w_c)
        assert o.range_per_depth >= rpd.max() - 1e-12
        # the inertial velocity is the relative one plus the current (ERRATA sign of w_c)
        assert o.V * math.cos(o.gamma) == pytest.approx(o.V_r * math.cos(o.gamma_r) + u_c, abs=1e-12)
        assert -o.V * math.sin(o.gamma) == pytest.approx(-o.V_r * math.sin(o.gamma_r) + w_c, abs=1e-12)


def test_depends_on_currents_only_through_normalised_values(slocum):
    heavy = slocum.with_net_mass(0.4)
    k = heavy.speed_scale / slocum.speed_scale
    for u_c, w_c in [(-0.2, 0.0), (0.1, 0.05), (-0.3, -0.05)]:
        a = polar_optimum(slocum, u_c, w_c)
        b = polar_optimum(heavy, k * u_c, k * w_c)
        assert b.C_L == pytest.approx(a.C_L, abs=1e-9)
        assert b.range_per_depth == pytest.approx(a.range_per_depth, rel=1e-9)
        assert b.V == pytest.approx(k * a.V, rel=1e-9)


def test_other_vehicle_gets_its_own_optimum(tmp_path, vehicle_text):
    # A different lift slope, drag polar and net mass: the still-water optimum must be that
    # vehicle's (L/D)max, computed from its file and nothing else.
    text = (vehicle_text.replace("C_L_alpha = 3.2 ", "C_L_alpha = 4.5 ")
            .replace("C_D0 = 0.056 ", "C_D0 = 0.030 ").replace("K = 0.8248 ", "K = 0.5000 ")
            .replace("m_net = 0.25 ", "m_net = 0.40 "))
    p = tmp_path / "other.toml"
    p.write_text(text)
    v = load_vehicle(p)
    o = polar_optimum(v)
    C_L = math.sqrt(0.030 / 0.5)
    assert o.C_L == pytest.approx(C_L, abs=1e-8)
    assert o.alpha == pytest.approx(C_L / 4.5, abs=1e-8)
    assert o.gamma == pytest.approx(-math.atan(2 * math.sqrt(0.5 * 0.030)), abs=1e-9)
    W_m, R_m = 0.40 * v.g / v.m_eff, v.rho * v.S / (2 * v.m_eff)
    assert o.V == pytest.approx(math.sqrt(W_m / (R_m * math.hypot(C_L, 2 * 0.030))), rel=1e-9)
    assert polar_optimum(v, -0.2).C_L != pytest.approx(polar_optimum(load_vehicle(), -0.2).C_L, abs=1e-3)


def test_bad_currents_give_clear_errors_never_nan(slocum):
    with pytest.raises(ValueError, match="finite"):
        polar_optimum(slocum, float("nan"), 0.0)
    with pytest.raises(ValueError, match="finite"):
        polar_optimum(slocum, 0.0, float("inf"))
    # An updraft stronger than the minimum sink: range per depth unbounded, clear error in m/s.
    with pytest.raises(InfeasibleGlide, match=r"updraft w_c = -0.2 m/s"):
        polar_optimum(slocum, 0.0, -0.2)
    # A head current beyond the glider's speed: still a defined optimum (least ground lost),
    # interior (C_L about 0.031), not the steepest dive.
    o = polar_optimum(slocum, -1.0, 0.0)
    assert math.isfinite(o.range_per_depth) and o.range_per_depth < 0


def test_minimum_sink_is_at_C_L_max(slocum):
    # ERRATA: with the exact polar the sink rate keeps falling up to C_L = 0.55.
    shape = PolarShape.of(slocum)
    cl = np.linspace(0.01, 0.55, 1000)
    assert np.all(np.diff(shape.speeds(cl)[1]) < 0)


def test_erratum_tail_current_0_23_not_at_limit(slocum):
    # ERRATA: at +0.23 m/s the optimum is C_L of about 0.34, not the 0.55 limit.
    assert polar_optimum(slocum, 0.23).C_L == pytest.approx(0.34, abs=0.005)


@pytest.mark.parametrize("cross, along", [(0.10, 0.0), (0.15, 0.0), (0.20, 0.0), (0.15, -0.10), (0.10, 0.10)])
def test_a_cross_current_is_an_equivalent_along_track_current(slocum, cross, along):
    """Seed 3.4: crabbing into a cross current c spends V_h of the speed through the water on
    sqrt(V_h^2 - c^2) along the course, so the range per depth along the track is
    (sqrt(V_h^2 - c^2) + a) / V_z. Its optimum on the polar is the table's polar tangent for the
    along-track current u = (s + a) s / V_h - V_h (s = sqrt(V_h^2 - c^2), at the optimum's V_h):
    the firmware's navigator (Navigator::guide, tangent_current) flies it from the 1-D table.
    Checked against a direct search over the polar (2e5 points: C_L to 1e-5)."""
    shape, c = PolarShape.of(slocum), slocum.speed_scale
    cl = np.linspace(shape.C_L_min, shape.C_L_max, 200001)
    h, s = shape.speeds(cl)
    Vh, Vz = c * h, c * s
    along_range = np.where(Vh > cross, (np.sqrt(np.maximum(Vh ** 2 - cross ** 2, 0.0)) + along) / Vz, -np.inf)
    i = int(np.argmax(along_range))
    sq = math.sqrt(Vh[i] ** 2 - cross ** 2)
    u_eq = (sq + along) * sq / Vh[i] - Vh[i]
    assert optimum_C_L_normalised(shape, u_eq / c, 0.0) == pytest.approx(cl[i], abs=2e-5)
    assert u_eq < along  # the cross component costs like a head current: the optimum flies faster
