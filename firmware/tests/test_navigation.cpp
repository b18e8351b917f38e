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
    const gg::NavCommand c = nav.guide(v_h);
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
    gg::NavCommand c = nav.guide(0.3f);
    EXPECT_NEAR(c.cross_track, -300.0f, 1e-3f);
    EXPECT_NEAR(c.course, std::atan2(gg::params::nav_lookahead, -300.0f), 1e-3f);
    nav.fix(1700.0f, 0.0f, 20.0f);  // on the line, beyond the waypoint (and outside its radius)
    c = nav.guide(0.3f);
    EXPECT_NEAR(c.course, 3.0f * pi / 2, 1e-3f);  // back west, at it
    EXPECT_EQ(nav.reached(), 0);
}

// Waypoints are reached in order when the position comes within the capture radius; the next leg
// starts at the waypoint reached; after the last, the last course is held.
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
    EXPECT_EQ(nav.guide(0.3f).distance, std::hypot(0.0f, 900.0f));
    EXPECT_EQ(nav.reached(), 0);
    nav.fix(960.0f, 10.0f, 2.0f);
    gg::NavCommand c = nav.guide(0.3f);
    EXPECT_EQ(nav.reached(), 1);
    EXPECT_EQ(nav.waypoint(), 1);
    EXPECT_NEAR(c.cross_track, -40.0f, 1e-3f);  // 40 m west of a leg north from (1000, 0): left
    nav.fix(1000.0f, 980.0f, 3.0f);
    c = nav.guide(0.3f);
    EXPECT_TRUE(nav.done());
    const gg::NavCommand held = nav.guide(0.3f);
    EXPECT_EQ(held.heading, c.heading);
}

// Dead reckoning moves the estimate with the water and the current estimated so far; a fix that
// comes less than a second after the last one, or an implausible current, is no estimate.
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
    nav.fix(1e5f, 300.0f, 1100.0f);  // 1000 m/s: a bad fix
    EXPECT_EQ(nav.dac_count(), 1);
    EXPECT_NEAR(nav.dac_east(), 0.1f, 1e-4f);
}
