// The navigator (navigation.*): the crab angle into a cross-current (seed 3.4), the line-of-sight
// course, waypoint capture in order, and the depth-averaged current from a fix against dead reckoning.
#include <cmath>
#include <gtest/gtest.h>

#include "navigation.hpp"
#include "params.hpp"

namespace {
constexpr float pi = gg::params::pi;
float wrap(float a) { return std::remainder(a, 2.0f * pi); }

gg::Navigator leg_east(float length = 1500.0f) {  // one leg from the origin, east
    gg::NavConfig cfg;
    cfg.waypoints[0] = {length, 0.0f};
    cfg.count = 1;
    gg::Navigator nav;
    nav.configure(cfg);
    nav.fix(0.0f, 0.0f, 0.0f);
    return nav;
}
}  // namespace

// On the leg with the current known, the heading points into the cross-current by asin(c / v_h)
// and the velocity over ground then lies along the leg (its cross component cancels).
TEST(Navigator, CrabsIntoTheCrossCurrentSoTheGroundTrackIsTheLeg) {
    gg::Navigator nav = leg_east();
    // a dive in a 0.15 m/s north current: the fix after 1000 s is 150 m north of the water's track
    nav.submerged();
    nav.dead_reckon(0.0f, pi / 2, 1.0f);
    nav.fix(0.0f, 150.0f, 1000.0f);
    ASSERT_EQ(nav.dac_count(), 1);
    EXPECT_NEAR(nav.dac_north(), 0.15f, 1e-4f);
    EXPECT_NEAR(nav.dac_east(), 0.0f, 1e-4f);
    nav.fix(0.0f, 0.0f, 1001.0f);  // back on the leg (a fix resets the position, no new dive)
    const float v_h = 0.3f;
    const gg::NavCommand c = nav.guide(v_h, 0.0f);
    EXPECT_NEAR(c.course, pi / 2, 0.01f);
    EXPECT_NEAR(wrap(c.heading - c.course), std::asin(0.15f / v_h), 1e-3f);  // south of east: into the current
    const float ground_north = v_h * std::cos(c.heading) + 0.15f;
    EXPECT_NEAR(ground_north, 0.0f, 1e-3f);
    EXPECT_NEAR(c.along_current, 0.0f, 1e-4f);
}

// Off the leg, the course points at the spot nav_lookahead ahead on it; past the end of the leg,
// at the waypoint (an infinite line would lead away from it).
TEST(Navigator, LineOfSightReturnsToTheLegAndNeverOvershootsTheWaypoint) {
    gg::Navigator nav = leg_east();
    nav.fix(500.0f, 300.0f, 10.0f);  // 300 m left (north) of the leg
    gg::NavCommand c = nav.guide(0.3f, 0.0f);
    EXPECT_NEAR(c.cross_track, -300.0f, 1e-3f);
    EXPECT_NEAR(c.course, std::atan2(gg::params::nav_lookahead, -300.0f), 1e-3f);
    nav.fix(1700.0f, 0.0f, 20.0f);  // on the line, beyond the waypoint (and outside its radius)
    c = nav.guide(0.3f, 0.0f);
    EXPECT_NEAR(c.course, 3.0f * pi / 2, 1e-3f);  // back west, at it
    EXPECT_EQ(nav.reached(), 0);
}

// Waypoints are reached in order when the position comes within the capture radius; the next leg
// starts at the waypoint reached; after the last, the last course is held (to the surfacing).
TEST(Navigator, CapturesWaypointsInOrderAndHoldsTheLastCourse) {
    gg::NavConfig cfg;
    cfg.waypoints[0] = {1000.0f, 0.0f};
    cfg.waypoints[1] = {1000.0f, 1000.0f};
    cfg.count = 2;
    cfg.capture_radius = 50.0f;
    gg::Navigator nav;
    nav.configure(cfg);
    nav.fix(0.0f, 0.0f, 0.0f);
    nav.fix(1000.0f, 900.0f, 1.0f);  // near the second, but the first is not reached yet
    EXPECT_EQ(nav.guide(0.3f, 0.0f).distance, std::hypot(0.0f, 900.0f));
    EXPECT_EQ(nav.reached(), 0);
    nav.fix(960.0f, 10.0f, 2.0f);
    gg::NavCommand c = nav.guide(0.3f, 0.0f);
    EXPECT_EQ(nav.reached(), 1);
    EXPECT_EQ(nav.waypoint(), 1);
    EXPECT_NEAR(c.cross_track, -40.0f, 1e-3f);  // 40 m west of a leg north from (1000, 0): left
    nav.fix(1000.0f, 980.0f, 3.0f);
    c = nav.guide(0.3f, 0.0f);
    EXPECT_TRUE(nav.done());
    nav.fix(1000.0f, 1030.0f, 4.0f);  // past it (within the radius): the last course is held
    const gg::NavCommand held = nav.guide(0.3f, 0.0f);
    EXPECT_EQ(held.heading, c.heading);
    EXPECT_TRUE(nav.done());
}

// Dead reckoning moves the estimate with the water and the current estimated so far; a dive shorter
// than nav_dac_min_time, or an implausible current, is no estimate.
TEST(Navigator, DeadReckonsWithTheWaterAndTheEstimatedCurrentAndRejectsBadFixes) {
    gg::Navigator nav = leg_east();
    nav.submerged();
    for (int i = 0; i < 1000; ++i) nav.dead_reckon(0.3f, 0.0f, 1.0f);  // north at 0.3 m/s for 1000 s
    EXPECT_NEAR(nav.north(), 300.0f, 0.1f);
    nav.fix(100.0f, 300.0f, 1000.0f);  // 100 m east of the reckoning: 0.1 m/s east
    EXPECT_NEAR(nav.dac_east(), 0.1f, 1e-4f);
    nav.submerged();
    for (int i = 0; i < 100; ++i) nav.dead_reckon(0.0f, 0.0f, 1.0f);
    EXPECT_NEAR(nav.east(), 110.0f, 0.01f);  // the current estimate carries it
    nav.fix(200.0f, 300.0f, 1100.0f);  // a 100 s dive: shorter than nav_dac_min_time, no estimate
    EXPECT_EQ(nav.dac_count(), 1);
    EXPECT_NEAR(nav.dac_east(), 0.1f, 1e-4f);
    nav.submerged();
    for (int i = 0; i < 1000; ++i) nav.dead_reckon(0.0f, 0.0f, 1.0f);
    nav.fix(1e6f, 300.0f, 2100.0f);  // 1000 m/s: a bad fix
    EXPECT_EQ(nav.dac_count(), 1);
    EXPECT_NEAR(nav.dac_east(), 0.1f, 1e-4f);
}

// The last waypoint reached by dead reckoning is checked at the next fix, with the DAC that fix
// closes: where the vehicle was when it counted the waypoint reached. Reckoned 1200 m east in a
// dive whose head current (unknown yet) took 600 m back: the capture was wrong, the last leg is
// flown again. A vehicle that did pass within the radius and drifted on is done.
TEST(Navigator, AFixTakesBackAWrongCaptureOfTheLastWaypointOnly) {
    auto dive_east = [](gg::Navigator& nav, float speed, float seconds) {
        for (int i = 0; i < static_cast<int>(seconds); ++i) {
            nav.dead_reckon(speed, pi / 2, 1.0f);
            nav.guide(speed, static_cast<float>(i + 1));
        }
    };
    {
        gg::Navigator nav = leg_east(1200.0f);
        nav.submerged();
        dive_east(nav, 0.4f, 3000.0f);  // 1200 m by the water, no DAC yet: reached at t = 2875 s
        ASSERT_TRUE(nav.done());
        nav.fix(600.0f, 0.0f, 3000.0f);  // a 0.2 m/s head current: the capture was 575 m short
        EXPECT_NEAR(nav.dac_east(), -0.2f, 1e-4f);
        EXPECT_FALSE(nav.done());
        EXPECT_EQ(nav.reopened(), 1);
        const gg::NavCommand c = nav.guide(0.4f, 3001.0f);
        EXPECT_NEAR(c.course, pi / 2, 0.01f);  // east again, on the leg from the start
        EXPECT_NEAR(c.distance, 600.0f, 1e-2f);
    }
    {
        gg::Navigator nav = leg_east(1200.0f);
        nav.submerged();
        dive_east(nav, 0.4f, 3200.0f);  // reached at 2875 s (1150 m), on to 1280 m
        ASSERT_TRUE(nav.done());
        nav.fix(1300.0f, 0.0f, 3200.0f);  // 20 m more than reckoned: it was within 50 m of the waypoint
        EXPECT_TRUE(nav.done());
        EXPECT_EQ(nav.reopened(), 0);
    }
}

// The cross component's cost: leg east, 0.15 m/s north (across) at V_h = 0.345 m/s (the range
// optimum's, tests/host_tools/test_polar.py): the equivalent along-track current is
// (s + a) s / V_h - V_h with s = sqrt(V_h^2 - c^2), -0.0652 m/s; with no cross component it is the
// along-track current itself; heading straight at the waypoint (no crab) counts no cost.
TEST(Navigator, ACrossCurrentCostsLikeAHeadCurrentInThePolarTangent) {
    gg::Navigator nav = leg_east();
    nav.submerged();
    nav.fix(0.0f, 150.0f, 1000.0f);  // DAC 0.15 m/s north
    nav.fix(0.0f, 0.0f, 1001.0f);
    const float v_h = 0.345f, s = std::sqrt(v_h * v_h - 0.15f * 0.15f);
    const gg::NavCommand c = nav.guide(v_h, 1001.0f);
    EXPECT_NEAR(c.along_current, 0.0f, 1e-4f);
    EXPECT_NEAR(c.tangent_current, s * s / v_h - v_h, 1e-4f);
    EXPECT_NEAR(c.tangent_current, -0.0652f, 5e-4f);

    gg::NavConfig straight;
    straight.waypoints[0] = {1500.0f, 0.0f};
    straight.count = 1;
    straight.straight = true;
    gg::Navigator base;
    base.configure(straight);
    base.fix(0.0f, 0.0f, 0.0f);
    base.submerged();
    base.fix(0.0f, 150.0f, 1000.0f);
    EXPECT_EQ(base.guide(v_h, 1000.0f).tangent_current, base.guide(v_h, 1000.0f).along_current);
}
