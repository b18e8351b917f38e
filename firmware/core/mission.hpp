// Mission configuration and the log of mode transitions (each with its reason).
#pragma once

#include <cstdint>

#include "types.hpp"

namespace gg {

struct Config {
    float dt = 0.1f;                    // s, the fixed step (10 Hz pitch loop)
    float target_depth = 100.0f;        // m, pull-up trigger
    float surface_depth = 1.0f;         // m, the climb ends here
    int dives = 1;
    Guidance guidance = Guidance::OPTIMAL;
    bool surface_between_dives = true;  // false: yo-yo with a push-over at surface_depth
    float gps_sigma = 3.0f;             // m, 1-sigma of a surface fix
    float surface_wait_max = 120.0f;    // s without a fix before diving anyway
    // A climb must rise climb_check_rise in every climb_check_period, or the vehicle aborts: a
    // downdraft stronger than the climb rate (0.2 m/s against the Slocum's 0.12 m/s at full
    // buoyancy, SIL) would otherwise carry it down past its depth rating while it "climbs".
    float climb_check_period = 60.0f;   // s
    float climb_check_rise = 1.0f;      // m (a normal climb rises about 10 m in 60 s)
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

}  // namespace gg
