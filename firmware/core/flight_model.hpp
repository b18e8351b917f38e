// The steady flight model the estimator trusts (as real gliders do): from measured pitch and
// known net weight, the steady glide that has that pitch.
#pragma once

namespace gg {

struct SteadyState {
    float alpha;    // rad
    float gamma_r;  // rad
    float V_r;      // m/s
    bool ok;        // false: pitch outside the steady-glide family (e.g. nose up while heavy)
};

// Solves theta = gamma_r(alpha) + alpha (3.3, 3.6) for alpha, then V_r from (3.1)-(3.2).
// W_m > 0 heavy (dive), < 0 light (climb). Along the steady family |theta| is smallest at
// alpha_peak() (about 0.11 rad for the Slocum file): each reachable pitch has a low-alpha and
// a high-alpha glide; `high_branch` picks the one beyond alpha_peak.
SteadyState steady_from_pitch(float theta, float W_m, bool high_branch = false);
float alpha_peak();
// The largest alpha on the low branch where the pitch still says where alpha is: d theta / d alpha
// >= params::min_pitch_sensitivity (about 0.098 rad, C_L 0.315, for the Slocum file). Between it
// and alpha_peak C_L 0.31..0.35 all lie within 0.1 deg of pitch, so pitch-only control cannot
// hold one of them; the glides are capped here.
float alpha_pitch_limit();

}  // namespace gg
