// The plausibility checks of fault_monitor.*: depth spikes, re-acquisition, frozen depth, jams.
#include <cmath>
#include <gtest/gtest.h>

#include "fault_monitor.hpp"
#include "params.hpp"

using V = gg::DepthMonitor::Verdict;

TEST(DepthMonitor, RejectsASpikeButFollowsNoisyMotion) {
    gg::DepthMonitor m;
    float z = 50.0f;
    for (int i = 0; i < 200; ++i) {  // 0.15 m/s of sink with +-0.3 m of noise, predicted exactly
        z += 0.015f;
        const float noise = (i % 2 ? 0.3f : -0.3f);
        ASSERT_EQ(m.check(z + noise, 0.1f * static_cast<float>(i), z, true, true), V::OK) << i;
    }
    EXPECT_GT(m.gate(), gg::params::depth_gate_min);                 // 5 sigma of 0.3 m noise
    EXPECT_EQ(m.check(z + 50.0f, 20.0f, z, true, true), V::SPIKE);   // a +50 m spike (issue 11)
    EXPECT_EQ(m.check(z, 20.1f, z, true, true), V::OK);              // and the next sample is used
}

TEST(DepthMonitor, TakesUpASustainedJumpAfterConsistentSamples) {
    gg::DepthMonitor m;
    for (int i = 0; i < 10; ++i) m.check(30.0f, 0.1f * static_cast<float>(i), 30.0f, true, false);
    int spikes = 0;
    V v = V::OK;
    for (int i = 0; i < 100 && v != V::REACQUIRED; ++i) {
        v = m.check(44.0f, 1.0f + 0.1f * static_cast<float>(i), 30.0f, true, false);  // 14 m off, steady
        if (v == V::SPIKE) ++spikes;
    }
    EXPECT_EQ(v, V::REACQUIRED);
    EXPECT_EQ(spikes, gg::params::depth_reacquire_samples - 1);
}

TEST(DepthMonitor, AFrozenDepthIsSeenOnlyWhileTheGlideMoves) {
    gg::DepthMonitor still, moving;
    V vs = V::OK, vm = V::OK;
    for (int i = 0; i <= 250; ++i) {
        const float t = 0.1f * static_cast<float>(i);
        vs = still.check(12.34f, t, 12.34f, true, false);   // at the surface or an inflection
        vm = moving.check(12.34f, t, 12.34f, true, true);   // in a glide: must change
        if (t < gg::params::depth_frozen_time - 0.05f) { ASSERT_EQ(vm, V::OK) << t; }
    }
    EXPECT_EQ(vs, V::OK);
    EXPECT_EQ(vm, V::FROZEN);
}

TEST(JamMonitor, AStuckActuatorIsJammedASlowOneIsNot) {
    gg::JamMonitor stuck, slow;
    bool jam_stuck = false, jam_slow = false;
    for (int i = 0; i < 100; ++i) {
        const float t = 0.1f * static_cast<float>(i);
        const float cmd = 0.004f * t;                   // the command slews at the servo's speed
        jam_stuck = jam_stuck || stuck.check(0.0f, cmd, t, 0.003f, 3.0f, 0.005f);
        jam_slow = jam_slow || slow.check(0.0025f * t, cmd, t, 0.003f, 3.0f, 0.005f);  // 0.25 cm/s: lags, moves
        if (t < 0.75f + 3.0f) { EXPECT_FALSE(jam_stuck) << t; }  // 3 mm off at 0.75 s, then 3 s
    }
    EXPECT_TRUE(jam_stuck);
    EXPECT_FALSE(jam_slow);
}

// A pump whose feedback reads 30 cc above its true volume, the servo following the command
// (sensors.pump_bias in the SIL): aborted as jammed at 2 s before (issue 11). The steady offset is
// learned once feedback and command hold still; after that a pump that stops following a
// commanded change is still a jam, within the jam time.
TEST(JamMonitor, ASteadyFeedbackOffsetIsLearnedAJamAfterItIsNot) {
    constexpr float err = 1e-5f, time = 2.0f, max_offset = 4e-5f, bias = 3e-5f, dive = -2.5e-4f;
    gg::JamMonitor m;
    float t = 0.0f;
    for (; t < 10.0f; t += 0.1f) ASSERT_FALSE(m.check(dive + bias, dive, t, err, time, max_offset)) << t;
    EXPECT_TRUE(m.learned());
    EXPECT_NEAR(m.offset(), bias, 1e-9f);
    // a commanded change of 50 cc that the pump follows (at 10 cc/s): no jam, the offset holds
    float cmd = dive, truth = dive;
    for (; t < 20.0f; t += 0.1f) {
        cmd = std::fmin(cmd + 1e-6f, dive + 5e-5f);
        truth += std::fmax(-1e-6f, std::fmin(1e-6f, cmd - truth));
        ASSERT_FALSE(m.check(truth + bias, cmd, t, err, time, max_offset)) << t;
    }
    EXPECT_NEAR(m.offset(), bias, 2e-6f);
    // now it jams: the command moves on, the feedback stays
    bool jam = false;
    const float jam_from = t;
    for (; t < jam_from + 10.0f && !jam; t += 0.1f) {
        cmd -= 1e-6f;
        jam = m.check(truth + bias, cmd, t, err, time, max_offset);
    }
    EXPECT_TRUE(jam);
    EXPECT_LT(t - jam_from, 1.0f + time + 0.3f);  // 10 cc off after 1 s, then the jam time
    EXPECT_NEAR(m.offset(), bias, 2e-6f);         // and the jam was not learned away
}

TEST(JamMonitor, AnOffsetBeyondTheBoundIsAJamAndAJamFromTheStartIsFound) {
    constexpr float err = 1e-5f, time = 2.0f, max_offset = 4e-5f, dive = -2.5e-4f;
    gg::JamMonitor far, stuck;
    bool jam_far = false, jam_stuck = false;
    float cmd = dive;
    for (float t = 0.0f; t < 10.0f; t += 0.1f) {
        jam_far = jam_far || far.check(dive + 6e-5f, dive, t, err, time, max_offset);  // 60 cc off, steady
        cmd -= 1e-6f;  // the command ramps away from a pump that never moves
        jam_stuck = jam_stuck || stuck.check(dive, cmd, t, err, time, max_offset);
    }
    EXPECT_TRUE(jam_far);
    EXPECT_FALSE(far.learned());
    EXPECT_TRUE(jam_stuck);
    EXPECT_FALSE(stuck.learned());
}

// The pressure sensor's zero, learned from GPS fixes at the surface (the antenna is out of the
// water): a reading 4 m deep while floating is a 4 m offset; noise, a sinking vehicle, fixes of two
// surfacings and an absurd offset are not learned; within the deadband the zero stays 0.
TEST(SurfaceDepthZero, LearnsAFloatingOffsetAndNothingElse) {
    const int n = gg::params::depth_zero_fixes;
    gg::SurfaceDepthZero drifted, noisy, shallow, sinking, broken, apart;
    bool changed = false;
    for (int i = 0; i < n; ++i) changed = drifted.on_fix(4.0f + 0.005f * static_cast<float>(i), static_cast<float>(i));
    EXPECT_TRUE(changed);
    EXPECT_NEAR(drifted.zero(), 4.01f, 1e-3f);  // the mean of the fixes in a row
    for (int i = 0; i < 3 * n; ++i) {
        const float t = static_cast<float>(i);
        noisy.on_fix(4.0f + ((i % 2) ? 0.5f : -0.5f), t);           // 1 m of noise: cannot tell
        shallow.on_fix(0.2f, t);                                      // the antenna's own depth
        sinking.on_fix(0.1f * t, t);                                  // leaving the surface
        broken.on_fix(40.0f, t);                                      // beyond depth_zero_max
        apart.on_fix(4.0f, t * (gg::params::depth_fix_gap + 1.0f));   // one fix per surfacing
    }
    EXPECT_EQ(noisy.zero(), 0.0f);
    EXPECT_EQ(shallow.zero(), 0.0f);
    EXPECT_EQ(sinking.zero(), 0.0f);
    EXPECT_EQ(broken.zero(), 0.0f);
    EXPECT_EQ(apart.zero(), 0.0f);
}

namespace {
namespace vp = gg::generated::vehicle;
// The mass position that balances pitch theta in a steady glide with moment arm eps (eq. 2.41, q = 0).
float balanced_mass(float theta, float eps) { return (eps - vp::mm_r1z * std::sin(theta)) / std::cos(theta); }
}  // namespace

// A trim (the mass 3 mm off, and a small aerodynamic arm) is the vehicle's, in the dive and in the
// climb, with the pitch sensor's noise: never a fault. The trim is learned only after pitch_trim_time.
TEST(PitchMonitor, LearnsATrimAndKeepsItAcrossDiveAndClimb) {
    gg::PitchMonitor m;
    const float dt = 0.1f, trim = 0.003f;
    int i = 0;
    for (const float theta : {-0.40f, -0.25f, 0.35f, 0.20f}) {
        const float eps = theta < 0.0f ? -0.0003f : 0.0003f;
        for (int j = 0; j < 3000; ++j, ++i) {
            const float noise = 0.002f * std::sin(0.7f * static_cast<float>(i));  // rad, 0.1 deg
            ASSERT_FALSE(m.check(theta + noise, balanced_mass(theta, eps) - trim, eps, dt)) << theta << " " << j;
            if (i == static_cast<int>(gg::params::pitch_trim_time / dt) - 2) {
                EXPECT_FALSE(m.learned());
            }
        }
    }
    EXPECT_TRUE(m.learned());
    EXPECT_NEAR(m.trim(), trim, 2e-4f);
    EXPECT_LT(std::fabs(m.residual()), 0.2f * gg::params::pitch_residual_max);
}

// The library's pitch_drift, 0.1 mrad/s from a learned trim (issue 11: the climb stalled 7 deg
// off): found once the reading is off by about pitch_residual_max / (r1z / cos^2) plus the
// average's lag, 0.9-2 deg at 25 deg pitch; never before 0.5 deg.
TEST(PitchMonitor, FindsADriftingPitchReadingWithinTwoDegrees) {
    gg::PitchMonitor m;
    const float dt = 0.1f, theta = -0.40f;
    for (int j = 0; j < 1200; ++j) ASSERT_FALSE(m.check(theta, balanced_mass(theta, 0.0f), 0.0f, dt));
    ASSERT_TRUE(m.learned());
    float off = 0.0f;
    bool found = false;
    for (int j = 0; j < 100000 && !found; ++j) {
        off += 1e-4f * dt;
        found = m.check(theta + off, balanced_mass(theta, 0.0f), 0.0f, dt);
    }
    ASSERT_TRUE(found);
    EXPECT_GT(off, 0.5f * gg::params::pi / 180.0f);
    EXPECT_LT(off, 2.0f * gg::params::pi / 180.0f);
}
