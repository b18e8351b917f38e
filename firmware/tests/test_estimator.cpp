// The current estimator converging on synthetic data, and the flight model.
#include <gtest/gtest.h>

#include <cmath>

#include "current_estimator.hpp"
#include "flight_model.hpp"
#include "polar_table.hpp"
#include "vehicle_params.hpp"

namespace vp = gg::generated::vehicle;

TEST(FlightModel, PitchOfTheBestGlideGivesTable32) {
    const gg::SteadyState s = gg::steady_from_pitch(-0.3245f, vp::W_m_nominal);
    ASSERT_TRUE(s.ok);
    EXPECT_NEAR(s.alpha, 0.0814f, 2e-4f);
    EXPECT_NEAR(s.gamma_r, -0.4060f, 2e-4f);
    EXPECT_NEAR(s.V_r, 0.356f, 5e-4f);
    const gg::SteadyState c = gg::steady_from_pitch(0.3245f, -vp::W_m_nominal);  // mirrored climb
    ASSERT_TRUE(c.ok);
    EXPECT_NEAR(c.alpha, -0.0814f, 2e-4f);
    EXPECT_NEAR(c.gamma_r, 0.4060f, 2e-4f);
    EXPECT_FALSE(gg::steady_from_pitch(0.3f, vp::W_m_nominal).ok);  // nose up while heavy: no steady dive
    EXPECT_FALSE(gg::steady_from_pitch(NAN, vp::W_m_nominal).ok);
}

TEST(CurrentEstimator, VerticalCurrentFromDepthRateResidual) {
    gg::CurrentEstimator est;
    const float w_true = 0.05f, dt = 0.1f;
    const gg::SteadyState s = gg::steady_from_pitch(-0.3245f, vp::W_m_nominal);
    const float zdot = -s.V_r * std::sin(s.gamma_r) + w_true;  // z' = -V_r sin(gamma_r) + w_c
    float z = 0.0f;
    unsigned seed = 12345u;
    const float sigma0 = est.sigma_w();
    for (int k = 0; k < 3000; ++k) {  // 300 s of 10 Hz depth with +-1 cm noise
        seed = seed * 1664525u + 1013904223u;
        const float noise = (static_cast<float>(seed >> 8) / 16777216.0f - 0.5f) * 0.02f;
        z += zdot * dt;
        est.predict(dt);
        est.filter_depth(z + noise, dt);
        if (k > 600 && k % 10 == 0) est.update_w(est.depth_rate() + s.V_r * std::sin(s.gamma_r), 0.01f);
    }
    EXPECT_NEAR(est.w_c(), w_true, 0.005f);
    EXPECT_LT(est.sigma_w(), 0.2f * sigma0);
    EXPECT_NEAR(est.u_c(), 0.0f, 1e-6f);  // no horizontal information yet
}

TEST(CurrentEstimator, HorizontalCurrentFromSurfacingFix) {
    gg::CurrentEstimator est;
    const float u_true = -0.2f, V_r = 0.4f, gamma_r = -0.45f, dt = 0.1f;
    est.start_dive(100.0f, 0.0f);
    float x = 100.0f;
    int steps = 0;
    for (; steps < 7000; ++steps) {  // 700 s dive
        est.predict(dt);
        est.dead_reckon(V_r, gamma_r, dt);
        x += (V_r * std::cos(gamma_r) + u_true) * dt;  // x' = V_r cos(gamma_r) + u_c
    }
    ASSERT_TRUE(est.surface_fix(x + 2.0f, static_cast<float>(steps) * dt, 3.0f));  // a 2 m GPS error
    EXPECT_NEAR(est.u_c(), u_true, 0.01f);
    EXPECT_LT(est.sigma_u(), 0.02f);
}

TEST(CurrentEstimator, RejectsNonFiniteAndAbsurdMeasurements) {
    gg::CurrentEstimator est;
    est.update_w(NAN, 0.01f);
    est.update_w(50.0f, 0.01f);
    est.update_u(INFINITY, 0.01f);
    EXPECT_TRUE(est.finite());
    EXPECT_EQ(est.w_c(), 0.0f);
}
