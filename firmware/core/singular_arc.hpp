// Pitch control on the singular arc (chapter 5): the generated U_q,sing state feedback as
// feed-forward, plus stabilising feedback (the pure law leaves the glide within seconds),
// saturated at the moving-mass limits recomputed from the current pitch, with anti-windup.
#pragma once

#include <cstdint>

namespace gg {

struct PitchState {
    float V_r;      // m/s, flow-relative speed (estimated)
    float gamma_r;  // rad, flow-relative glide angle (estimated)
    float theta;    // rad, measured
    float q;        // rad/s, measured
};

class PitchController {
public:
    // Returns U_q (rad/s^2) within the limits reachable at state.theta; sets flags.
    float step(const PitchState& s, float theta_target, float alpha_target, float W_m,
               float u_c, float w_c, float dt, std::uint16_t& flags);
    // Feed-forward only (used by the pull-up, which brings its own mass schedule).
    static float feedforward(const PitchState& s, float alpha_target, float W_m, float u_c, float w_c,
                             std::uint16_t& flags);
    void reset() { integral_ = 0.0f; }
    float integral() const { return integral_; }
private:
    float integral_ = 0.0f;
};

}  // namespace gg
