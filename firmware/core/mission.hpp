// Mission configuration and the log of mode transitions (each with its reason). The defaults are
// the mission spec's default mission (interfaces/mission.toml -> generated/mission_spec.hpp).
#pragma once

#include <cstdint>

#include "navigation.hpp"
#include "types.hpp"

namespace gg {

struct Config {
    float dt = spec::dt;                                          // s, the fixed step
    float target_depth = spec::target_depth;                      // m, pull-up trigger
    float surface_depth = spec::surface_depth;                    // m, the climb ends here
    int dives = spec::dives;
    Guidance guidance = spec::guidance;
    bool surface_between_dives = spec::surface_between_dives;     // false: yo-yo with push-overs
    bool identify_polar = spec::identify_polar;                   // fly an identification leg (GuidanceLoop)
    float gps_sigma = spec::gps_sigma;                            // m, 1-sigma of a surface fix
    float surface_wait_max = spec::surface_wait_max;              // s without a fix before diving anyway
    float climb_check_period = spec::climb_check_period;          // s: a climb rises climb_check_rise
    float climb_check_rise = spec::climb_check_rise;              // m  in each period, or aborts
    // A waypoint mission (nav.count > 0): dive to target_depth, climb to depth_min and push over
    // until yos_per_surfacing pull-ups, then surface for a fix; `dives` caps the surfacings; the
    // mission is complete at the surfacing after the last waypoint.
    NavConfig nav{};
    float depth_min = spec::depth_min;                            // m, top of the yo band
    int yos_per_surfacing = spec::yos_per_surfacing;
    Priors priors{};                                              // the identification's start
};

struct Transition {
    float t;
    Mode from, to;
    Reason reason;
};

class TransitionLog {
public:
    static constexpr int capacity = 32;  // the newest `capacity` are kept
    void add(float t, Mode from, Mode to, Reason reason) {
        entries_[static_cast<unsigned>(count_) % capacity] = Transition{t, from, to, reason};
        ++count_;
    }
    int count() const { return count_; }
    // i-th transition ever (valid for count() - capacity <= i < count()).
    const Transition& at(int i) const { return entries_[static_cast<unsigned>(i) % capacity]; }
private:
    Transition entries_[capacity]{};
    int count_ = 0;
};

const char* mode_name(Mode m);
const char* reason_name(Reason r);
const char* refusal_text(Refusal r);

// Whether a mission may be flown: every number within the mission spec's range, the yo band not
// empty, the waypoint count within the list. ACCEPTED or the first rule it breaks. Both ways a
// mission reaches the firmware check it: the command line (host build) and the upload over the bus.
Refusal check_mission(const Config& c);

}  // namespace gg
