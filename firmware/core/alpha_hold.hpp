// Holding alpha where pitch cannot pin it: near the top of theta(alpha) (tail currents, updrafts).
//
// There the steady glides of C_L 0.315 to 0.45 all lie within 0.4 deg of pitch (flight_model.hpp),
// and beyond the top (alpha_peak) the glide flown at a held pitch, or a held mass position, is a
// saddle: 0.005 rad of alpha too much stalls in 200 s, too little falls back to the low branch
// (the SIL plant, measured). The sink rate through the water does pin alpha: along the steady
// family (3.1)-(3.3) it is V_r sin|gamma_r| = sqrt(W_m / (R_m n)) C_D / n, n = |(C_L, C_D)|,
// falling monotonically from 0.13 m/s at C_L 0.315 to 0.117 m/s at 0.525 (the Slocum file). With
// the vertical current known (learnt where pitch pins alpha, then held), the depth rate gives it,
// and a PI offset of the pitch reference holds the target: alpha too high, the nose goes down (it
// regains speed), which is both the immediate and, with the proportional gain above the steady
// family's |d theta / d alpha|, the steady-state way back.
#pragma once

#include <Eigen/Core>

#include "flight_model.hpp"

namespace gg {

// The steady glide's sink rate through the water, m/s (> 0), at |alpha| and net weight |W_m|.
float steady_sink(float alpha_abs, float W_m_abs, const Polar& p);
// |alpha| of the steady glide sinking (rising, in a climb) at sink_abs m/s through the water, by
// bisection from 0 to alpha_hold_read_max, beyond stall (so that the stall guard can see a stall)
// (the steady sink of the seed's polar falls monotonically to 0.4 rad and beyond); clamped there.
float alpha_from_sink(float sink_abs, float W_m_abs, const Polar& p);
// The held glide's pitch model at |alpha| (GuidanceLoop::update_from_held_pitch): the steady dive
// pitch (3.3), its slope d theta / d alpha along the family, and d theta / d C_D0 of the steady dive
// that sinks at a fixed rate through the water, i.e. how the pitch a held glide needs moves with the
// drag. Near the top of theta(alpha) that is the pitch's own sensitivity, -cos^2(gamma_r) / C_L
// (about -2.6 rad per unit C_D0 at C_L 0.32), where the depth rate's at a fixed pitch is unbounded.
struct HeldPitch {
    float theta;              // rad, dive convention
    float slope;              // d theta / d alpha
    float drag_sensitivity;   // d theta / d C_D0 at a fixed sink rate
};
HeldPitch held_pitch(float alpha_abs, float W_m_abs, const Polar& p);

// The posterior sigma (rad) of the true |alpha| of a glide read at alpha_abs from its sink rate on p,
// given the covariance `cov` of p's (C_D0, K, C_L_alpha) as fractions of the file's (a polar fit's):
// at a fixed sink rate d alpha / d c = -(d s / d c) / (d s / d alpha) for each coefficient c, and
// sigma^2 = g^T cov g. Near the minimum sink (C_L = sqrt(3 C_D0 / K) at small glide angles) d s /
// d alpha vanishes and the sink rate stops saying alpha: there this sigma grows without bound.
float held_alpha_sigma(float alpha_abs, float W_m_abs, const Polar& p, const Eigen::Matrix3f& cov);

class AlphaHold {
public:
    void reset() { integral_ = 0.0f; started_ = false; }
    // The pitch offset (rad) to add to the target glide's pitch: dive convention, + nose up; a
    // climb mirrors it. alpha_meas and alpha_target are magnitudes.
    float step(float alpha_meas, float alpha_target, bool climb, float dt);
    float integral() const { return integral_; }
    float filtered() const { return alpha_f_; }  // the low-passed alpha reading
private:
    float integral_ = 0.0f;
    float alpha_f_ = 0.0f;
    bool started_ = false;
};

}  // namespace gg
