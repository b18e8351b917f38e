// The polar fit (polar_fit.hpp) on exact and on disturbed steady glides of vehicles that are not
// the file's: C_D0 +25 %, K -15 %, C_L_alpha -10 % (the mismatch sweep's combo_updraft), and C_D0
// +25 %, K +9 % (combo_tail's).
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <cstdio>

#include "params.hpp"
#include "polar_fit.hpp"

namespace vp = gg::generated::vehicle;

namespace {
constexpr float kDrag = 0.25f, kK = -0.15f, kLift = -0.10f;
constexpr float kW = vp::W_m_nominal;

gg::Polar vehicle(float drag, float K, float lift) {
    return gg::Polar{vp::C_D0 * (1.0f + drag), vp::K * (1.0f + K), 0.0f, 0.0f, 1.0f + lift};
}
gg::Polar truth() { return vehicle(kDrag, kK, kLift); }

// The steady dive of the true vehicle p at C_L: its pitch (3.3, 3.6) and its sink rate (3.1)-(3.3).
gg::GlideReading reading_at(float C_L, float pitch_error = 0.0f, const gg::Polar& p = truth()) {
    gg::GlideReading r = gg::steady_reading(p, C_L, kW);
    r.theta += pitch_error;
    return r;
}

constexpr gg::FitPriors kSpecPriors{0.0f, 0.25f, 0.15f, 0.10f};

gg::PolarFit fitted(const gg::GlideReading* r, int n, const gg::FitPriors& priors = kSpecPriors) {
    gg::PolarFit fit;
    fit.start(r, n, gg::Polar::compiled(), priors);
    const int steps = (gg::PolarFit::n_x + 1) * gg::params::polar_fit_iterations + 1;  // an iteration a n_x + 1 steps
    for (int i = 0; i < steps && fit.state() == gg::PolarFit::State::RUNNING; ++i) fit.advance();
    return fit;
}
}  // namespace

// Three glides (the floor's C_L 0.22, the first held glide's 0.325, the fitted optimum's 0.45) are six
// equations in the six unknowns: with priors too weak to pull (sigmas of 100-150 %), the Gauss-Newton
// fit is the truth's to 1 % of each coefficient and each glide's C_L to 0.005.
TEST(PolarFit, ThreeSteadyGlidesRecoverDragInducedDragAndLift) {
    const gg::GlideReading r[3] = {reading_at(0.22f), reading_at(0.325f), reading_at(0.45f)};
    const gg::PolarFit fit = fitted(r, 3, gg::FitPriors{0.0f, 1.0f, 1.5f, 1.0f});
    ASSERT_EQ(fit.state(), gg::PolarFit::State::ACCEPTED);
    EXPECT_NEAR(fit.C_D0() / vp::C_D0 - 1.0f, kDrag, 0.01f);
    EXPECT_NEAR(fit.K() / vp::K - 1.0f, kK, 0.01f);
    EXPECT_NEAR(fit.lift_scale() - 1.0f, kLift, 0.01f);
    EXPECT_NEAR(fit.C_L(0), 0.22f, 0.005f);
    EXPECT_NEAR(fit.C_L(2), 0.45f, 0.005f);
    EXPECT_LT(fit.worst_residual(), 0.5f);
    EXPECT_GT(fit.sigma_C_D0(), 0.0f);
}

// With the spec's priors (25 %, 15 %, 10 %) and the readings' sigmas (1.5 mrad, 0.5 mm/s) the data
// leave one direction mostly to the priors, two glides or three: the fit moves K and the lift the
// truth's way and C_D0 to within 5 % of the truth's (offline, two glides: +24 %, -18 %, -6 %,
// identifiability_map.py), where the file's K read the floor's glide as +9 %.
TEST(PolarFit, WithTheSpecsPriorsEveryCoefficientMovesTheTruthsWay) {
    const gg::GlideReading r[3] = {reading_at(0.22f), reading_at(0.325f), reading_at(0.45f)};
    for (int n = 2; n <= 3; ++n) {
        const gg::PolarFit fit = fitted(r, n);
        ASSERT_EQ(fit.state(), gg::PolarFit::State::ACCEPTED) << n;
        EXPECT_NEAR(fit.C_D0() / vp::C_D0 - 1.0f, kDrag, 0.05f) << n;
        EXPECT_LT(fit.K() / vp::K - 1.0f, 0.5f * kK) << n;
        EXPECT_LT(fit.lift_scale() - 1.0f, 0.3f * kLift) << n;
        EXPECT_LT(fit.worst_residual(), 1.0f) << n;
    }
}

// A reading no steady glide of the family explains (a pitch 15 mrad off: a transient, a fault) is
// not fitted: the fit is rejected, and the flown polar stays what it was.
TEST(PolarFit, AReadingNoSteadyGlideExplainsIsRejected) {
    const gg::GlideReading r[3] = {reading_at(0.22f), reading_at(0.325f), reading_at(0.45f, 0.015f)};
    EXPECT_EQ(fitted(r, 3).state(), gg::PolarFit::State::REJECTED);
}

// Two readings of one glide say nothing of the polar's shape: rejected, not fitted to the priors.
TEST(PolarFit, GlidesAtOneLiftCoefficientAreRejected) {
    const gg::GlideReading r[2] = {reading_at(0.30f), reading_at(0.32f)};
    EXPECT_EQ(fitted(r, 2).state(), gg::PolarFit::State::REJECTED);
}

// The identification leg's pair (GuidanceLoop::follow_identification_leg): a glide at C_L 0.25 and the
// leg's, polar_id_C_L_step lower, of a vehicle with 15 % more induced drag. One glide reads one drag
// number, C_D0 + 0.15 K C_L^2 = +14 % C_D0 at 0.25; the pair tells them apart: C_D0 the file's, K
// +13.7 % (offline, the same residuals: the priors keep the rest). Closer than the held glides'
// separation, the pair passes only with the leg's span.
TEST(PolarFit, TheIdentificationLegsPairTellsDragFromInducedDrag) {
    const gg::Polar more_induced = vehicle(0.0f, 0.15f, 0.0f);
    const float C_L = 0.25f, C_L_leg = C_L - gg::params::polar_id_C_L_step;
    const gg::GlideReading r[2] = {reading_at(C_L, 0.0f, more_induced), reading_at(C_L_leg, 0.0f, more_induced)};
    EXPECT_EQ(fitted(r, 2).state(), gg::PolarFit::State::REJECTED);  // the held glides' span
    gg::FitPriors leg = kSpecPriors;
    leg.C_L_span = gg::params::polar_id_C_L_separation;
    const gg::PolarFit fit = fitted(r, 2, leg);
    ASSERT_EQ(fit.state(), gg::PolarFit::State::ACCEPTED);
    EXPECT_NEAR(fit.C_D0() / vp::C_D0 - 1.0f, 0.0f, 0.02f);
    EXPECT_NEAR(fit.K() / vp::K - 1.0f, 0.15f, 0.03f);
}

TEST(PolarFit, ANonFiniteReadingIsRejectedNeverNaN) {
    gg::GlideReading r[2] = {reading_at(0.22f), reading_at(0.325f)};
    r[1].sink = std::nanf("");
    const gg::PolarFit fit = fitted(r, 2);
    EXPECT_EQ(fit.state(), gg::PolarFit::State::REJECTED);
}

// A drag prior is a one-number drag, learnt with the file's K: combo_tail's last deployment learnt
// +47 % at its held C_L 0.41, where C_D0 +25 % and K +9 % make C_D +47 % with the file's K. Uploaded
// at 5 % and taken as C_D0's, it left the fit of two exact glides (the floor's C_L 0.26, the held
// 0.41) one way to explain them: C_D0 +41 %, K +16 %, a lift slope 22 % below the vehicle's (SIL:
// alpha RMS 0.83 deg). With K's prior in the drag's sigma at the glides' C_L (K C_L^2 / C_D0 = 2.5 at
// 0.41), it is the truth's to 0.5 % of each coefficient: 3 % is the test's bound.
TEST(PolarFit, AOneNumberDragPriorDoesNotMakeALiftSlopeTheVehicleDoesNotHave) {
    const gg::Polar tail = vehicle(0.25f, 0.09f, 0.0f);
    const float C_L_held = 0.41f;
    const float one_number = (tail.C_D(C_L_held) - vp::K * C_L_held * C_L_held) / vp::C_D0 - 1.0f;
    ASSERT_NEAR(one_number, 0.47f, 0.01f);
    const gg::GlideReading r[2] = {reading_at(0.26f, 0.0f, tail), reading_at(C_L_held, 0.0f, tail)};
    const gg::PolarFit fit = fitted(r, 2, gg::FitPriors{one_number, 0.05f, 0.15f, 0.10f});
    ASSERT_EQ(fit.state(), gg::PolarFit::State::ACCEPTED);
    EXPECT_NEAR(fit.lift_scale(), 1.0f, 0.03f);
    EXPECT_NEAR(fit.K() / vp::K - 1.0f, 0.09f, 0.03f);
    EXPECT_NEAR(fit.C_D0() / vp::C_D0 - 1.0f, 0.25f, 0.03f);
}

// The posterior covariance is the fit's information: symmetric, positive definite, its C_D0 variance
// the posterior sigma_C_D0 reports, and each glide only shrinks it (three glides know the lift slope
// better than two, two better than the prior alone).
TEST(PolarFit, ThePosteriorCovarianceShrinksWithEachGlide) {
    const gg::GlideReading r[3] = {reading_at(0.22f), reading_at(0.325f), reading_at(0.45f)};
    const gg::PolarFit two = fitted(r, 2), three = fitted(r, 3);
    ASSERT_EQ(two.state(), gg::PolarFit::State::ACCEPTED);
    ASSERT_EQ(three.state(), gg::PolarFit::State::ACCEPTED);
    for (const gg::PolarFit* f : {&two, &three}) {
        const Eigen::Matrix3f& c = f->covariance();
        EXPECT_LT((c - c.transpose()).cwiseAbs().maxCoeff(), 1e-4f * c.cwiseAbs().maxCoeff());
        EXPECT_GT(c.determinant(), 0.0f);
        EXPECT_NEAR(vp::C_D0 * std::sqrt(c(0, 0)), f->sigma_C_D0(), 1e-6f);
    }
    const float prior_lift = kSpecPriors.lift_sigma;
    EXPECT_LT(std::sqrt(two.covariance()(2, 2)), prior_lift);
    EXPECT_LT(three.covariance()(2, 2), two.covariance()(2, 2));
    EXPECT_LT(three.covariance()(1, 1), two.covariance()(1, 1));
}

// A carried fit (MISSION_POLAR: the last deployment's K and lift slope, at a sigma a third of the
// spec's) is where the next fit starts and what its priors pull to: two glides of combo_updraft's
// vehicle leave one direction to the priors, and centred on the truth's shape they keep it there
// (offline: K -15.0 %, lift -9.9 %, C_D0 +24.8 %) where the file's left them at -17.9 %, -5.9 %, +23.5 %.
TEST(PolarFit, ACarriedShapeIsThePriorTheNextFitStartsFrom) {
    const gg::GlideReading r[2] = {reading_at(0.22f), reading_at(0.325f)};
    const gg::PolarFit file = fitted(r, 2);
    gg::FitPriors carried = kSpecPriors;
    carried.K = kK;
    carried.lift = kLift;
    carried.K_sigma = kSpecPriors.K_sigma / 3.0f;
    carried.lift_sigma = kSpecPriors.lift_sigma / 3.0f;
    const gg::PolarFit next = fitted(r, 2, carried);
    ASSERT_EQ(file.state(), gg::PolarFit::State::ACCEPTED);
    ASSERT_EQ(next.state(), gg::PolarFit::State::ACCEPTED);
    const auto err = [](const gg::PolarFit& f) {
        return std::fabs(f.K() / vp::K - 1.0f - kK) + std::fabs(f.lift_scale() - 1.0f - kLift);
    };
    std::printf("K %+.4f lift %+.4f C_D0 %+.4f (file's priors: %+.4f %+.4f %+.4f)\n", next.K() / vp::K - 1.0f,
                next.lift_scale() - 1.0f, next.C_D0() / vp::C_D0 - 1.0f, file.K() / vp::K - 1.0f, file.lift_scale() - 1.0f,
                file.C_D0() / vp::C_D0 - 1.0f);
    EXPECT_LT(err(next), 0.5f * err(file));
    EXPECT_NEAR(next.K() / vp::K - 1.0f, kK, 0.02f);
    EXPECT_NEAR(next.lift_scale() - 1.0f, kLift, 0.02f);
    EXPECT_NEAR(next.C_D0() / vp::C_D0 - 1.0f, kDrag, 0.02f);
}
