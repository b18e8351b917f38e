#include "singular_arc.hpp"

#include <cmath>

#include "../generated/singular_law.hpp"
#include "moving_mass.hpp"
#include "clamp.hpp"
#include "params.hpp"
#include "types.hpp"

namespace gg {

namespace vp = gg::generated::vehicle;
namespace sl = gg::generated::singular_law;
static_assert(sl::hash32 == vp::hash32, "singular_law.hpp was generated for another vehicle file");

float PitchController::feedforward(const PitchState& s, float alpha_target, float W_m, float u_c, float w_c,
                                   std::uint16_t& flags) {
    // Trim at the target (5.37). The singular law is exact on the singular surface only; far off
    // it (transients, sensor noise) it is not a sensible feed-forward, and the trim is used.
    const float trim = sl::trim_U_q(alpha_target, s.V_r);
    const sl::Result r = sl::evaluate(s.V_r, s.gamma_r, s.theta, s.q, W_m, u_c, w_c);
    if (r.valid && std::fabs(r.U_q - trim) < params::max_singular_departure) return r.U_q;
    flags = static_cast<std::uint16_t>(flags | FLAG_SINGULAR_INVALID);
    return trim;
}

float PitchController::step(const PitchState& s, const PitchState& law_state, float theta_target, float alpha_target,
                            float W_m, float u_c, float w_c, float dt, std::uint16_t& flags) {
    const float ff = feedforward(law_state, alpha_target, W_m, u_c, w_c, flags);
    const float e = theta_target - s.theta;
    float lo, hi;
    uq_limits(s.theta, lo, hi, mass_trim_);
    const float unsat = ff + params::k_theta * e + params::k_i * integral_ - params::k_q * s.q;
    const float U = clampf(unsat, lo, hi);
    const bool saturated = U != unsat;
    if (saturated) flags = static_cast<std::uint16_t>(flags | FLAG_MASS_SATURATED);
    // Anti-windup: integrate only when not pushing further into a saturated limit (of U_q, the
    // mass travel). The servo's speed limit is deliberately not a reason to hold: in a large
    // pitch-down (a dive starting 15 deg nose up) the error stored while the mass slews makes
    // the pitch overshoot the glide by ~7 deg for ~30 s, which is what the achievable optimum
    // (glider_tools.optimal_rigid) flies to regain speed. Holding the integral then made the
    // +0.2 m/s downdraft dive 1.8 m shorter (97.9 m against 99.7 m; SIL, measured).
    if (!saturated || (unsat > hi && e < 0.0f) || (unsat < lo && e > 0.0f)) {
        integral_ = clampf(integral_ + e * dt, -params::integral_limit / params::k_i, params::integral_limit / params::k_i);
    }
    return std::isfinite(U) ? U : ff;
}

void PitchController::shift_integral(float dU) {
    if (!(params::k_i > 0.0f) || !std::isfinite(dU)) return;
    integral_ = clampf(integral_ + dU / params::k_i, -params::integral_limit / params::k_i,
                       params::integral_limit / params::k_i);
}

}  // namespace gg
