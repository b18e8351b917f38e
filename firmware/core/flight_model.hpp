// The steady flight model the estimator trusts (as real gliders do): from measured pitch and
// known net weight, the steady glide that has that pitch. The drag polar it uses is the compiled
// vehicle's or the one identified in flight (flight_estimator.hpp): a Polar.
#pragma once

namespace gg {

// Drag polar C_D = C_D0 + K C_L^2 (2.46) with the two pitch landmarks of its steady family.
struct Polar {
    float C_D0;
    float K;
    float alpha_peak;         // rad: |theta| along the steady family is smallest here
    float alpha_pitch_limit;  // rad: the largest alpha where pitch still says where alpha is
    // The landmarks are searched once per polar (about 60 residual evaluations): call make() when
    // the identified C_D0 moves, never per step.
    static Polar make(float C_D0, float K);
    static const Polar& compiled();  // vehicles/slocum.toml's
    float C_D(float C_L) const { return C_D0 + K * C_L * C_L; }
};

struct SteadyState {
    float alpha;    // rad
    float gamma_r;  // rad
    float V_r;      // m/s
    bool ok;        // false: pitch outside the steady-glide family (e.g. nose up while heavy)
};

// Solves theta = gamma_r(alpha) + alpha (3.3, 3.6) for alpha, then V_r from (3.1)-(3.2).
// W_m > 0 heavy (dive), < 0 light (climb). Along the steady family |theta| is smallest at
// alpha_peak (about 0.11 rad for the Slocum file): each reachable pitch has a low-alpha and
// a high-alpha glide; `high_branch` picks the one beyond alpha_peak.
SteadyState steady_from_pitch(float theta, float W_m, bool high_branch = false, const Polar& p = Polar::compiled());
// The compiled polar's landmarks. alpha_pitch_limit: d theta / d alpha >= params::min_pitch_sensitivity
// (about 0.098 rad, C_L 0.315, for the Slocum file). Between it and alpha_peak C_L 0.31..0.35 all
// lie within 0.1 deg of pitch, so pitch-only control cannot hold one of them; the glides are capped here.
float alpha_peak();
float alpha_pitch_limit();

}  // namespace gg
