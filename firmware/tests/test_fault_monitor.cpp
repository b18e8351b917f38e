// The plausibility checks of fault_monitor.*: depth spikes, re-acquisition, frozen depth, jams.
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
        jam_stuck = jam_stuck || stuck.check(0.0f, cmd, t, 0.003f, 3.0f);
        jam_slow = jam_slow || slow.check(0.0025f * t, cmd, t, 0.003f, 3.0f);  // 0.25 cm/s: lags, moves
        if (t < 0.75f + 3.0f) { EXPECT_FALSE(jam_stuck) << t; }  // 3 mm off at 0.75 s, then 3 s
    }
    EXPECT_TRUE(jam_stuck);
    EXPECT_FALSE(jam_slow);
}
