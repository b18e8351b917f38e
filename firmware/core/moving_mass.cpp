#include "moving_mass.hpp"

#include <cmath>

#include "clamp.hpp"
#include "params.hpp"

namespace gg {

namespace vp = gg::generated::vehicle;
namespace {
constexpr float gain = vp::mm_mass * vp::g / vp::I_q;  // 1/(m s^2)
}  // namespace

float uq_from_mass(float r1x, float theta) {
    return -gain * (r1x * std::cos(theta) + vp::mm_r1z * std::sin(theta));
}

float mass_from_uq(float U_q, float theta) {
    const float c = std::cos(theta);
    const float safe_c = std::fabs(c) < 0.05f ? (c < 0.0f ? -0.05f : 0.05f) : c;  // |theta| < 87 deg
    return (-U_q / gain - vp::mm_r1z * std::sin(theta)) / safe_c;
}

float moment_arm(float alpha, float V_r) {
    return (vp::C_m0 + vp::C_m_alpha * alpha) * 0.5f * vp::rho * V_r * V_r * vp::S * vp::chord / (vp::mm_mass * vp::g);
}

void uq_limits(float theta, float& lo, float& hi, float trim) {
    const float a = uq_from_mass(vp::mm_r1x_max + trim, theta);
    const float b = uq_from_mass(vp::mm_r1x_min + trim, theta);
    lo = a < b ? a : b;
    hi = a < b ? b : a;
}

float MassCommand::step(float target, float dt) {
    if (!std::isfinite(target)) return cmd_;  // never command NaN: hold
    const float goal = clampf(target, vp::mm_r1x_min, vp::mm_r1x_max);
    const float max_step = vp::mm_speed_max * dt;
    cmd_ = clampf(cmd_ + clampf(goal - cmd_, -max_step, max_step), vp::mm_r1x_min, vp::mm_r1x_max);
    return cmd_;
}

}  // namespace gg
