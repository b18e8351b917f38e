// Mode transitions of a whole dive, pull-up playback, and the heap guard.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "flight_model.hpp"
#include "guidance_loop.hpp"
#include "heap_guard.hpp"
#include "params.hpp"
#include "pullup_schedule.hpp"
#include "sim_helpers.hpp"

namespace ps = gg::generated::pullup;
namespace vp = gg::generated::vehicle;

TEST(Mission, OneDiveVisitsEveryModeInOrderWithReasons) {
    gg::Config cfg;
    cfg.target_depth = 30.0f;
    gg::GuidanceLoop loop(cfg);
    test::Kinematic k;
    gg::Outputs out;
    for (int i = 0; i < 40000 && loop.mode() != gg::Mode::COMPLETE; ++i) {
        loop.step(k.inputs(), out);
        k.advance(out, cfg.dt);
    }
    const gg::Mode expect[] = {gg::Mode::DIVE, gg::Mode::GLIDE_DOWN, gg::Mode::PULLUP, gg::Mode::GLIDE_UP,
                               gg::Mode::SURFACE, gg::Mode::COMPLETE};
    const gg::Reason why[] = {gg::Reason::START, gg::Reason::SPEED_SETTLED, gg::Reason::TARGET_DEPTH,
                              gg::Reason::SCHEDULE_DONE, gg::Reason::NEAR_SURFACE, gg::Reason::MISSION_DONE};
    ASSERT_EQ(loop.log().count(), 6);
    for (int i = 0; i < 6; ++i) {
        EXPECT_EQ(loop.log().at(i).to, expect[i]) << gg::mode_name(loop.log().at(i).to);
        EXPECT_EQ(loop.log().at(i).reason, why[i]) << gg::reason_name(loop.log().at(i).reason);
    }
    const gg::Transition& pull = loop.log().at(2);
    const gg::Transition& done = loop.log().at(3);
    EXPECT_NEAR(done.t - pull.t, ps::t_f, 0.15f);  // plays the whole schedule
}

// A firmware restarted mid-mission comes back with nothing of the mission (no state survives a
// reset): at depth it must not dive on as if it had just left the surface, and with no depth at all
// it must not dive blind (issue 11: "what state it comes back with, and that it never dives blind").
TEST(Mission, ARestartUnderWaterSurfacesARestartWithoutDepthNeverDives) {
    gg::Config cfg;
    gg::GuidanceLoop deep(cfg), blind(cfg);
    test::Kinematic k;
    k.depth = 55.0f;  // restarted in the down glide
    k.t = 300.0f;
    gg::Outputs out;
    deep.step(k.inputs(), out);
    ASSERT_EQ(deep.log().count(), 1);
    EXPECT_EQ(deep.log().at(0).to, gg::Mode::ABORT);
    EXPECT_EQ(deep.log().at(0).reason, gg::Reason::RESTART_UNDER_WATER);
    for (int i = 0; i < 600; ++i) {  // 60 s: floats up on full buoyancy, mass aft
        deep.step(k.inputs(), out);
        k.advance(out, cfg.dt);
    }
    EXPECT_FLOAT_EQ(out.pump_volume_cmd, vp::pump_volume_max);
    EXPECT_LT(k.depth, 55.0f);
    // No depth frame at all after a restart at the surface: the pump holds, then ABORT (stale).
    gg::Inputs in = test::Kinematic{}.inputs();
    in.depth.valid = false;
    const float held = in.pump_volume.value;
    const auto at = [&in](int i) {  // every input but the depth fresh at step i
        in.t = in.pitch.stamp = in.pitch_rate.stamp = in.mass_position.stamp = in.pump_volume.stamp =
            0.1f * static_cast<float>(i);
        return in;
    };
    for (int i = 0; i < 99; ++i) {
        blind.step(at(i), out);
        ASSERT_EQ(blind.mode(), gg::Mode::INIT) << i;
        ASSERT_FLOAT_EQ(out.pump_volume_cmd, held) << i;  // never goes heavy without a depth
    }
    for (int i = 99; i < 120; ++i) blind.step(at(i), out);
    EXPECT_EQ(blind.mode(), gg::Mode::ABORT);
    EXPECT_EQ(blind.log().at(0).reason, gg::Reason::STALE_DEPTH);
}

TEST(Mission, AClimbThatMakesNoWayAborts) {
    gg::Config cfg;
    cfg.target_depth = 30.0f;
    gg::GuidanceLoop loop(cfg);
    test::Kinematic k;
    gg::Outputs out;
    float climb_start = -1.0f, abort_t = -1.0f, deepest = 0.0f;
    for (int i = 0; i < 40000 && abort_t < 0.0f; ++i) {
        loop.step(k.inputs(), out);
        if (out.mode == gg::Mode::GLIDE_UP && climb_start < 0.0f) {
            climb_start = k.t;
            k.w_c = 0.3f;  // a downdraft stronger than the climb rate from here on
        }
        if (out.mode == gg::Mode::ABORT) abort_t = k.t;
        k.advance(out, cfg.dt);
        deepest = std::fmax(deepest, k.depth);
    }
    ASSERT_GT(climb_start, 0.0f);
    ASSERT_GT(abort_t, 0.0f);
    EXPECT_NEAR(abort_t - climb_start, cfg.climb_check_period, 0.15f);  // at the first checkpoint
    EXPECT_EQ(loop.log().at(loop.log().count() - 1).reason, gg::Reason::NO_CLIMB);
    EXPECT_STREQ(gg::reason_name(gg::Reason::NO_CLIMB), "climb makes no way");
}

// The abort's rise watch: an abort that has not risen climb_check_rise in one climb_check_period
// (a downdraft beyond even full buoyancy) releases the drop weight then, not before. (A pump
// jammed heavy releases it at once: tests/sil/test_faults.py.)
TEST(Mission, AnAbortThatCannotRiseReleasesTheDropWeightAfterOnePeriod) {
    gg::Config cfg;
    cfg.target_depth = 30.0f;
    gg::GuidanceLoop loop(cfg);
    test::Kinematic k;
    gg::Outputs out;
    float abort_t = -1.0f, drop_t = -1.0f;
    for (int i = 0; i < 60000 && drop_t < 0.0f; ++i) {
        loop.step(k.inputs(), out);
        if (out.mode == gg::Mode::GLIDE_UP) k.w_c = 0.3f;
        if (out.mode == gg::Mode::ABORT && abort_t < 0.0f) abort_t = k.t;
        if (out.drop_weight && drop_t < 0.0f) drop_t = k.t;
        k.advance(out, cfg.dt);
    }
    ASSERT_GT(abort_t, 0.0f);
    ASSERT_GT(drop_t, 0.0f);
    EXPECT_EQ(loop.log().at(loop.log().count() - 1).reason, gg::Reason::NO_CLIMB);
    EXPECT_NEAR(drop_t - abort_t, cfg.climb_check_period, 0.15f);
}

// A jammed moving mass (issue 11: on full buoyancy the vehicle rose tail-first at speed, |alpha|
// 158 deg) aborts with its reason and rises slowly on a pump servo: lighter while it still sinks,
// heavier while it rises faster than jam_rise_rate, and the drop weight only once the pump is
// full and the vehicle still does not rise.
TEST(Mission, AJammedMassRisesSlowlyOnThePumpAndDropsTheWeightOnlyWhenThePumpIsFull) {
    gg::Config cfg;
    cfg.target_depth = 60.0f;
    gg::GuidanceLoop loop(cfg);
    test::Kinematic k;
    gg::Outputs out;
    float jam = -1.0f;
    for (int i = 0; i < 20000 && loop.mode() != gg::Mode::ABORT; ++i) {
        loop.step(k.inputs(), out);
        k.advance(out, cfg.dt);
        if (jam < 0.0f && out.mode == gg::Mode::GLIDE_DOWN && k.t > 100.0f) jam = k.mass;
        if (jam >= 0.0f) k.mass = jam;  // it stays where it was, whatever the command
    }
    ASSERT_EQ(loop.mode(), gg::Mode::ABORT);
    EXPECT_EQ(loop.log().at(loop.log().count() - 1).reason, gg::Reason::MASS_JAM);
    // The vehicle's depth is driven here: 60 s sinking at 0.1 m/s, 60 s rising at 0.2 m/s, then held.
    float z = k.depth, prev = out.pump_volume_cmd, sinking_max = -1.0f;
    for (int i = 0; i < 40000 && !out.drop_weight; ++i) {
        const float t = k.t + static_cast<float>(i) * cfg.dt;
        const float rate = t - k.t < 60.0f ? 0.1f : (t - k.t < 120.0f ? -0.2f : 0.0f);
        z += rate * cfg.dt;
        gg::Inputs in = k.inputs();
        in.t = t;
        in.depth = {z, t, true};
        in.pitch = {k.theta, t, true};
        in.pitch_rate = {0.0f, t, true};
        in.mass_position = {jam, t, true};
        in.pump_volume = {out.pump_volume_cmd, t, true};
        loop.step(in, out);
        ASSERT_TRUE(std::isfinite(out.pump_volume_cmd));
        const float elapsed = t - k.t;
        if (elapsed > 20.0f && elapsed < 60.0f) {  // sinking: lighter
            EXPECT_GE(out.pump_volume_cmd, prev - 1e-9f) << elapsed;
        }
        if (elapsed > 80.0f && elapsed < 120.0f) {  // rising too fast: heavier
            EXPECT_LE(out.pump_volume_cmd, prev + 1e-9f) << elapsed;
        }
        if (elapsed < 120.0f) sinking_max = std::fmax(sinking_max, out.pump_volume_cmd);
        if (out.drop_weight) {
            EXPECT_GE(prev, vp::pump_volume_max - 1e-7f) << "dropped with buoyancy left";
        }
        prev = out.pump_volume_cmd;
    }
    EXPECT_LT(sinking_max, 0.5f * vp::pump_volume_max);  // slow: far from full buoyancy while it moves
    EXPECT_TRUE(out.drop_weight);                        // held still: the pump runs full, then the weight goes
}

TEST(Mission, AnOrdinaryClimbPassesEveryCheckpoint) {
    gg::Config cfg;
    cfg.target_depth = 200.0f;  // a climb of several checkpoints
    gg::GuidanceLoop loop(cfg);
    test::Kinematic k;
    gg::Outputs out;
    for (int i = 0; i < 100000 && loop.mode() != gg::Mode::COMPLETE; ++i) {
        loop.step(k.inputs(), out);
        k.advance(out, cfg.dt);
    }
    EXPECT_EQ(loop.mode(), gg::Mode::COMPLETE);
    for (int i = 0; i < loop.log().count(); ++i) EXPECT_NE(loop.log().at(i).to, gg::Mode::ABORT);
}

TEST(Mission, PullupPlaysTheScheduleWithinActuatorLimits) {
    gg::Config cfg;
    cfg.target_depth = 20.0f;
    gg::GuidanceLoop loop(cfg);
    test::Kinematic k;
    gg::Outputs out;
    float last_mass = k.mass, max_dm = 0.0f, end_volume = 0.0f;
    bool seen = false;
    for (int i = 0; i < 20000; ++i) {
        loop.step(k.inputs(), out);
        if (out.mode == gg::Mode::PULLUP) { seen = true; max_dm = std::fmax(max_dm, std::fabs(out.mass_cmd - last_mass)); }
        if (seen && out.mode == gg::Mode::GLIDE_UP) { end_volume = out.pump_volume_cmd; break; }
        last_mass = out.mass_cmd;
        k.advance(out, cfg.dt);
    }
    ASSERT_TRUE(seen);
    EXPECT_LE(max_dm, vp::mm_speed_max * cfg.dt + 1e-7f);
    // The scheduled pump rate integrates to the climb volume (+m_net/rho) within 3 cc.
    EXPECT_NEAR(end_volume, vp::m_net_nominal / vp::rho, 3e-6f);
}

TEST(Mission, StaleDepthHoldsThenAborts) {
    gg::GuidanceLoop loop;
    test::Kinematic k;
    gg::Outputs out;
    for (int i = 0; i < 300; ++i) { loop.step(k.inputs(), out); k.advance(out, 0.1f); }
    const float held = out.mass_cmd;
    gg::Inputs in = k.inputs();
    bool aborted = false;
    for (int i = 0; i < 200; ++i) {
        in = k.inputs();
        in.depth.valid = false;  // the depth sensor went quiet
        loop.step(in, out);
        k.t += 0.1f;
        if (i < 90) { EXPECT_TRUE(out.flags & gg::FLAG_HOLDING); EXPECT_FLOAT_EQ(out.mass_cmd, held); }
        if (out.mode == gg::Mode::ABORT) { aborted = true; break; }
    }
    ASSERT_TRUE(aborted);
    EXPECT_EQ(loop.log().at(loop.log().count() - 1).reason, gg::Reason::STALE_DEPTH);
    for (int i = 0; i < 2000; ++i) { loop.step(k.inputs(), out); k.t += 0.1f; }
    EXPECT_FLOAT_EQ(out.pump_volume_cmd, vp::pump_volume_max);  // full buoyancy
    EXPECT_FLOAT_EQ(out.mass_cmd, vp::mm_r1x_min);               // nose up
}

TEST(HeapGuard, StepAllocatesNothing) {
    gg::GuidanceLoop loop;
    test::Kinematic k;
    gg::Outputs out;
    loop.step(k.inputs(), out);
    const long before = heap_guard::allocations();
    for (int i = 0; i < 20000; ++i) { loop.step(k.inputs(), out); k.advance(out, 0.1f); }
    EXPECT_EQ(heap_guard::allocations() - before, 0);
    std::vector<int> v(10);  // the guard itself works: this allocates
    EXPECT_GT(heap_guard::allocations() - before, 0);
}

// The 0.1 m/s updraft's optimum is C_L 0.524, beyond the top of theta(alpha): pitch alone holds
// at most the pitch limit (C_L 0.315); a glide whose alpha is held from the sink rate (known
// vertical current) at most alpha_hold_max; never beyond the glides' stall margin.
TEST(Mission, GlidesNeverTargetMoreLiftThanTheyCanHold) {
    gg::Config cfg;
    cfg.target_depth = 30.0f;
    gg::GuidanceLoop loop(cfg);
    test::Kinematic k;
    gg::Outputs out;
    const float cap = vp::C_L_alpha * gg::alpha_pitch_limit();
    const float held_cap = std::fmin(gg::params::glide_C_L_max, vp::C_L_alpha * gg::params::alpha_hold_max);
    bool capped = false, held = false;
    for (int i = 0; i < 4000; ++i) {
        gg::Inputs in = k.inputs();
        in.hint_u_c = {0.0f, k.t, true};
        in.hint_w_c = {-0.1f, k.t, true};
        in.hint_sigma = 0.01f;
        loop.step(in, out);
        if (out.mode == gg::Mode::GLIDE_DOWN) {
            EXPECT_LE(std::fabs(out.C_L_target), (out.alpha_held ? held_cap : cap) + 1e-5f);
            capped = capped || (out.flags & gg::FLAG_C_L_CAPPED);
            held = held || (out.alpha_held && std::fabs(out.C_L_target) > cap + 1e-3f);
        }
        k.advance(out, cfg.dt);
    }
    EXPECT_TRUE(capped);
    EXPECT_TRUE(held);
}

// Each missing input: the commands are held (depth, attitude) and the mission aborts with that
// input's reason exactly hold_time after its last good sample (one 0.1 s step of resolution), as
// README says, and nothing on the degraded path allocates.
struct StaleCase {
    const char* name;
    gg::Reason reason;
    bool holds;
    void (*spoil)(gg::Inputs&);
};

class StaleInput : public ::testing::TestWithParam<StaleCase> {};

TEST_P(StaleInput, HoldsThenAbortsAfterHoldTimeWithItsReasonAllocatingNothing) {
    const StaleCase& c = GetParam();
    gg::GuidanceLoop loop;
    test::Kinematic k;
    gg::Outputs out;
    for (int i = 0; i < 300; ++i) { loop.step(k.inputs(), out); k.advance(out, 0.1f); }
    ASSERT_EQ(out.mode, gg::Mode::GLIDE_DOWN);
    const float last_good = k.t - 0.1f;
    const float held = out.mass_cmd;
    const long before = heap_guard::allocations();
    float abort_t = -1.0f;
    for (int i = 0; i < 400 && abort_t < 0.0f; ++i) {
        gg::Inputs in = k.inputs();
        c.spoil(in);
        loop.step(in, out);
        if (out.mode == gg::Mode::ABORT) abort_t = k.t;
        else if (c.holds) { EXPECT_TRUE(out.flags & gg::FLAG_HOLDING); EXPECT_FLOAT_EQ(out.mass_cmd, held); }
        k.t += 0.1f;
    }
    for (int i = 0; i < 100; ++i) { loop.step(k.inputs(), out); k.t += 0.1f; }  // the abort keeps flying
    EXPECT_EQ(heap_guard::allocations() - before, 0);
    ASSERT_GT(abort_t, 0.0f) << c.name;
    EXPECT_GE(abort_t - last_good, gg::params::hold_time) << c.name;
    EXPECT_LE(abort_t - last_good, gg::params::hold_time + 0.1f + 1e-3f) << c.name;
    EXPECT_EQ(loop.log().at(loop.log().count() - 1).reason, c.reason) << c.name;
    EXPECT_EQ(out.mode, gg::Mode::ABORT);
}

INSTANTIATE_TEST_SUITE_P(
    Inputs, StaleInput,
    ::testing::Values(StaleCase{"depth", gg::Reason::STALE_DEPTH, true, [](gg::Inputs& in) { in.depth.valid = false; }},
                      StaleCase{"attitude", gg::Reason::STALE_ATTITUDE, true,
                                [](gg::Inputs& in) { in.pitch.stamp = in.t - 5.0f; }},
                      StaleCase{"actuators", gg::Reason::STALE_ACTUATOR, false,
                                [](gg::Inputs& in) { in.mass_position.value = std::nanf(""); }}),
    [](const ::testing::TestParamInfo<StaleCase>& i) { return std::string(i.param.name); });

// A dive that leaves the surface from rest sinks on a fraction of the dive weight to
// dive_start_depth, then takes the rest at dive_start_pump_rate, not at the pump's own 130 cc/s:
// a step of weight on a vehicle still slow from rest overshot alpha to 0.1728 against a 0.1719
// stall (SIL: 15 % less induced drag than the file's, a second dive's entry).
TEST(Mission, AStartFromRestTakesTheDiveWeightGraduallyPastTheStartDepth) {
    gg::Config cfg;
    cfg.target_depth = 30.0f;
    gg::GuidanceLoop loop(cfg);
    test::Kinematic k;
    k.volume = vp::pump_volume_max;  // floating, buoyant
    k.theta = 0.3f;
    gg::Outputs out;
    const float light = gg::params::dive_start_weight_fraction * gg::params::dive_volume;
    const float max_fall = gg::params::dive_start_pump_rate * cfg.dt;
    float prev = k.volume, deepest_light = 0.0f;
    int ramp_steps = 0;
    for (int i = 0; i < 20000 && loop.mode() != gg::Mode::GLIDE_DOWN; ++i) {
        loop.step(k.inputs(), out);
        ASSERT_TRUE(std::isfinite(out.pump_volume_cmd));
        if (k.depth < gg::params::dive_start_depth) {
            EXPECT_GE(out.pump_volume_cmd, light - 1e-9f) << "at " << k.depth << " m";
            if (out.pump_volume_cmd <= light + 1e-9f) deepest_light = k.depth;
        } else if (out.pump_volume_cmd < light) {
            EXPECT_GE(out.pump_volume_cmd - prev, -max_fall * 1.001f) << "at " << k.depth << " m";
            ++ramp_steps;
        }
        prev = out.pump_volume_cmd;
        k.advance(out, cfg.dt);
    }
    ASSERT_EQ(loop.mode(), gg::Mode::GLIDE_DOWN);
    EXPECT_GT(deepest_light, 0.5f * gg::params::dive_start_depth);  // it did sink light first
    EXPECT_NEAR(out.pump_volume_cmd, gg::params::dive_volume, gg::params::volume_tolerance);
    // The rest of the weight took its ramp's time: (1 - fraction) of the dive volume at the rate.
    const float ramp_s = (light - gg::params::dive_volume) / gg::params::dive_start_pump_rate;
    EXPECT_NEAR(ramp_steps * cfg.dt, ramp_s, 1.0f);
}
