// The alpha hold near the top of theta(alpha): its sink-rate model and the sign of its pitch offset.
#include <gtest/gtest.h>

#include <cmath>

#include "alpha_hold.hpp"
#include "params.hpp"
#include "polar_table.hpp"
#include "vehicle_params.hpp"

namespace vp = gg::generated::vehicle;

// The sink rate is the steady glide's V_r sin|gamma_r| (the same relations as the glide target).
TEST(AlphaHold, SteadySinkIsTheSteadyGlidesVerticalSpeedThroughTheWater) {
    for (float a = 0.02f; a < 0.17f; a += 0.01f) {
        const gg::GlideTarget g = gg::steady_glide(vp::C_L_alpha * a, vp::W_m_nominal, false);
        EXPECT_NEAR(gg::steady_sink(a, vp::W_m_nominal, gg::Polar::compiled()), g.V_r * std::sin(-g.gamma_r), 1e-6f);
    }
}

// Where pitch is flat (C_L 0.315..0.525 within 1 deg) the sink rate still falls by 12 mm/s, and its
// inverse recovers alpha to float resolution of the bisection (1e-5 rad) on both sides of the peak.
TEST(AlphaHold, TheSinkRateGivesAlphaBackOnBothSidesOfThePitchPeak) {
    const gg::Polar& p = gg::Polar::compiled();
    float last = 1e9f;
    for (float a = 0.05f; a <= gg::params::alpha_hold_read_max; a += 0.005f) {
        const float s = gg::steady_sink(a, vp::W_m_nominal, p);
        EXPECT_LT(s, last) << "the sink must fall monotonically with alpha, at " << a;
        last = s;
        EXPECT_NEAR(gg::alpha_from_sink(s, vp::W_m_nominal, p), a, 1e-5f);
    }
    EXPECT_GT(gg::steady_sink(0.098f, vp::W_m_nominal, p) - gg::steady_sink(0.164f, vp::W_m_nominal, p), 0.012f);
    // Out of the bracket: clamped, and a non-finite reading never becomes NaN.
    EXPECT_NEAR(gg::alpha_from_sink(0.0f, vp::W_m_nominal, p), gg::params::alpha_hold_read_max, 1e-5f);
    EXPECT_TRUE(std::isfinite(gg::alpha_from_sink(NAN, vp::W_m_nominal, p)));
}

// Alpha too high: the nose goes down in a dive (more negative pitch) and up in a climb (the climb
// is the dive mirrored); the integral stays within its authority however long the error lasts.
TEST(AlphaHold, TooMuchAlphaPitchesTowardSpeedAndTheIntegralIsBounded) {
    gg::AlphaHold dive, climb;
    const float dt = 0.1f;
    float d = 0.0f, c = 0.0f;
    dive.step(0.14f, 0.14f, false, dt);
    climb.step(0.14f, 0.14f, true, dt);
    for (int i = 0; i < 100000; ++i) {
        d = dive.step(0.15f, 0.14f, false, dt);
        c = climb.step(0.15f, 0.14f, true, dt);
    }
    EXPECT_LT(d, 0.0f);
    EXPECT_GT(c, 0.0f);
    EXPECT_NEAR(d, -c, 1e-7f);
    EXPECT_LE(std::fabs(dive.integral()), gg::params::alpha_hold_integral_max + 1e-7f);
    EXPECT_LE(std::fabs(d), gg::params::alpha_hold_kp * gg::params::alpha_hold_error_max +
                                gg::params::alpha_hold_integral_max + 1e-6f);
}

// The held pitch's drag sensitivity is the implicit derivative at a fixed sink rate: it equals the
// pitch of the glide that sinks at the same rate on a draggier polar, read back through
// alpha_from_sink, less the pitch on this one, per unit C_D0. Near the top of theta(alpha) it is the
// pitch's own -cos^2(gamma_r) / C_L, and it is negative everywhere: more drag, a steeper held pitch.
TEST(AlphaHold, TheHeldPitchsDragSensitivityIsThePitchAtTheSameSinkOnADraggierPolar) {
    const gg::Polar& p = gg::Polar::compiled();
    const float dC = 0.02f * vp::C_D0;
    const gg::Polar q = gg::Polar::make(p.C_D0 + dC, p.K);
    for (float a = 0.08f; a <= 0.16f; a += 0.01f) {
        const float s = gg::steady_sink(a, vp::W_m_nominal, p);
        const float a_q = gg::alpha_from_sink(s, vp::W_m_nominal, q);
        const float fd = (gg::steady_pitch(a_q, q) - gg::steady_pitch(a, p)) / dC;
        const gg::HeldPitch m = gg::held_pitch(a, vp::W_m_nominal, p);
        const float h = m.drag_sensitivity;
        EXPECT_EQ(m.theta, gg::steady_pitch(a, p));
        EXPECT_LT(h, 0.0f) << "alpha " << a;
        EXPECT_NEAR(h, fd, 0.03f * std::fabs(fd)) << "alpha " << a;  // both are first-order differences
    }
    const float a_top = p.alpha_peak, C_L = vp::C_L_alpha * a_top;
    const float gamma = gg::steady_pitch(a_top, p) - a_top;
    EXPECT_NEAR(gg::held_pitch(a_top, vp::W_m_nominal, p).drag_sensitivity, -std::cos(gamma) * std::cos(gamma) / C_L, 0.05f);
}

// The held reading's posterior sigma is the spread of the true alpha at the held sink rate across the
// polars the covariance allows: for one uncertain coefficient at a time it is half the difference of
// alpha_from_sink on the polars one sigma either side (to 10 %: the sigma is linearised), the
// variances of independent coefficients add, and it grows toward the minimum sink rate, where the
// sink rate stops saying alpha.
TEST(AlphaHold, TheHeldAlphasPosteriorSigmaIsItsSpreadOverThePolarsTheFitAllows) {
    const gg::Polar& p = gg::Polar::compiled();
    const float W = vp::W_m_nominal;
    const float sd[3] = {0.03f, 0.04f, 0.06f};  // C_D0, K, lift: a three-glide fit's (SIL, combo_updraft)
    float last = 0.0f;
    for (float a = 0.10f; a <= 0.16f; a += 0.02f) {
        const float s = gg::steady_sink(a, W, p);
        float sum = 0.0f;
        for (int j = 0; j < 3; ++j) {
            gg::Polar hi = p, lo = p;
            const float c = j == 0 ? vp::C_D0 : (j == 1 ? vp::K : 1.0f);
            float* hv = j == 0 ? &hi.C_D0 : (j == 1 ? &hi.K : &hi.lift_scale);
            float* lv = j == 0 ? &lo.C_D0 : (j == 1 ? &lo.K : &lo.lift_scale);
            *hv += sd[j] * c;
            *lv -= sd[j] * c;
            const float spread = 0.5f * std::fabs(gg::alpha_from_sink(s, W, hi) - gg::alpha_from_sink(s, W, lo));
            Eigen::Matrix3f cov = Eigen::Matrix3f::Zero();
            cov(j, j) = sd[j] * sd[j];
            const float sigma = gg::held_alpha_sigma(a, W, p, cov);
            EXPECT_NEAR(sigma, spread, 0.1f * spread) << "alpha " << a << ", coefficient " << j;
            sum += sigma * sigma;
        }
        const Eigen::Matrix3f all = Eigen::Vector3f(sd[0] * sd[0], sd[1] * sd[1], sd[2] * sd[2]).asDiagonal();
        const float sigma = gg::held_alpha_sigma(a, W, p, all);
        EXPECT_NEAR(sigma * sigma, sum, 1e-3f * sum);
        EXPECT_GT(sigma, last) << "alpha " << a;
        last = sigma;
    }
    EXPECT_EQ(gg::held_alpha_sigma(0.12f, W, p, Eigen::Matrix3f::Zero()), 0.0f);
}
