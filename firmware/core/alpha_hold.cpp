#include "alpha_hold.hpp"

#include <cmath>

#include "clamp.hpp"
#include "params.hpp"

namespace gg {

namespace vp = gg::generated::vehicle;

float steady_sink(float alpha_abs, float W_m_abs, const Polar& p) {
    const float C_L = p.C_L_of(alpha_abs);                        // (2.45)
    const float C_D = p.C_D(C_L);                                 // (2.46)
    const float n = std::sqrt(C_L * C_L + C_D * C_D);
    const float V_r = steady_speed(n, W_m_abs);                   // (3.1)-(3.2)
    return V_r * C_D / n;                                         // V_r sin|gamma_r|, (3.3)
}

float alpha_from_sink(float sink_abs, float W_m_abs, const Polar& p) {
    float lo = 0.0f, hi = params::alpha_hold_read_max;
    if (!std::isfinite(sink_abs)) return lo;
    for (int i = 0; i < 24; ++i) {  // 2^-24 of the bracket: below float's resolution of alpha
        const float m = 0.5f * (lo + hi);
        if (steady_sink(m, W_m_abs, p) > sink_abs) lo = m; else hi = m;  // m sinks faster: alpha is above m
    }
    return 0.5f * (lo + hi);
}

namespace {
// The steady sink rate at alpha and its slope in alpha (a forward difference of held_pitch_alpha_step):
// what a held glide reads alpha from, and how sharply.
struct SinkSlope {
    float sink, per_alpha;
};
SinkSlope sink_slope(float alpha_abs, float W_m_abs, const Polar& p) {
    const float da = params::held_pitch_alpha_step;
    const float s0 = steady_sink(alpha_abs, W_m_abs, p);
    return {s0, (steady_sink(alpha_abs + da, W_m_abs, p) - s0) / da};
}
}  // namespace

// Implicit in the sink rate: at a fixed sink, alpha moves with C_D0 by -(ds/dC_D0) / (ds/dalpha),
// and the pitch with it along the family (forward differences: each side is one closed-form glide).
HeldPitch held_pitch(float alpha_abs, float W_m_abs, const Polar& p) {
    const float da = params::held_pitch_alpha_step, dC = params::drag_sensitivity_step * vp::C_D0;
    Polar draggier = p;
    draggier.C_D0 += dC;
    const SinkSlope s = sink_slope(alpha_abs, W_m_abs, p);
    const float s0 = s.sink, ds_da = s.per_alpha;
    const float ds_dC = (steady_sink(alpha_abs, W_m_abs, draggier) - s0) / dC;
    const float th0 = steady_pitch(alpha_abs, p);
    const float dth_da = (steady_pitch(alpha_abs + da, p) - th0) / da;
    const float dth_dC = (steady_pitch(alpha_abs, draggier) - th0) / dC;
    return {th0, dth_da, ds_da != 0.0f ? dth_dC - dth_da * ds_dC / ds_da : dth_dC};
}

float held_alpha_sigma(float alpha_abs, float W_m_abs, const Polar& p, const Eigen::Matrix3f& cov) {
    const float dc = params::drag_sensitivity_step;  // fractions
    const SinkSlope s = sink_slope(alpha_abs, W_m_abs, p);
    const float s0 = s.sink, ds_da = s.per_alpha;
    if (!(std::fabs(ds_da) > 0.0f)) return params::alpha_hold_read_max;  // the sink says nothing of alpha
    Polar q[3] = {p, p, p};
    q[0].C_D0 += dc * vp::C_D0;
    q[1].K += dc * vp::K;
    q[2].lift_scale += dc;
    Eigen::Vector3f g;
    for (int j = 0; j < 3; ++j) g(j) = -(steady_sink(alpha_abs, W_m_abs, q[j]) - s0) / dc / ds_da;
    const float var = g.dot(cov * g);
    return var > 0.0f ? std::sqrt(var) : 0.0f;
}

// The target is taken at once, not ramped: the glide must cross the fold (the saddle-node at
// alpha_peak, where the low glide's own return is slowest) quickly. A target ramped from the reading
// at 0.0005 rad/s sat at the fold and oscillated by +-0.02 rad (0.1 m/s updraft, SIL, measured).
float AlphaHold::step(float alpha_meas, float alpha_target, bool climb, float dt) {
    if (!started_) {
        alpha_f_ = alpha_meas;
        started_ = true;
    }
    alpha_f_ += (alpha_meas - alpha_f_) * dt / (params::alpha_hold_filter_time + dt);
    const float e = clampf(alpha_f_ - alpha_target, -params::alpha_hold_error_max, params::alpha_hold_error_max);
    // The integral trims the model's errors near the target; it does not climb the fold: run all the
    // way up, it overshot a 0.15 rad target to 0.19 rad, past stall (SIL, measured).
    if (std::fabs(e) < params::alpha_hold_integrate_band)
        integral_ = clampf(integral_ + params::alpha_hold_ki * e * dt, -params::alpha_hold_integral_max,
                           params::alpha_hold_integral_max);
    const float offset = -params::alpha_hold_kp * e - integral_;  // alpha too high: nose down
    return climb ? -offset : offset;
}

}  // namespace gg
