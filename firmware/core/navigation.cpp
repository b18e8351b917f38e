#include "navigation.hpp"

#include <cmath>

#include "clamp.hpp"
#include "params.hpp"

namespace gg {

namespace {
constexpr float dac_max = 3.0f;  // m/s: a larger depth-averaged current is a bad fix, not the ocean
float wrap_2pi(float a) { const float w = std::fmod(a, params::two_pi); return w < 0.0f ? w + params::two_pi : w; }
}  // namespace

void Navigator::dead_reckon(float v_h, float heading, float dt) {
    if (!std::isfinite(v_h) || !std::isfinite(heading)) return;
    const float de = v_h * std::sin(heading) * dt, dn = v_h * std::cos(heading) * dt;
    water_e_ += de;
    water_n_ += dn;
    east_ += de + dac_e_ * dt;
    north_ += dn + dac_n_ * dt;
}

void Navigator::fix(float east, float north, float t) {
    if (!std::isfinite(east) || !std::isfinite(north)) return;
    const float prev_fix_e = fix_e_, prev_fix_n = fix_n_;
    bool closed = false;  // this fix closed a dive with a DAC
    if (have_fix_ && dived_ && t > last_fix_t_ + params::nav_dac_min_time) {
        // The current over the dive: where the fix is against where the water alone took it.
        const float elapsed = t - last_fix_t_;
        const float e = (east - (fix_e_ + water_e_)) / elapsed, n = (north - (fix_n_ + water_n_)) / elapsed;
        if (std::isfinite(e) && std::isfinite(n) && std::hypot(e, n) < dac_max) {
            dac_e_ = e;
            dac_n_ = n;
            ++dac_count_;
            closed = true;
        }
    }
    dived_ = false;
    have_fix_ = true;
    last_fix_t_ = t;
    fix_e_ = east;
    fix_n_ = north;
    water_e_ = water_n_ = 0.0f;
    east_ = east;
    north_ = north;
    if (!leg_started_) start_leg();  // the first leg starts where the mission does
    // The last waypoint reached by dead reckoning, which the fix says was not: before the first DAC
    // a 0.2 m/s head current put the reckoning 800 m ahead in three yos. Where the vehicle was when
    // it counted the waypoint reached is known now: the water-relative track to that moment plus
    // the dive's current (the DAC just closed) over the time to it. Further than the capture
    // radius from the waypoint, the mission's last leg is flown again.
    if (active() && done() && captured_since_fix_ && closed) {
        const Waypoint& last = cfg_.waypoints[cfg_.count - 1];
        const float was_e = prev_fix_e + cap_water_e_ + dac_e_ * cap_elapsed_;
        const float was_n = prev_fix_n + cap_water_n_ + dac_n_ * cap_elapsed_;
        // The check's own error: the DAC's (over the time to the capture) and the fix's, 3 sigma.
        const float margin = 3.0f * (params::dac_model_sigma * cap_elapsed_ + spec::gps_sigma);
        if (std::hypot(last.east - was_e, last.north - was_n) > cfg_.capture_radius + margin) {
            active_ = cfg_.count - 1;
            const bool first = cfg_.count == 1;
            leg_e_ = first ? start_e_ : cfg_.waypoints[cfg_.count - 2].east;
            leg_n_ = first ? start_n_ : cfg_.waypoints[cfg_.count - 2].north;
            ++reopened_;
        }
    }
    captured_since_fix_ = false;
}

void Navigator::start_leg() {
    leg_e_ = start_e_ = east_;
    leg_n_ = start_n_ = north_;
    leg_started_ = true;
}

// Waypoints within the capture radius are reached, in order; the next leg starts at the one
// reached (the track it was meant to follow, not where the vehicle happened to be).
void Navigator::capture(float t) {
    while (!done()) {
        const Waypoint& w = cfg_.waypoints[active_];
        if (std::hypot(w.east - east_, w.north - north_) > cfg_.capture_radius) break;
        leg_e_ = w.east;
        leg_n_ = w.north;
        ++active_;
        if (done() && have_fix_) {  // the last one: where, on the water-relative track, for the next fix to check
            cap_water_e_ = water_e_;
            cap_water_n_ = water_n_;
            cap_elapsed_ = t - last_fix_t_;
            captured_since_fix_ = true;
        }
    }
}

NavCommand Navigator::guide(float v_h, float t) {
    NavCommand c = last_;
    if (!active()) return c;
    if (done()) return c;  // the last course is held to the surfacing, which comes at once (on_glide_down)
    if (!leg_started_) start_leg();
    capture(t);
    const Waypoint& w = cfg_.waypoints[waypoint()];
    const float le = w.east - leg_e_, ln = w.north - leg_n_;
    const float leg = std::hypot(le, ln);
    const float pe = east_ - leg_e_, pn = north_ - leg_n_;
    c.distance = std::hypot(w.east - east_, w.north - north_);
    // Line of sight: the course points at the spot nav_lookahead ahead of the vehicle's projection
    // on the leg, never beyond the waypoint itself. Far off the leg it heads back at a steep angle;
    // on it, along it; near (or past) the end, at the waypoint (an infinite line would carry a
    // vehicle that rejoins it beyond the waypoint away from it for good).
    float aim_e = w.east, aim_n = w.north;
    if (leg > 1.0f && !done() && !cfg_.straight) {
        const float ue = le / leg, un = ln / leg;
        c.cross_track = pe * un - pn * ue;  // right of the leg > 0
        const float along = pe * ue + pn * un;
        const float ahead = along + params::nav_lookahead;
        if (ahead < leg) {
            aim_e = leg_e_ + ahead * ue;
            aim_n = leg_n_ + ahead * un;
        }
    }
    c.course = wrap_2pi(std::atan2(aim_e - east_, aim_n - north_));
    // Crab (seed 3.4): the current's component across the course is cancelled by pointing into it,
    // v_h sin(heading - course) + c_right = 0.
    const float sc = std::sin(c.course), cc = std::cos(c.course);
    const float c_right = dac_e_ * cc - dac_n_ * sc;
    c.along_current = dac_e_ * sc + dac_n_ * cc;
    float crab = 0.0f;
    if (v_h > params::nav_min_speed && !cfg_.straight) crab = -std::asin(clampf(c_right / v_h, -1.0f, 1.0f));
    crab = clampf(crab, -params::nav_crab_max, params::nav_crab_max);
    c.heading = wrap_2pi(c.course + crab);
    // The cross component's cost (seed 3.4: crabbing "loses effective forward ground speed"): of
    // the speed through the water V_h, s = sqrt(V_h^2 - c_right^2) goes along the course, so the
    // range per depth is (s + a) / V_z, a the along-course current. On the polar it is stationary
    // where the tangent of the table's problem, max (V_h + u) / V_z, is for
    //   u = (s + a) s / V_h - V_h,
    // so the table's optimum at that u is the exact one (a fixed point in V_h, the glide's own;
    // checked against the direct optimum in tests/host_tools/test_polar.py). Without a cross
    // component u = a; beyond V_h = |c_right| no course is made good and u = a - V_h asks for speed.
    c.tangent_current = c.along_current;
    if (v_h > params::nav_min_speed && !cfg_.straight) {
        const float s = std::sqrt(std::fmax(v_h * v_h - c_right * c_right, 0.0f));
        c.tangent_current = (s + c.along_current) * s / v_h - v_h;
    }
    last_ = c;
    return c;
}

}  // namespace gg
