// Chapter 5 numbers in the firmware: U_q,sing, the limits (5.41), the mass position.
#include <gtest/gtest.h>

#include <cmath>

#include "moving_mass.hpp"
#include "singular_arc.hpp"
#include "singular_law.hpp"
#include "test_vectors.hpp"
#include "types.hpp"
#include "vehicle_params.hpp"

namespace tv = gg::generated::test_vectors;
namespace vp = gg::generated::vehicle;

TEST(SingularArc, LawAtBestGlideIsSeedUqStar) {
    const auto r = gg::generated::singular_law::evaluate(tv::eq_V, tv::eq_gamma, tv::eq_theta, 0.0f, vp::W_m_nominal, 0.0f, 0.0f);
    ASSERT_TRUE(r.valid);
    EXPECT_NEAR(r.U_q, 5.87e-4f, 5e-7f);         // seed 5.87e-4 rad/s^2
    EXPECT_NEAR(r.U_q, tv::eq_U_q, 2e-7f);       // host tools (double) to float precision of the 3x3 solve
    EXPECT_NEAR(r.lambda_V, -17.82f, 5e-3f);     // seed lambda_V*
    EXPECT_EQ(gg::generated::singular_law::arc_order, 2);
}

TEST(MovingMass, LimitsAtBestGlidePitch) {
    float lo, hi;
    gg::uq_limits(-0.3245f, lo, hi);             // theta* = -18.6 deg
    EXPECT_NEAR(lo, -0.1039f, 5e-5f);            // (5.41)
    EXPECT_NEAR(hi, 0.2092f, 5e-5f);
    EXPECT_NEAR(gg::mass_from_uq(5.87e-4f, -0.3245f), 0.0266f, 5e-5f);  // 2.66 cm forward
    EXPECT_NEAR(gg::mass_from_uq(tv::eq_U_q, tv::eq_theta), tv::eq_mass, 1e-6f);
    for (float th = -0.7f; th < 0.7f; th += 0.1f)
        for (float r = -0.08f; r <= 0.08f; r += 0.02f)
            EXPECT_NEAR(gg::mass_from_uq(gg::uq_from_mass(r, th), th), r, 1e-5f);
}

TEST(MovingMass, CommandRespectsTravelAndRate) {
    gg::MassCommand m(0.0f);
    for (int i = 0; i < 10; ++i) {
        const float before = m.value();
        m.step(1.0f, 0.1f);
        EXPECT_LE(m.value() - before, vp::mm_speed_max * 0.1f + 1e-7f);
    }
    for (int i = 0; i < 1000; ++i) m.step(1.0f, 0.1f);
    EXPECT_FLOAT_EQ(m.value(), vp::mm_r1x_max);
    EXPECT_FLOAT_EQ(m.step(NAN, 0.1f), vp::mm_r1x_max);  // NaN target: hold
}

TEST(PitchController, SaturatesAtMassLimitsAndFlags) {
    gg::PitchController pc;
    std::uint16_t flags = 0;
    const gg::PitchState s{0.356f, -0.406f, -0.3245f, -1.0f};  // pitching down fast, target far above
    const float U = pc.step(s, s, 0.9f, 0.0814f, vp::W_m_nominal, 0.0f, 0.0f, 0.1f, flags);
    float lo, hi;
    gg::uq_limits(s.theta, lo, hi);
    EXPECT_FLOAT_EQ(U, hi);
    EXPECT_TRUE(flags & gg::FLAG_MASS_SATURATED);
    for (int i = 0; i < 10000; ++i) pc.step(s, s, 0.9f, 0.0814f, vp::W_m_nominal, 0.0f, 0.0f, 0.1f, flags);
    EXPECT_LT(std::fabs(pc.integral()), 1e-6f);  // anti-windup: the integral never grew
}

// A flown trim moves the travel the model sees: its limits are those of [min + trim, max + trim].
TEST(MovingMass, LimitsFollowTheFlownTrim) {
    const float theta = -0.3245f, trim = 0.01f;
    float lo, hi;
    gg::uq_limits(theta, lo, hi, trim);
    EXPECT_FLOAT_EQ(lo, gg::uq_from_mass(vp::mm_r1x_max + trim, theta));
    EXPECT_FLOAT_EQ(hi, gg::uq_from_mass(vp::mm_r1x_min + trim, theta));
}

// When a trim starts to be flown the integral gives back its U_q share: the same state, the same
// error, U_q moves by exactly dU (within the integral's authority).
TEST(PitchController, ShiftingTheIntegralMovesUqByTheShift) {
    gg::PitchController a, b;
    std::uint16_t flags = 0;
    const gg::PitchState s{0.356f, -0.406f, -0.3245f, 0.0f};
    const float dU = -0.019f;  // 10 mm of mass at this pitch
    b.shift_integral(dU);
    const float Ua = a.step(s, s, -0.3245f, 0.0814f, vp::W_m_nominal, 0.0f, 0.0f, 0.1f, flags);
    const float Ub = b.step(s, s, -0.3245f, 0.0814f, vp::W_m_nominal, 0.0f, 0.0f, 0.1f, flags);
    EXPECT_NEAR(Ub - Ua, dU, 1e-6f);
    b.shift_integral(NAN);  // never a NaN into the integral
    EXPECT_TRUE(std::isfinite(b.integral()));
}
