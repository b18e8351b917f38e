// Waypoint navigation in the horizontal plane (issue 12): the vehicle's position by dead reckoning
// between GPS fixes, the depth-averaged current (DAC) from each surfacing's fix against that dead
// reckoning, and the heading to fly along the leg to the active waypoint: a line-of-sight course
// back onto the leg, and the crab angle that makes it good in the cross-current (seed 3.4: the
// heading points into the current so that the velocity over ground lies along the course).
// Angles are headings from north, clockwise (east = pi/2); positions east and north of the origin.
// Fixed size, no heap.
#pragma once

#include "../generated/mission_spec.hpp"  // gg::spec, gg::params

namespace gg {

struct Waypoint {
    float east = 0.0f, north = 0.0f;  // m
};

struct NavConfig {
    static constexpr int max_waypoints = params::max_waypoints;
    Waypoint waypoints[max_waypoints]{};
    int count = 0;             // 0: no waypoint mission (the vertical plane only)
    float capture_radius = spec::capture_radius;  // m
    bool straight = spec::steering == Steering::STRAIGHT;  // the baseline a pilot flies without a current estimate: head straight
                               // at the waypoint, no leg and no crab (the current sweeps the track)
};

struct NavCommand {
    float heading = 0.0f;       // rad, the heading to fly (the crab included)
    float course = 0.0f;        // rad, the course over ground to make good
    float cross_track = 0.0f;   // m, right of the leg > 0
    float along_current = 0.0f; // m/s, the DAC's component along the course
    float tangent_current = 0.0f;  // m/s, the along-track current whose polar tangent is the range optimum
                                   // with the cross component's cost (the crab) counted: see guide()
    float distance = 0.0f;      // m, to the active waypoint
};

class Navigator {
public:
    void configure(const NavConfig& cfg) { cfg_ = cfg; }
    bool active() const { return cfg_.count > 0; }
    bool done() const { return active_ >= cfg_.count; }
    int waypoint() const { return active_ < cfg_.count ? active_ : cfg_.count - 1; }
    int reached() const { return active_; }

    // Dead reckoning under water: horizontal speed through the water along the measured heading,
    // plus the DAC estimated so far.
    void dead_reckon(float v_h, float heading, float dt);
    // A GPS fix (east, north) at time t. The first fix after a dive closes it: the DAC is the fix's
    // offset from the water-relative dead reckoning over the time since the last fix before the dive
    // (DAC = (fix - reckoned) / elapsed). Every fix resets the position to itself. When dead
    // reckoning reached the last waypoint during the dive the fix closes, and the dive's DAC says
    // the vehicle was not within the capture radius then (3 sigma of the check's error beyond it),
    // the mission goes back to its last leg.
    void fix(float east, float north, float t);
    void submerged() { dived_ = true; }  // under water: the next fix closes a dive

    // The heading to fly from the current position, and the waypoint capture (an active waypoint
    // within capture_radius is reached; the next leg starts from it). v_h: the horizontal speed
    // through the water (the crab needs it); t: the time (s, the fixes' clock).
    NavCommand guide(float v_h, float t);

    float east() const { return east_; }
    float north() const { return north_; }
    float dac_east() const { return dac_e_; }
    float dac_north() const { return dac_n_; }
    int dac_count() const { return dac_count_; }
    int reopened() const { return reopened_; }  // times a fix took back the last waypoint's capture

private:
    void capture(float t);  // reach the waypoints within the capture radius, in order
    void start_leg();       // the first leg, from where the vehicle is
    NavConfig cfg_{};
    NavCommand last_{};
    int active_ = 0;
    float east_ = 0.0f, north_ = 0.0f;          // m, position estimate
    float water_e_ = 0.0f, water_n_ = 0.0f;     // m, water-relative reckoning since the last fix
    float fix_e_ = 0.0f, fix_n_ = 0.0f;         // m, the last fix
    float leg_e_ = 0.0f, leg_n_ = 0.0f;         // m, where the active leg starts
    float start_e_ = 0.0f, start_n_ = 0.0f;     // m, where the first leg started
    float cap_water_e_ = 0.0f, cap_water_n_ = 0.0f, cap_elapsed_ = 0.0f;  // the last capture on the water track
    bool captured_since_fix_ = false;
    float dac_e_ = 0.0f, dac_n_ = 0.0f;         // m/s
    int dac_count_ = 0, reopened_ = 0;
    float last_fix_t_ = 0.0f;
    bool have_fix_ = false, dived_ = false, leg_started_ = false;
};

}  // namespace gg
