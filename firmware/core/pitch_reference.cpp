#include "pitch_reference.hpp"

#include <cmath>

#include "params.hpp"

namespace gg {

float PitchReference::follow(float goal, bool climb, bool steep_start, float dt) {
    const float d = goal - theta_ref_;
    const bool toward_flat = climb ? d < 0.0f : d > 0.0f;
    if (toward_flat || steep_start) {
        // Far from a flatter goal (a tail current's or an updraft's glide entered under way, from
        // the seed's start 25 deg steeper than its glide) the reference moves at the servo's pace;
        // the slow rate is for the last theta_ref_near, where the overshoot onto the high-alpha
        // glide is. A dive that left the surface from rest has no speed to trade for it: flattened
        // at the servo's pace after its steep start, it stalled and flew backwards (measured).
        const bool fast = !steep_start && std::fabs(d) > params::theta_ref_near;
        const float flat_rate = fast ? params::theta_ref_fast_rate : params::theta_ref_rate;
        const float max_move = (toward_flat ? flat_rate : params::theta_steepen_rate) * dt;
        theta_ref_ += d < -max_move ? -max_move : (d > max_move ? max_move : d);
    } else {
        theta_ref_ = goal;
    }
    return theta_ref_;
}

}  // namespace gg
