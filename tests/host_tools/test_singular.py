"""Chapter 5: the singular arc, its equilibrium, the moving-mass limits, the linearisation,
the extension to currents and the generated C++ law."""
import math
import shutil
import subprocess

import numpy as np
import pytest

from glider_tools import moving_mass, singular
from glider_tools.codegen import GENERATED_DIR
from glider_tools.polar import polar_optimum, steady_glide


@pytest.fixture(scope="module")
def rep(slocum):
    return singular.report(slocum)


def test_order_and_legendre_clebsch(rep):
    assert rep["order"] == 2                      # U_q first appears in S'''' (sec. 5.2)
    assert rep["legendre_clebsch"] > 0            # (-1)^2 dS''''/dU_q = -2 K C_La^2 R_m V^2 lambda_V > 0


def test_equilibrium_adjoints_and_control(rep, slocum):
    # Seed section 5.3 values (tolerance: half a unit of the last printed digit).
    assert rep["lambda_x"] == -1.0
    assert rep["lambda_z"] == pytest.approx(2.33, abs=5e-3)
    assert rep["lambda_V"] == pytest.approx(-17.82, abs=5e-3)
    assert rep["lambda_gamma"] == pytest.approx(-2.73, abs=5e-3)
    # U_q* = 5.87e-4 rad/s^2 (5.37); section 5.3 also prints 5.8728e-4: ours 5.8716e-4, the
    # 0.02 % is our R_I (0.39005 from the printed inputs vs the printed 0.39013).
    assert rep["Uq_star"] == pytest.approx(5.87e-4, abs=5e-7)
    assert rep["Uq_star"] == pytest.approx(5.8728e-4, rel=5e-4)
    eq = singular.equilibrium(slocum)
    assert eq.U_q == pytest.approx(eq.U_q_trim, abs=1e-10)   # U_q,sing(eq) = -C_M R_I V^2
    # lambda_z* = (C_L/C_D)* (5.39); lambda_gamma* = 2 K C_La alpha V lambda_V* (5.38 with ERRATA's alpha)
    o = polar_optimum(slocum)
    assert rep["lambda_z"] == pytest.approx(o.C_L / slocum.C_D(o.C_L), rel=1e-9)
    assert rep["lambda_gamma"] == pytest.approx(2 * slocum.K * slocum.C_L_alpha * o.alpha * o.V * rep["lambda_V"], rel=1e-9)
    # ERRATA's lambda_V* = V / [W_m sin(gamma)(cos(gamma) - 2 K C_La alpha sin(gamma))] = -17.82
    lv = o.V / (slocum.W_m * math.sin(o.gamma) * (math.cos(o.gamma) - 2 * slocum.K * slocum.C_L_alpha * o.alpha * math.sin(o.gamma)))
    assert rep["lambda_V"] == pytest.approx(lv, rel=1e-9)


def test_moving_mass_limits_5_41(rep, slocum):
    lo, hi = rep["Uq_limits"]
    assert math.degrees(rep["theta"]) == pytest.approx(-18.6, abs=0.05)
    assert lo == pytest.approx(-0.1039, abs=5e-5)          # (5.41)
    assert hi == pytest.approx(0.2092, abs=5e-5)
    assert rep["mass_position_m"] == pytest.approx(0.0266, abs=5e-5)  # 2.66 cm forward
    assert rep["max_pitch_accel"] == pytest.approx(0.2336, abs=5e-5)
    # the map and its inverse agree
    for th in (-0.6, -0.3245, 0.0, 0.4):
        for r in (-0.08, -0.01, 0.03, 0.08):
            assert moving_mass.mass_from_uq(slocum, moving_mass.uq_from_mass(slocum, r, th), th) == pytest.approx(r, abs=1e-12)


def test_singular_control_inside_limits_until_45_deg(rep, slocum):
    # Seed: the singular control stays inside the limits until |theta| exceeds about 44.9 deg.
    # The full-forward limit rises through the trim control where r1x cos + r1z sin = -U I/(m g):
    # with r1x = r1z = 8 cm that is just past -45 deg. Tolerance 0.5 deg.
    from scipy.optimize import brentq
    th = brentq(lambda t: moving_mass.uq_limits(slocum, t)[0] - rep["Uq_star"], math.radians(-60), math.radians(-30))
    assert abs(math.degrees(th)) == pytest.approx(44.9, abs=0.5)


def test_surface_eigenvalues(rep):
    eig = np.array([complex(*e) for e in rep["eigenvalues_surface"]])
    # ERRATA: a correct linearisation gives +-0.152 +- 0.105i on the singular surface.
    assert sorted(np.round(np.abs(eig.real), 3)) == [0.152] * 4
    assert sorted(np.round(np.abs(eig.imag), 3)) == [0.105] * 4


def test_printed_eigenvalues_come_from_spurious_entries(slocum):
    lin = singular.linearise(slocum)
    # Correct 10x10: the surface pairs, the rest about zero (|lambda| < 1e-3).
    mags = np.sort(np.abs(lin.eig))
    assert np.all(mags[:6] < 1e-3)
    assert np.allclose(np.sort(np.abs(lin.eig.real))[-4:], 0.1517, atol=1e-3)
    # With the seed's extra -dU_q/dZ entries in the lambda_q column the printed pairs
    # 0.865 +- 1.778i and -0.865 +- 0.937i appear (tolerance: the seed's R_m is ~0.5 % off).
    e = lin.eig_printed
    for re_, im_ in [(0.865, 1.778), (-0.865, 0.937), (0.152, 0.105), (-0.152, 0.105)]:
        assert np.min(np.abs(e - complex(re_, im_))) < 0.005 * abs(complex(re_, im_)) + 2e-3
    # Structure of (5.43): the state block matches the printed entries within ~0.6 %.
    assert lin.A[0, 0] == pytest.approx(-0.1036, rel=0.006)
    assert lin.A[1, 0] == pytest.approx(0.6772, rel=0.006)
    assert lin.A[6, 0] == pytest.approx(-10.324, rel=0.006)
    assert lin.A[7, 1] == pytest.approx(-49.323, rel=0.006)


def test_pure_singular_feedback_leaves_the_glide(slocum):
    # ERRATA: the pure law leaves the best glide within seconds of a 1e-4 rad pitch perturbation.
    from scipy.integrate import solve_ivp
    eq = singular.equilibrium(slocum)
    x0 = eq.state + np.array([0, 0, 1e-4, 0])
    sol = solve_ivp(lambda t, s: singular.closed_loop_rhs(slocum, s), (0, 120), x0, rtol=1e-9, atol=1e-12)
    dev = np.max(np.abs(sol.y - eq.state[:, None]), axis=0)
    assert dev[-1] > 100 * 1e-4  # grows by two orders of magnitude in two minutes


@pytest.mark.parametrize("u_c, w_c", [(-0.2, 0.0), (0.1, 0.0), (0.0, 0.1), (-0.1, -0.05)])
def test_current_extension_equilibrium_is_polar_optimum(slocum, u_c, w_c):
    # Along the steady-glide family (any alpha, trimmed), the feedback equals the trim only at
    # the polar-tangent optimum of the current.
    def residual(C_L):
        g = steady_glide(slocum, C_L, u_c, w_c)
        state = [g.V_r, g.gamma_r, g.gamma_r + g.alpha, 0.0]
        U, _ = singular.singular_feedback(slocum, state, u_c, w_c)
        return U + slocum.C_m_alpha * g.alpha * slocum.R_I * g.V_r**2
    from scipy.optimize import brentq
    C_L_star = polar_optimum(slocum, u_c, w_c).C_L
    root = brentq(residual, C_L_star - 0.05, C_L_star + 0.05, xtol=1e-14)
    assert root == pytest.approx(C_L_star, abs=1e-6)
    eq = singular.equilibrium(slocum, u_c, w_c)
    assert eq.U_q == pytest.approx(eq.U_q_trim, rel=1e-6)


def test_the_current_enters_the_law_only_through_H():
    """In a uniform current the flow-relative dynamics and the adjoints are those of still water;
    only H = 0 gains lambda_x u_c + lambda_z w_c (module docstring). Checked on the symbolic rows."""
    import sympy as sp
    d = singular.derive()
    rows = singular.surface_rows(d)
    u_c, w_c = d.currents
    for row in rows[1:]:  # S2, S3, S4 (a and b)
        assert all(sp.diff(c, u_c) == 0 and sp.diff(c, w_c) == 0 for c in row)
    H = rows[0]
    still = [sp.expand(c.subs({u_c: 0, w_c: 0})) for c in H]
    assert [sp.expand(c - s) for c, s in zip(H, still)] == [u_c, w_c, 0, 0]  # coefficients of lambda_x, lambda_z


CPP_DRIVER = r"""
#include <cstdio>
#include "singular_law.hpp"
int main() {
    float V, g, th, q, W, uc, wc;
    while (std::scanf("%f %f %f %f %f %f %f", &V, &g, &th, &q, &W, &uc, &wc) == 7) {
        auto r = gg::generated::singular_law::evaluate(V, g, th, q, W, uc, wc);
        std::printf("%.9g %.9g %d\n", static_cast<double>(r.U_q), static_cast<double>(r.lambda_V), r.valid ? 1 : 0);
    }
}
"""


def test_generated_cpp_matches_sympy_law(slocum, tmp_path):
    assert shutil.which("g++"), "g++ is missing: `make setup` installs it"
    src = tmp_path / "drv.cpp"
    src.write_text(CPP_DRIVER)
    exe = tmp_path / "drv"
    subprocess.run(["g++", "-std=c++17", "-O2", "-Wall", "-Wextra", "-Wconversion", "-Werror",
                    "-Wno-unused-variable", "-fno-exceptions", "-fno-rtti",
                    f"-I{GENERATED_DIR}", str(src), "-o", str(exe)], check=True)
    rng = np.random.default_rng(42)
    eq = singular.equilibrium(slocum).state
    rows, ref = [], []
    for _ in range(300):  # random states around the glide family, random currents and pump state
        s = [eq[0] * rng.uniform(0.7, 1.4), eq[1] + rng.uniform(-0.15, 0.15),
             eq[2] + rng.uniform(-0.15, 0.15), rng.uniform(-0.01, 0.01)]
        W = slocum.W_m * rng.uniform(0.6, 1.3)
        uc, wc = rng.uniform(-0.3, 0.2), rng.uniform(-0.05, 0.1)
        s32 = [float(np.float32(x)) for x in (*s, W, uc, wc)]
        rows.append(" ".join(f"{x:.9g}" for x in s32))
        ref.append(singular.singular_feedback(slocum, s32[:4], s32[5], s32[6], W_m=s32[4]))
    out = subprocess.run([str(exe)], input="\n".join(rows), capture_output=True, text=True, check=True).stdout.split("\n")
    errs = []
    for line, (U, lam) in zip(out, ref):
        Uc, lVc, ok = line.split()
        assert ok == "1"
        errs.append(abs(float(Uc) - U) / max(abs(U), 1e-5))
        assert float(lVc) == pytest.approx(lam[2], rel=1e-3)
    # single precision through a 3x3 solve and a ratio: 1e-3 relative (or 1e-8 absolute)
    assert max(errs) < 1e-3, max(errs)
    assert np.median(errs) < 1e-4


def test_generated_law_carries_no_float_noise_terms():
    """sympy's float arithmetic leaves terms like 2.27e-13 * gamma * V^2 alpha^2 where exact terms
    cancel; the generator drops every term below single precision's resolution of its sum (codegen
    CHOP_RELATIVE), and the accuracy test above holds without them."""
    import re
    text = (GENERATED_DIR / "singular_law.hpp").read_text()
    tiny = [float(x) for x in re.findall(r"(\d+\.?\d*e-\d+)F", text) if float(x) < 1e-9]
    assert tiny == []
