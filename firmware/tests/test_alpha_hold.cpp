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
