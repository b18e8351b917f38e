// The glide's pitch reference: where the pitch loop is asked to be, slewed toward the target
// glide's pitch.
//
// Raising the nose in a dive (lowering it in a climb) is slew-limited to theta_ref_rate: the
// (L/D)max pitch is next to the maximum of theta(alpha) on the steady family, so a step toward it
// can overshoot onto the high-alpha glide with the same pitch; a slow reference follows the low
// branch. Steepening moves away from that branch: unlimited, except on a dive that left the
// surface from rest, where a +25 -> -40 deg step overshoots to -50 deg (measured) and
// theta_steepen_rate (about what the 0.4 cm/s mass servo follows) applies.
#pragma once

namespace gg {

class PitchReference {
public:
    void reset(float theta) { theta_ref_ = theta; }  // the reference starts where the vehicle is
    // Moves toward goal (rad) over dt; returns the new reference.
    float follow(float goal, bool climb, bool steep_start, float dt);
    float value() const { return theta_ref_; }
private:
    float theta_ref_ = 0.0f;
};

}  // namespace gg
