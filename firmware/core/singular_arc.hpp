// Pitch control on the singular arc (chapter 5): U_q = U_q,sing(reference) + k_theta e + k_i int(e)
// - k_q q, saturated at the moving-mass limits recomputed from the measured pitch (5.41), with
// anti-windup.
//
// Why the law is evaluated along the reference glide and not at the measured state: as a
// feedback on measured states U_q,sing is destabilising (the arc is unstable, eigenvalues
// +-0.152 +- 0.105i; ERRATA), and with sensor noise and model mismatch it drove a +-3 deg pitch
// limit cycle (~40 s period) in the SIL that cost 1.3 m of a 107 m dive. Along the reference it
// is the exact singular-arc control that holds the target glide (in still water and in
// currents), and the PD+I terms stabilise around it: 99.8 % of the offline optimum in the SIL.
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
    // Returns U_q (rad/s^2) within the limits reachable at s.theta; law_state is where U_q,sing is
    // evaluated (the reference glide); sets flags.
    float step(const PitchState& s, const PitchState& law_state, float theta_target, float alpha_target, float W_m,
               float u_c, float w_c, float dt, std::uint16_t& flags);
    // The feed-forward alone: U_q,sing at s, or the trim (5.37) where the law does not apply.
    static float feedforward(const PitchState& s, float alpha_target, float W_m, float u_c, float w_c,
                             std::uint16_t& flags);
    void reset() { integral_ = 0.0f; }
    float integral() const { return integral_; }
    // The mass trim the commands are moved by (the limits follow it), and the integral's share of
    // U_q moved by dU (rad/s^2): when the trim starts to be flown, the integral that held it gives
    // it back, so that the pitch does not see the step.
    void set_mass_trim(float trim) { mass_trim_ = trim; }
    void shift_integral(float dU);
private:
    float integral_ = 0.0f;
    float mass_trim_ = 0.0f;
};

}  // namespace gg
