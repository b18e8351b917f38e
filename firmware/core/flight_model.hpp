// The steady flight model the estimator trusts (as real gliders do): from measured pitch and
// known net weight, the steady glide that has that pitch. The drag polar it uses is the compiled
// vehicle's or the one identified in flight (flight_estimator.hpp): a Polar.
#pragma once

#include <cmath>

#include "../generated/vehicle_params.hpp"

namespace gg {

// Drag polar C_D = C_D0 + K C_L^2 (2.46) with the two pitch landmarks of its steady family.
struct Polar {
    float C_D0;
    float K;
    float alpha_peak;         // rad: |theta| along the steady family is smallest here
    float alpha_pitch_limit;  // rad: the largest alpha where pitch still says where alpha is
    // C_L_alpha as a fraction of the file's (2.45): 1 unless identified (polar_fit.hpp). The glide is
    // chosen and held in C_L (the sink rate says C_L, the optimum and the stall are at a C_L); the lift
    // scale says which pitch and which alpha that C_L is.
    float lift_scale = 1.0f;
    // The landmarks are searched once per polar (about 130 residual evaluations, 23,000
    // instructions on the M4F): in the loop a PolarBuilder spreads them over steps.
    static Polar make(float C_D0, float K, float lift_scale = 1.0f);
    static const Polar& compiled();  // vehicles/slocum.toml's
    float C_D(float C_L) const { return C_D0 + K * C_L * C_L; }                               // (2.46)
    float C_L_of(float alpha) const { return generated::vehicle::C_L_alpha * lift_scale * alpha; }  // (2.45)
    float alpha_of(float C_L) const { return C_L / (generated::vehicle::C_L_alpha * lift_scale); }
    bool is_compiled() const { return C_D0 == generated::vehicle::C_D0 && K == generated::vehicle::K && lift_scale == 1.0f; }
};

// Builds a Polar a bounded number of residual evaluations at a time: golden-section search for
// alpha_peak, then bisection for alpha_pitch_limit, each stopping once its bracket no longer
// moves in float (the result is the full search's, bit for bit).
class PolarBuilder {
public:
    void start(float C_D0, float K, float lift_scale = 1.0f);
    void cancel() { phase_ = Phase::IDLE; }
    bool busy() const { return phase_ == Phase::PEAK || phase_ == Phase::LIMIT; }
    // At most `budget` evaluations (2 per iteration); true once the polar is complete.
    bool advance(int budget);
    const Polar& result() const { return p_; }
private:
    enum class Phase { IDLE, PEAK, LIMIT, DONE };
    Phase phase_ = Phase::IDLE;
    Polar p_{};
    float a_ = 0.0f, b_ = 0.0f;
};

// The steady glide's speed through the water at net weight |W_m| where |(C_L, C_D)| = norm
// (3.1)-(3.2): the one place the relation is written (glide targets, the pitch's glide, the sink's).
inline float steady_speed(float norm, float W_m_abs) { return std::sqrt(W_m_abs / (generated::vehicle::R_m * norm)); }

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
// lie within 0.1 deg of pitch, so pitch-only control cannot hold one of them: the glides are capped
// here unless their alpha is held from the sink rate (alpha_hold.hpp).
float alpha_peak();
float alpha_pitch_limit();
// The dive pitch of the steady glide at |alpha| on p: theta = alpha + gamma_r, gamma_r = -atan(C_D / C_L)
// (3.3, 3.6); a climb's is its negative.
float steady_pitch(float alpha_abs, const Polar& p);

}  // namespace gg
