// The one stall guard of the glides and the pull-up: beyond its |alpha| limit the pitch command
// gains a push toward smaller |alpha|, k_guard per radian of excess.
#pragma once

#include <cmath>
#include <cstdint>

#include "params.hpp"
#include "types.hpp"

namespace gg {

// Pitch-acceleration correction (rad/s^2) for an estimated alpha; sets FLAG_STALL_GUARD when active.
inline float stall_guard(float alpha_est, float alpha_limit, std::uint16_t& flags) {
    const float excess = std::fabs(alpha_est) - alpha_limit;
    if (!(excess > 0.0f)) return 0.0f;
    flags = static_cast<std::uint16_t>(flags | FLAG_STALL_GUARD);
    return -(alpha_est > 0.0f ? 1.0f : -1.0f) * params::k_guard * excess;
}

}  // namespace gg
