// Table lookup against the host tools' exact optimum at random off-grid currents.
#include <gtest/gtest.h>

#include <cmath>

#include "flight_model.hpp"
#include "params.hpp"
#include "polar_table.hpp"
#include "test_vectors.hpp"
#include "vehicle_params.hpp"

namespace tv = gg::generated::test_vectors;
namespace vp = gg::generated::vehicle;

// Normalised range per depth of a steady dive at C_L in currents (the host tools' formula).
static double range_per_depth(double C_L, double u_c, double w_c) {
    const double c = std::sqrt(double(vp::W_m_nominal) / double(vp::R_m));
    const double C_D = double(vp::C_D0) + double(vp::K) * C_L * C_L;
    const double n = std::pow(C_L * C_L + C_D * C_D, -0.75);
    return (C_L * n + u_c / c) / (C_D * n + w_c / c);
}

TEST(PolarTable, WithinRangeBudgetOfExactOptimumOffGrid) {
    double worst = 0.0;
    for (const auto& k : tv::polar) {
        const gg::GlideTarget g = gg::polar_target(k.u_c, k.w_c, vp::W_m_nominal, false, gg::Guidance::OPTIMAL);
        EXPECT_FALSE(g.clamped);
        // C_L: the table's interpolation error (second order in range, first order here).
        EXPECT_NEAR(g.C_L, k.C_L, 0.02f) << "u_c=" << k.u_c << " w_c=" << k.w_c;
        const double loss = (k.range_per_depth - range_per_depth(g.C_L, k.u_c, k.w_c)) / std::fabs(k.range_per_depth);
        worst = std::fmax(worst, loss);
    }
    EXPECT_LT(worst, 2e-3);  // 0.2 % of the exact range per depth (generator aims at 0.1 %)
}

TEST(PolarTable, StillWaterIsTable32) {
    const gg::GlideTarget g = gg::polar_target(0.0f, 0.0f, vp::W_m_nominal, false, gg::Guidance::OPTIMAL);
    EXPECT_NEAR(g.C_L, 0.2606f, 2e-3f);
    EXPECT_NEAR(g.V_r, 0.356f, 1e-3f);          // Table 3.2
    EXPECT_NEAR(g.gamma_r, -0.4060f, 1e-3f);
    EXPECT_NEAR(g.theta, -0.3245f, 1e-3f);
    const gg::GlideTarget up = gg::polar_target(0.0f, 0.0f, vp::W_m_nominal, true, gg::Guidance::OPTIMAL);
    EXPECT_FLOAT_EQ(up.C_L, -g.C_L);              // the climb mirrors the dive
    EXPECT_FLOAT_EQ(up.gamma_r, -g.gamma_r);
}

TEST(PolarTable, ClampsAndFlagsOutsideAndFallsBackOnNaN) {
    const gg::GlideTarget far = gg::polar_target(-3.0f, 0.0f, vp::W_m_nominal, false, gg::Guidance::OPTIMAL);
    EXPECT_TRUE(far.clamped);
    EXPECT_TRUE(std::isfinite(far.C_L));
    const gg::GlideTarget nan = gg::polar_target(NAN, 0.0f, vp::W_m_nominal, false, gg::Guidance::OPTIMAL);
    EXPECT_TRUE(nan.fallback);
    EXPECT_NEAR(nan.C_L, gg::ldmax_C_L(), 1e-6f);
    const gg::GlideTarget ld = gg::polar_target(-0.2f, 0.0f, vp::W_m_nominal, false, gg::Guidance::LDMAX);
    EXPECT_NEAR(ld.C_L, gg::ldmax_C_L(), 1e-6f);
    EXPECT_FALSE(ld.fallback);
}

// theta(alpha) on the steady dive family, the relation steady_from_pitch inverts (3.3, 3.6).
static double theta_of_alpha(double a) {
    const double C_L = double(vp::C_L_alpha) * a;
    return a - std::atan2(double(vp::C_D0) + double(vp::K) * C_L * C_L, C_L);
}

TEST(FlightModel, PitchLimitIsWherePitchStillMovesWithAlpha) {
    const double a = gg::alpha_pitch_limit();
    const double slope = (theta_of_alpha(a + 1e-5) - theta_of_alpha(a - 1e-5)) / 2e-5;
    EXPECT_NEAR(slope, double(gg::params::min_pitch_sensitivity), 0.01);
    EXPECT_LT(a, gg::alpha_peak());
    EXPECT_NEAR(vp::C_L_alpha * a, 0.315, 0.005);  // Slocum file (Python: 0.3150)
    // between the limit and the peak the pitch changes by less than 0.15 deg: not controllable
    EXPECT_LT(std::fabs(theta_of_alpha(gg::alpha_peak()) - theta_of_alpha(a)), 0.15 * M_PI / 180.0);
}
