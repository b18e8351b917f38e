// The guidance loop learning its drag on a kinematic plant whose C_D0 is not the file's, and
// what it does when its estimate stops explaining the flight.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "guidance_loop.hpp"
#include "params.hpp"
#include "sim_helpers.hpp"

namespace vp = gg::generated::vehicle;

namespace {
bool has(const gg::Outputs& o, gg::Flag f) { return (o.flags & f) != 0; }

// A 100 m dive on a plant with 25 % more parasite drag, in a -0.2 m/s head current the hints tell
// (the kinematic plant has no current; the hints set the glide the firmware picks: about -21 deg,
// which the draggier vehicle can fly; the file's still-water pitch, -18.6 deg, it cannot).
struct DraggyDive {
    gg::Config cfg;
    gg::GuidanceLoop loop;
    test::Kinematic k;
    gg::Outputs out;
    bool hints = true;
    float hint_u = -0.2f;      // m/s, the current the hints tell
    float pitch_noise = 0.0f;  // rad, 1 sigma added to each pitch reading
    std::uint32_t rng = 12345u;
    explicit DraggyDive(float drag = 1.25f, int dives = 1) : cfg(make_cfg(dives)), loop(cfg) {
        k.polar = gg::Polar::make(drag * vp::C_D0, vp::K);
        k.theta = -0.37f;
    }
    static gg::Config make_cfg(int dives) {
        gg::Config c;
        c.target_depth = 100.0f;
        c.dives = dives;
        return c;
    }
    float gaussian() {  // Irwin-Hall: twelve uniforms less six, from a fixed LCG (repeatable)
        float sum = 0.0f;
        for (int i = 0; i < 12; ++i) {
            rng = rng * 1664525u + 1013904223u;
            sum += static_cast<float>(rng >> 8) / 16777216.0f;
        }
        return sum - 6.0f;
    }
    void step() {
        gg::Inputs in = k.inputs();
        in.pitch.value += pitch_noise * gaussian();
        if (hints && static_cast<int>(k.t * 10.0f + 0.5f) % 100 == 0) {  // a CURRENT_HINT every 10 s: still water
            in.hint_u_c = {hint_u, k.t, true};
            in.hint_w_c = {0.0f, k.t, true};
            in.hint_sigma = 0.02f;
        }
        loop.step(in, out);
        k.advance(out, cfg.dt);
    }
    // Flies to the pull-up, every command finite; counts the dive's steps past its first 60 s and
    // those held among them, and calls each() on each of those steps.
    template <class Each>
    void fly_dive(int& glide, int& held, Each each) {
        for (int i = 0; i < 20000 && loop.mode() != gg::Mode::PULLUP; ++i) {
            step();
            ASSERT_TRUE(std::isfinite(out.mass_cmd) && std::isfinite(out.pump_volume_cmd));
            if (loop.mode() != gg::Mode::GLIDE_DOWN || k.t < 60.0f) continue;
            ++glide;
            held += out.alpha_held ? 1 : 0;
            each();
        }
        ASSERT_EQ(loop.mode(), gg::Mode::PULLUP) << gg::mode_name(loop.mode());
    }
};
}  // namespace

TEST(Identification, LearnsTheDragOfTheVehicleInTheWaterAndFliesIt) {
    DraggyDive d;
    for (int i = 0; i < 20000 && d.loop.mode() != gg::Mode::PULLUP; ++i) d.step();
    ASSERT_EQ(d.loop.mode(), gg::Mode::PULLUP) << gg::mode_name(d.loop.mode());
    // Within 10 % of the true C_D0 (0.070) by the end of the first glide, and flown.
    EXPECT_NEAR(d.out.C_D0_est, 1.25f * vp::C_D0, 0.1f * 1.25f * vp::C_D0);
    EXPECT_NEAR(d.loop.polar().C_D0, d.out.C_D0_est, gg::params::polar_refresh_fraction * vp::C_D0);
    EXPECT_LT(d.loop.polar().alpha_peak, gg::Polar::compiled().alpha_peak + 0.05f);
    EXPECT_TRUE(std::isfinite(d.out.mass_cmd) && std::isfinite(d.out.pump_volume_cmd));
}

// The file's own vehicle in a +0.05 m/s tail current: its glide (alpha 0.087) sits just inside the
// drag gate, where theta(alpha) flattens towards its top, and the pitch reads with 4 mrad of noise
// (a Table 3.3 campaign member's draw). The steady glide of each noisy reading is a curved function
// of it, so its mean sink is not the sink of the mean pitch: read from the raw pitch the residual
// learnt -7 % C_D0 and flew it (the SIL member flew 0.992 of its optimum, another +12 % and 0.982).
// The residual reads the pitch low-passed (residual_pitch_tau): the file's drag stays the file's.
TEST(Identification, PitchNoiseNearTheGateTeachesNoDrag) {
    DraggyDive d(1.0f);
    d.hint_u = 0.05f;
    d.pitch_noise = 0.004f;
    d.k.theta = -0.33f;
    for (int i = 0; i < 20000 && d.loop.mode() != gg::Mode::PULLUP; ++i) {
        d.step();
        ASSERT_FALSE(has(d.out, gg::FLAG_DRAG_IDENTIFIED)) << "t " << d.k.t << " C_D0 " << d.out.C_D0_est;
    }
    ASSERT_EQ(d.loop.mode(), gg::Mode::PULLUP) << gg::mode_name(d.loop.mode());
    EXPECT_NEAR(d.out.C_D0_est, vp::C_D0, 0.5f * gg::params::drag_fly_fraction * vp::C_D0);
}

// A vehicle 30 cc lighter than its file (ballasted for denser water), the file's drag, hints of
// still water. The dive's slow sink is taken for drag (the ballast is not learnt before a climb:
// within a dive drag and lightness look the same); the climb's fast rise tells them apart (drag
// slows the climb, lightness speeds it). By the second pull-up the ballast is known within 7 cc
// (measured 24.0 cc; 23.96 since the dive from rest takes its weight at dive_start_pump_rate: 1.25 of
// its posterior sigma, 4.8 cc, short of the truth; the bound is 1.5 of it) and flown: the pump
// trims it out, so the second dive flies the buoyancy the tables were built for. What the first
// dive put into drag comes back slowly: within 8 % of the file's by then.
TEST(Identification, LearnsABallastErrorFromTheDiveClimbPairAndTrimsItOut) {
    DraggyDive d(1.0f, 2);
    d.k.ballast = 30e-6f;
    int pullups = 0;
    gg::Mode last = d.loop.mode();
    float volume_in_glide = 0.0f;
    for (int i = 0; i < 60000 && pullups < 2; ++i) {
        d.step();
        if (d.loop.mode() == gg::Mode::PULLUP && last != gg::Mode::PULLUP) ++pullups;
        if (d.loop.mode() == gg::Mode::GLIDE_DOWN) volume_in_glide = d.out.pump_volume_cmd;
        last = d.loop.mode();
        ASSERT_TRUE(std::isfinite(d.out.mass_cmd) && std::isfinite(d.out.pump_volume_cmd));
    }
    ASSERT_EQ(pullups, 2) << gg::mode_name(d.loop.mode());
    EXPECT_NEAR(d.out.ballast_est, 30e-6f, 7e-6f) << d.out.ballast_est;
    EXPECT_LT(d.out.ballast_sigma, 0.5f * gg::spec::prior_ballast_sigma);
    EXPECT_NEAR(d.out.C_D0_est, vp::C_D0, 0.08f * vp::C_D0);
    // The second dive's pump: the file's dive volume less the identified ballast.
    EXPECT_NEAR(volume_in_glide, gg::params::dive_volume - d.out.ballast_est, 1e-6f);
}

// A sudden 0.4 m/s sink nothing in the model explains: every update is gated away, the estimator
// is declared diverged (flag), the file's polar is flown, the commands stay finite; it
// re-acquires and flies on.
TEST(Identification, DivergenceFallsBackToTheFileAndReacquires) {
    DraggyDive d;
    for (int i = 0; i < 20000 && d.loop.polar().C_D0 == vp::C_D0; ++i) d.step();
    ASSERT_NE(d.loop.polar().C_D0, vp::C_D0);  // flying the identified polar
    d.k.w_c = 0.4f;  // and no hint says so
    d.hints = false;
    bool diverged = false, on_file_polar = false;
    for (int i = 0; i < 1000; ++i) {
        d.step();
        ASSERT_TRUE(std::isfinite(d.out.mass_cmd) && std::isfinite(d.out.pump_volume_cmd));
        if (has(d.out, gg::FLAG_ESTIMATOR_DIVERGED)) {
            diverged = true;
            on_file_polar = on_file_polar || d.loop.polar().C_D0 == vp::C_D0;
        }
    }
    EXPECT_TRUE(diverged);
    EXPECT_TRUE(on_file_polar);
    EXPECT_FALSE(has(d.out, gg::FLAG_ESTIMATOR_DIVERGED));  // explained again: w_c took it up
    EXPECT_GT(d.out.w_c_est, 0.2f);
}

// The (L/D)max baseline is what a pilot flies without identification: the file's best-glide
// pitch whatever the estimator learns (so the gain over it stays honest).
TEST(Identification, TheLdmaxBaselineNeverFliesTheIdentifiedPolar) {
    DraggyDive d;
    d.cfg.guidance = gg::Guidance::LDMAX;
    d.loop = gg::GuidanceLoop(d.cfg);
    float theta_target = 0.0f;
    for (int i = 0; i < 20000 && d.loop.mode() != gg::Mode::PULLUP; ++i) {
        d.step();
        ASSERT_EQ(d.loop.polar().C_D0, vp::C_D0);
        ASSERT_FALSE(has(d.out, gg::FLAG_DRAG_IDENTIFIED));
        if (d.loop.mode() == gg::Mode::GLIDE_DOWN) theta_target = d.out.theta_target;
    }
    // The estimate moved far enough that the optimal guidance would have flown it (its accuracy on
    // this crude plant, which cannot fly the file's pitch steadily, is not the point here).
    EXPECT_GT(std::fabs(d.out.C_D0_est - vp::C_D0), gg::params::drag_fly_fraction * vp::C_D0);
    EXPECT_NEAR(theta_target, gg::steady_glide(gg::ldmax_C_L(), vp::W_m_nominal, false).theta, 1e-4f);
}

// A pitch trim (the centre of gravity forward of the file's, in moving-mass metres): the mass reads
// where the steady glide's balance needs it less the trim. The trim is learnt within a tenth of a
// millimetre and flown, the mass commands moved by it; one beyond trim_fly_max (unphysical for a
// ballasted vehicle) is learnt and not flown.
namespace {
void fly_trimmed(DraggyDive& d, float trim) {
    d.k.polar = gg::Polar::compiled();
    d.k.balanced = true;
    d.k.trim = trim;
    for (int i = 0; i < 20000 && d.loop.mode() != gg::Mode::PULLUP; ++i) {
        d.step();
        ASSERT_TRUE(std::isfinite(d.out.mass_cmd) && std::isfinite(d.out.pump_volume_cmd));
    }
    ASSERT_EQ(d.loop.mode(), gg::Mode::PULLUP) << gg::mode_name(d.loop.mode());
}
}  // namespace

TEST(Identification, LearnsAPitchTrimAndFliesIt) {
    DraggyDive d;
    fly_trimmed(d, 0.006f);
    EXPECT_NEAR(d.out.mass_trim_est, 0.006f, 1e-4f);
    EXPECT_EQ(d.out.mass_trim_flown, d.out.mass_trim_est);
}

TEST(Identification, AnUnphysicalTrimIsNotFlown) {
    DraggyDive d;
    fly_trimmed(d, 1.5f * gg::params::trim_fly_max);
    EXPECT_NEAR(d.out.mass_trim_est, 1.5f * gg::params::trim_fly_max, 1e-4f);
    EXPECT_EQ(d.out.mass_trim_flown, 0.0f);
}

TEST(Identification, ASmallTrimIsNotFlown) {
    DraggyDive d;
    fly_trimmed(d, 0.5f * gg::params::trim_fly_min);
    EXPECT_NEAR(d.out.mass_trim_est, 0.5f * gg::params::trim_fly_min, 1e-4f);
    EXPECT_EQ(d.out.mass_trim_flown, 0.0f);
}

// Where alpha is held (the target beyond alpha_hold_from_fraction of the pitch limit: here the file's
// vehicle in a +0.1 m/s tail current the hints tell), the hold reads alpha from the depth rate less
// the vertical current, and the residual of the measured pitch's glide would read the pitch's alpha
// back into that current: a model error there is as big as a current (15 % less induced drag sank
// 11 mm/s faster than the model of the pitch flown, was learnt as a downdraft that lowered the target
// out of the hold, and the dive flew the pitch's alpha: 0.939 of the achievable optimum in the SIL,
// 0.967 held). So once the current is known (alpha_hold_w_sigma, here from the hints), a held glide
// does not learn it from its residual, as beyond the pitch limit: a 4 mm/s updraft the hints do not
// tell stays untold, and is read as alpha (the hold flies the nose down for it, off the top of
// theta(alpha), which is the safe side).
TEST(Identification, AHeldGlideTakesItsVerticalCurrentFromTheHintsNotFromItsResidual) {
    DraggyDive d(1.0f);
    d.hint_u = 0.1f;
    d.k.theta = -0.33f;
    d.k.w_c = -0.004f;  // an updraft the hints do not tell
    int held = 0, glide = 0;
    float w_held = NAN;  // the current when the glide is first held with it known, for the message
    bool known = true;   // from the hints, all through
    ASSERT_NO_FATAL_FAILURE(d.fly_dive(glide, held, [&] {
        known = known && d.out.w_c_sigma <= gg::params::alpha_hold_w_sigma;
        if (std::isnan(w_held)) w_held = d.out.w_c_est;
    }));
    ASSERT_GT(glide, 1000);
    EXPECT_TRUE(known);
    // Held from the end of the pitch floor on (its drag known: drag_floor_alpha), to the pull-up.
    EXPECT_GT(held, glide * 9 / 10);
    // By the pull-up only the hints have moved it since (0.02 m/s of sigma each, telling still
    // water): the -1.5 mm/s the entry learnt has gone back to 0; learnt from the residual it is the
    // updraft, -3.9 mm/s (measured).
    EXPECT_LT(std::fabs(d.out.w_c_est), 0.5e-3f) << "held at " << w_held;
}

// A held glide's drag comes from its pitch (GuidanceLoop::update_from_held_pitch): near the top of
// theta(alpha) the depth rate at a fixed pitch cannot say C_D0 (the drag gate keeps it from
// learning there), but the pitch of the glide that sinks at the measured rate can. A vehicle with
// 15 % less parasite drag than its file, in a tail current whose glide is held (alpha 0.093 on the
// file's polar): by the pull-up its C_D0 is identified within 5 % of the truth and flown. Before
// the held pitch was read, the drag stayed the file's all through the held glide (+18 %).
TEST(Identification, AHeldGlideLearnsItsDragFromItsPitch) {
    DraggyDive d(0.85f);
    d.hint_u = 0.1f;
    d.k.theta = -0.33f;
    int held = 0, glide = 0;
    ASSERT_NO_FATAL_FAILURE(d.fly_dive(glide, held, [] {}));
    ASSERT_GT(glide, 1000);
    EXPECT_GT(held, glide * 9 / 10);  // a held glide, not one that pitch pins
    EXPECT_NEAR(d.out.C_D0_est, 0.85f * vp::C_D0, 0.05f * 0.85f * vp::C_D0);
    EXPECT_NEAR(d.loop.polar().C_D0, d.out.C_D0_est, gg::params::polar_refresh_fraction * vp::C_D0);
}

// A glide whose optimum sits next to the top of theta(alpha) (a +0.15 m/s tail current: alpha 0.098
// on the file's polar) flies no flatter than the top of a polar pitch_floor_drag_sigmas draggier while
// its drag is not known (GuidanceLoop::drag_floor_alpha): there pitch pins alpha, and a vehicle
// draggier than its file (whose top is steeper) still has a low-alpha glide. The floor rises as the
// drag is learnt; this vehicle is its file's, so it is let go once the sigma is below
// pitch_floor_confirm_fraction with the drag learnt within it (before the sigma reaches
// pitch_floor_release_fraction). The glide then flies its optimum, held from the sink rate. The
// (L/D)max baseline is never floored.
TEST(Identification, AGlideNextToTheTopFliesThePitchFloorUntilItsDragIsKnown) {
    DraggyDive d(1.0f);
    d.hint_u = 0.15f;
    d.k.theta = -0.33f;
    const gg::Polar& file = gg::Polar::compiled();
    const float C_L = vp::C_L_alpha * file.alpha_peak, C_D = file.C_D(C_L);
    const float top = gg::steady_pitch(file.alpha_peak, file);
    const float release = gg::params::pitch_floor_release_fraction * vp::C_D0;
    const float confirm = gg::params::pitch_floor_confirm_fraction * vp::C_D0;
    int floored = 0;
    float sigma_at_release = NAN, t_release = NAN, alpha_after_release = NAN;
    for (int i = 0; i < 20000 && d.loop.mode() != gg::Mode::PULLUP; ++i) {
        d.step();
        ASSERT_TRUE(std::isfinite(d.out.mass_cmd) && std::isfinite(d.out.pump_volume_cmd));
        const float sigma = d.out.C_D0_sigma, offset = std::fabs(d.out.C_D0_est - vp::C_D0);
        if (std::isnan(sigma_at_release) && (sigma < release || (sigma <= confirm && offset <= sigma))) {
            sigma_at_release = sigma;
            t_release = d.k.t;
        }
        if (std::isnan(alpha_after_release) && d.k.t > t_release + 1.0f) alpha_after_release = std::fabs(d.out.alpha_target);
        // Clear of the thresholds (5 %), with the file's polar flown: the floor below is its.
        const bool known = sigma < 1.05f * release || (sigma < 1.05f * confirm && offset < 1.05f * sigma);
        if (d.loop.mode() != gg::Mode::GLIDE_DOWN || !std::isnan(sigma_at_release) || known ||
            d.loop.polar().C_D0 != vp::C_D0)
            continue;
        ++floored;
        // The target is the low-branch glide at the floor (its pitch reference slews there).
        const float floor_theta = top - gg::params::pitch_floor_drag_sigmas * sigma * C_L / (C_L * C_L + C_D * C_D);
        const gg::SteadyState at_floor = gg::steady_from_pitch(floor_theta, vp::W_m_nominal, false, file);
        ASSERT_TRUE(at_floor.ok);
        EXPECT_LE(std::fabs(d.out.alpha_target), at_floor.alpha + 1e-3f) << "t " << d.k.t << " sigma " << sigma;
        EXPECT_FALSE(d.out.alpha_held) << "t " << d.k.t;
    }
    ASSERT_EQ(d.loop.mode(), gg::Mode::PULLUP) << gg::mode_name(d.loop.mode());
    EXPECT_GT(floored, 200);  // a floor was flown, for the first 20 s of the glide at least
    ASSERT_FALSE(std::isnan(sigma_at_release));
    EXPECT_GT(sigma_at_release, release);  // let go as its file's vehicle, before 7 %
    // A second after, the optimum's alpha (beyond the floor's, 0.07 there).
    EXPECT_GT(alpha_after_release, gg::params::alpha_hold_from_fraction * file.alpha_pitch_limit) << "t " << t_release;
    // Once let go, the optimum: held from the sink rate, its alpha beyond the floor's.
    EXPECT_TRUE(d.out.alpha_held);
    EXPECT_GT(std::fabs(d.out.alpha_target), gg::params::alpha_hold_from_fraction * file.alpha_pitch_limit);

    DraggyDive base(1.0f);
    base.hint_u = 0.15f;
    base.k.theta = -0.33f;
    base.cfg.guidance = gg::Guidance::LDMAX;
    base.loop = gg::GuidanceLoop(base.cfg);
    const float ldmax_alpha = gg::ldmax_C_L(file) / vp::C_L_alpha;
    int n = 0, m = 0;
    ASSERT_NO_FATAL_FAILURE(base.fly_dive(n, m, [&] { EXPECT_NEAR(std::fabs(base.out.alpha_target), ldmax_alpha, 1e-4f); }));
}

// The mission's priors (MISSION_PRIORS; the last deployment's logs, a calibration) start the
// estimate: a vehicle known to be 25 % draggier than its file flies that polar from its first
// glide. They say C_D0, not where this vehicle's top of theta(alpha) is: a glide next to the top
// flies the floor the file's vehicle flies until this flight has measured the drag
// (GuidanceLoop::floor_drag_sigma), however small the prior's sigma.
TEST(Identification, TheMissionsDragPriorStartsTheEstimateButNotTheFloor) {
    DraggyDive known(1.25f);
    known.cfg.priors.drag = 0.25f;
    known.cfg.priors.drag_sigma = 0.05f;
    known.loop = gg::GuidanceLoop(known.cfg);
    for (int i = 0; i < 200; ++i) known.step();  // 20 s: the polar's landmarks are built over steps
    EXPECT_NEAR(known.out.C_D0_est, 1.25f * vp::C_D0, 1e-6f);
    EXPECT_NEAR(known.out.C_D0_sigma, 0.05f * vp::C_D0, 1e-4f * vp::C_D0);
    EXPECT_FLOAT_EQ(known.loop.polar().C_D0, 1.25f * vp::C_D0);
    EXPECT_TRUE(has(known.out, gg::FLAG_DRAG_IDENTIFIED));

    DraggyDive file(1.0f), calibrated(1.0f);
    for (DraggyDive* d : {&file, &calibrated}) {
        d->hint_u = 0.15f;
        d->k.theta = -0.33f;
    }
    calibrated.cfg.priors.drag_sigma = 0.03f;  // "the file is right to 3 %"
    calibrated.loop = gg::GuidanceLoop(calibrated.cfg);
    int floored = 0;
    for (int i = 0; i < 400; ++i) {  // 40 s, before the first steady window has measured anything
        file.step();
        calibrated.step();
        ASSERT_FLOAT_EQ(file.out.C_D0_sigma, gg::spec::prior_drag_sigma * vp::C_D0);
        if (file.loop.mode() != gg::Mode::GLIDE_DOWN) continue;
        const bool capped = has(file.out, gg::FLAG_C_L_CAPPED);
        floored += capped;
        EXPECT_EQ(capped, has(calibrated.out, gg::FLAG_C_L_CAPPED));
        EXPECT_NEAR(std::fabs(calibrated.out.alpha_target), std::fabs(file.out.alpha_target), 1e-4f) << "t " << file.k.t;
    }
    EXPECT_GT(floored, 100);
}

// A polar shape carried from the last deployment (MISSION_POLAR) is flown from the first step, and
// the fit starts from it; the stall cap of a held glide reads it at no less than the spec's sigmas
// until this flight's own fit (combo_updraft seed 3's shape, carried at its posterior, was 9 % off in
// lift at a 6.6 % sigma, and its next flight held past the stall: GuidanceLoop::carry_polar_prior).
TEST(Identification, ACarriedPolarShapeIsFlownFromTheFirstStepAtTheSpecsSigmasOrMore) {
    DraggyDive d;
    d.cfg.priors.K = -0.19f;
    d.cfg.priors.K_sigma = 0.03f;
    d.cfg.priors.lift = -0.008f;
    d.cfg.priors.lift_sigma = 0.066f;
    ASSERT_TRUE(d.cfg.priors.polar_known());
    d.loop = gg::GuidanceLoop(d.cfg);
    d.step();
    EXPECT_FLOAT_EQ(d.out.K_est, vp::K * (1.0f - 0.19f));
    EXPECT_FLOAT_EQ(d.out.lift_scale_est, 1.0f - 0.008f);
    EXPECT_TRUE(has(d.out, gg::FLAG_DRAG_IDENTIFIED)) << "the carried polar, not the compiled one";
    EXPECT_FLOAT_EQ(d.out.K_sigma, gg::spec::prior_K_sigma);
    EXPECT_FLOAT_EQ(d.out.lift_sigma, gg::spec::prior_lift_sigma);
    DraggyDive file;  // the spec's priors: the file's shape, as before
    file.step();
    EXPECT_FLOAT_EQ(file.out.K_est, vp::K);
    EXPECT_FLOAT_EQ(file.out.lift_scale_est, 1.0f);
}
