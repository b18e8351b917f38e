#include "mission.hpp"

namespace gg {

const char* mode_name(Mode m) {
    switch (m) {
        case Mode::INIT: return "INIT";
        case Mode::DIVE: return "DIVE";
        case Mode::GLIDE_DOWN: return "GLIDE_DOWN";
        case Mode::PULLUP: return "PULLUP";
        case Mode::GLIDE_UP: return "GLIDE_UP";
        case Mode::PUSHOVER: return "PUSHOVER";
        case Mode::SURFACE: return "SURFACE";
        case Mode::ABORT: return "ABORT";
        case Mode::COMPLETE: return "COMPLETE";
    }
    return "?";
}

const char* reason_name(Reason r) {
    switch (r) {
        case Reason::NONE: return "none";
        case Reason::START: return "start";
        case Reason::SPEED_SETTLED: return "dive volume reached";
        case Reason::TARGET_DEPTH: return "target depth";
        case Reason::SCHEDULE_DONE: return "schedule done";
        case Reason::NEAR_SURFACE: return "near surface";
        case Reason::AT_SURFACE_FIX: return "surface fix";
        case Reason::SURFACE_TIMEOUT: return "no fix in time";
        case Reason::MISSION_DONE: return "mission done";
        case Reason::STALE_DEPTH: return "depth stale";
        case Reason::STALE_ATTITUDE: return "attitude stale";
        case Reason::STALE_ACTUATOR: return "actuator feedback stale";
        case Reason::INVALID_TABLE: return "invalid table";
        case Reason::STALL_GUARD: return "stall guard";
        case Reason::NO_CLIMB: return "climb makes no way";
    }
    return "?";
}

}  // namespace gg
