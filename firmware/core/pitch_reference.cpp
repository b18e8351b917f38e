#include "pitch_reference.hpp"

#include "params.hpp"

namespace gg {

float PitchReference::follow(float goal, bool climb, bool steep_start, float dt) {
    const float d = goal - theta_ref_;
    const bool toward_flat = climb ? d < 0.0f : d > 0.0f;
    if (toward_flat || steep_start) {
        const float max_move = (toward_flat ? params::theta_ref_rate : params::theta_steepen_rate) * dt;
        theta_ref_ += d < -max_move ? -max_move : (d > max_move ? max_move : d);
    } else {
        theta_ref_ = goal;
    }
    return theta_ref_;
}

}  // namespace gg
