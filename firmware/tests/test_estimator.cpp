// The current estimator converging on synthetic data, and the flight model.
#include <gtest/gtest.h>

#include <cmath>

#include "flight_estimator.hpp"
#include "flight_model.hpp"
#include "polar_table.hpp"
#include "params.hpp"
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

TEST(FlightEstimator, VerticalCurrentFromDepthRateResidual) {
    gg::FlightEstimator est;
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

TEST(FlightEstimator, HorizontalCurrentFromSurfacingFix) {
    gg::FlightEstimator est;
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

TEST(FlightEstimator, RejectsNonFiniteAndAbsurdMeasurements) {
    gg::FlightEstimator est;
    est.update_w(NAN, 0.01f);
    est.update_w(50.0f, 0.01f);
    est.update_u(INFINITY, 0.01f);
    EXPECT_TRUE(est.finite());
    EXPECT_EQ(est.w_c(), 0.0f);
}

namespace {
// Depth rate of the steady glide at pitch theta on polar p: z' = -V_r sin(gamma_r) (+ w_c).
float steady_zdot(float theta, float W, const gg::Polar& p) {
    const gg::SteadyState s = gg::steady_from_pitch(theta, W, false, p);
    return s.ok ? -s.V_r * std::sin(s.gamma_r) : NAN;
}
// Net weight (m/s^2) of b m^3 more displacement than the file's at weight W.
float lighter(float W, float b) { return W - vp::rho * b * vp::g / vp::m_eff; }
// One depth-rate update as the guidance loop makes it: the residual against the compiled model
// and its C_D0 and ballast sensitivities by finite differences.
bool feed(gg::FlightEstimator& est, float theta, float W, float zdot_measured) {
    const gg::Polar& p = gg::Polar::compiled();
    gg::Polar q = p;
    const float dC = 0.05f * vp::C_D0, db = gg::params::ballast_sensitivity_step;
    q.C_D0 += dC;
    const float model = steady_zdot(theta, W, p);
    const float h = (steady_zdot(theta, W, q) - model) / dC;
    const float h_b = (steady_zdot(theta, lighter(W, db), p) - model) / db;
    return est.update_depth_rate(zdot_measured - model, h, 0.0f, h_b, 0.0f, 0.01f);
}
}  // namespace

// A vehicle with 25 % more parasite drag in a 1 cm/s downdraft, no hints: one dive alone cannot
// separate the two (both slow or speed the sink), the dive/climb pair does (they act on the dive
// and the climb with the same and with opposite signs). Truth: C_D0 0.070, w_c 0.010.
TEST(FlightEstimator, DiveClimbPairSeparatesDragFromVerticalCurrent) {
    gg::FlightEstimator est;
    const gg::Polar truth = gg::Polar::make(1.25f * vp::C_D0, vp::K);
    const float w_true = 0.01f, theta = -0.37f;  // a pitch both polars glide at, low branch
    const float zd = steady_zdot(theta, vp::W_m_nominal, truth) + w_true;
    const float zc = steady_zdot(-theta, -vp::W_m_nominal, truth) + w_true;
    ASSERT_TRUE(std::isfinite(zd) && std::isfinite(zc));
    for (int k = 0; k < 400; ++k) { est.predict(1.0f); feed(est, theta, vp::W_m_nominal, zd); }
    const float after_dive = est.drag_offset();
    for (int k = 0; k < 200; ++k) { est.predict(1.0f); feed(est, -theta, -vp::W_m_nominal, zc); }
    // Within 10 % of the true offset (0.014) and of 2 mm/s of the current; the dive alone got
    // less than the pair (the priors split its residual).
    EXPECT_NEAR(est.drag_offset(), 0.25f * vp::C_D0, 0.1f * 0.25f * vp::C_D0);
    EXPECT_NEAR(est.w_c(), w_true, 0.002f);
    EXPECT_LT(std::fabs(after_dive - 0.25f * vp::C_D0), std::fabs(0.25f * vp::C_D0));
    EXPECT_LT(est.sigma_drag(), 0.5f * gg::spec::prior_drag_sigma * vp::C_D0);
}

// Bad updates are refused and counted: an innovation beyond the gate (a 0.5 m/s residual), a
// residual whose fit would make C_D0 unphysical, non-finite numbers. Nothing moves.
TEST(FlightEstimator, GateAndBoundsRejectUpdates) {
    gg::FlightEstimator est;
    for (int k = 0; k < 10; ++k) est.update_w(0.0f, 0.005f);  // the current known to ~2 mm/s
    const float w0 = est.w_c();
    EXPECT_FALSE(est.update_depth_rate(0.5f, -1.0f, 0.0f, 0.0f, 0.0f, 0.01f));                 // ~30 sigma
    EXPECT_FALSE(est.update_depth_rate(NAN, -1.0f, 0.0f, 0.0f, 0.0f, 0.01f));
    EXPECT_FALSE(est.update_depth_rate(0.01f, INFINITY, 0.0f, 0.0f, 0.0f, 0.01f));
    EXPECT_EQ(est.rejected_in_a_row(), 3);
    EXPECT_EQ(est.drag_offset(), 0.0f);
    EXPECT_EQ(est.w_c(), w0);
    // With the current known, a 3 cm/s residual at this sensitivity needs C_D0 at 0 (the bound is
    // half the file's): inside the gate (4.2 sigma), outside physics.
    gg::FlightEstimator tight;
    for (int k = 0; k < 50; ++k) tight.update_w(0.0f, 0.002f);
    EXPECT_FALSE(tight.update_depth_rate(0.03f, -0.5f, 0.0f, 0.0f, 0.0f, 0.001f));
    EXPECT_EQ(tight.drag_offset(), 0.0f);
    EXPECT_TRUE(est.update_depth_rate(0.002f, -1.0f, 0.0f, 0.0f, 0.0f, 0.01f));
    EXPECT_EQ(est.rejected_in_a_row(), 0);
}

// The held glide's pitch residual updates the drag alone (H = [0, 0, h, 0]: the current and the
// ballast are not read from it), toward the drag that explains it, through the same gate and bounds.
TEST(FlightEstimator, AHeldPitchResidualMovesTheDragAloneWithinTheGateAndBounds) {
    gg::FlightEstimator est;
    const float h = -2.6f;                  // rad per unit C_D0, the top of theta(alpha)
    const float r = h * 0.1f * vp::C_D0;    // a pitch 10 % of C_D0 draggier than the model flown
    EXPECT_FALSE(est.update_held_pitch(NAN, h, 0.0f, 0.005f));
    EXPECT_FALSE(est.update_held_pitch(r, INFINITY, 0.0f, 0.005f));
    EXPECT_FALSE(est.update_held_pitch(r, h, 0.0f, 0.0f));
    EXPECT_FALSE(est.update_held_pitch(-1.0f, h, 0.0f, 0.005f));  // a radian: beyond the gate
    EXPECT_EQ(est.rejected_in_a_row(), 4);
    EXPECT_EQ(est.drag_offset(), 0.0f);
    for (int k = 0; k < 50; ++k) ASSERT_TRUE(est.update_held_pitch(r, h, 0.0f, 0.005f));
    EXPECT_EQ(est.rejected_in_a_row(), 0);
    EXPECT_NEAR(est.drag_offset(), 0.1f * vp::C_D0, 0.005f * vp::C_D0);
    EXPECT_EQ(est.w_c(), 0.0f);
    EXPECT_EQ(est.ballast(), 0.0f);
    // The model flown already has that drag: the same residual then says twice as much.
    gg::FlightEstimator flown;
    for (int k = 0; k < 50; ++k) flown.update_held_pitch(r, h, 0.1f * vp::C_D0, 0.005f);
    EXPECT_NEAR(flown.drag_offset(), 0.2f * vp::C_D0, 0.01f * vp::C_D0);
    // A residual that needs C_D0 beyond twice the file's is unphysical: inside the gate (4.4 sigma
    // at the prior's 25 %), rejected by the bound.
    gg::FlightEstimator bound;
    EXPECT_FALSE(bound.update_held_pitch(h * 1.1f * vp::C_D0, h, 0.0f, 0.001f));
    EXPECT_EQ(bound.drag_offset(), 0.0f);
}

// The onboard tangent equals the generated table for the file's polar (the table's own C_L
// interpolation error is < 0.01), and in still water it is (L/D)max for any polar.
TEST(PolarTangent, MatchesTableAndLdmax) {
    const gg::Polar& p = gg::Polar::compiled();
    for (float un : {-1.5f, -0.8f, 0.0f, 0.5f})
        for (float wn : {-0.3f, 0.0f, 0.2f}) {
            bool c1 = false, c2 = false;
            EXPECT_NEAR(gg::tangent_C_L(un, wn, p, c1), gg::table_C_L(un, wn, c2), 0.01f) << un << " " << wn;
            EXPECT_EQ(c1, c2);
        }
    const gg::Polar draggy = gg::Polar::make(1.25f * vp::C_D0, vp::K);
    bool c = false;
    EXPECT_NEAR(gg::tangent_C_L(0.0f, 0.0f, draggy, c), gg::ldmax_C_L(draggy), 2e-3f);
    EXPECT_GT(gg::ldmax_C_L(draggy), gg::ldmax_C_L(p));
}

// More drag steepens the shallowest steady pitch (the peak of theta(alpha)): the pitch the file
// says is reachable may not be (the issue-10 combination stalled there).
TEST(PolarLandmarks, DragMovesThePitchPeak) {
    const gg::Polar& p = gg::Polar::compiled();
    EXPECT_NEAR(p.alpha_peak, gg::alpha_peak(), 1e-7f);
    const gg::Polar draggy = gg::Polar::make(1.25f * vp::C_D0, vp::K);
    const auto theta = [](const gg::Polar& q, float a) {
        const float C_L = vp::C_L_alpha * a;
        return a - std::atan2(q.C_D(C_L), C_L);
    };
    EXPECT_LT(theta(draggy, draggy.alpha_peak), theta(p, p.alpha_peak) - 0.01f);
    EXPECT_LT(draggy.alpha_pitch_limit, draggy.alpha_peak);
    EXPECT_FALSE(gg::steady_from_pitch(theta(p, p.alpha_peak) - 1e-3f, vp::W_m_nominal, false, draggy).ok);
}
