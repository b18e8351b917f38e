#include "mission.hpp"

#include <cmath>

namespace gg {

const char* mode_name(Mode m) {
    const auto i = static_cast<unsigned>(m);
    return i < static_cast<unsigned>(mode_count) ? spec::mode_names[i] : "?";
}

const char* reason_name(Reason r) {
    const auto i = static_cast<unsigned>(r);
    return i < static_cast<unsigned>(reason_count) ? spec::reason_texts[i] : "?";
}

const char* refusal_text(Refusal r) {
    const auto i = static_cast<unsigned>(r);
    return i < static_cast<unsigned>(refusal_count) ? spec::refusal_texts[i] : "?";
}

namespace {
// false for NaN. A bound is met to float rounding (1e-6 of it): a value decoded from the wire is the
// raw integer times the LSB in float, and 1000 x 1e-7 m^3 is 1.00000005e-4 against the spec's 1e-4.
bool within(float x, float lo, float hi) {
    return x >= lo - 1e-6f * std::fabs(lo) && x <= hi + 1e-6f * std::fabs(hi);
}
}  // namespace

Refusal check_mission(const Config& c) {
    if (c.nav.count < 0 || c.nav.count > NavConfig::max_waypoints) return Refusal::WAYPOINT_COUNT;
    if (!within(c.target_depth, spec::target_depth_min, spec::target_depth_max) ||
        c.dives < spec::dives_min || c.dives > spec::dives_max ||
        (c.guidance != Guidance::OPTIMAL && c.guidance != Guidance::LDMAX))
        return Refusal::OUT_OF_RANGE;
    const Priors& p = c.priors;
    if (!within(p.drag, spec::prior_drag_min, spec::prior_drag_max) ||
        !within(p.drag_sigma, spec::prior_drag_sigma_min, spec::prior_drag_sigma_max) ||
        !within(p.ballast, spec::prior_ballast_min, spec::prior_ballast_max) ||
        !within(p.ballast_sigma, spec::prior_ballast_sigma_min, spec::prior_ballast_sigma_max) ||
        !within(p.K, spec::prior_K_min, spec::prior_K_max) || !within(p.K_sigma, spec::prior_K_sigma_min, spec::prior_K_sigma_max) ||
        !within(p.lift, spec::prior_lift_min, spec::prior_lift_max) ||
        !within(p.lift_sigma, spec::prior_lift_sigma_min, spec::prior_lift_sigma_max))
        return Refusal::OUT_OF_RANGE;
    if (c.nav.count == 0) return Refusal::ACCEPTED;  // the rest is the waypoint mission's
    if (!within(c.depth_min, spec::depth_min_min, spec::depth_min_max) ||
        !within(c.nav.capture_radius, spec::capture_radius_min, spec::capture_radius_max) ||
        c.yos_per_surfacing < spec::yos_per_surfacing_min || c.yos_per_surfacing > spec::yos_per_surfacing_max)
        return Refusal::OUT_OF_RANGE;
    for (int i = 0; i < c.nav.count; ++i)
        if (!std::isfinite(c.nav.waypoints[i].east) || !std::isfinite(c.nav.waypoints[i].north)) return Refusal::OUT_OF_RANGE;
    if (c.depth_min <= c.surface_depth || c.depth_min >= c.target_depth) return Refusal::DEPTH_BAND;
    return Refusal::ACCEPTED;
}

}  // namespace gg
