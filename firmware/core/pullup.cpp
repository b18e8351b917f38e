#include "pullup.hpp"

#include "../generated/pullup_schedule.hpp"
#include "moving_mass.hpp"
#include "params.hpp"
#include "stall_guard.hpp"

namespace gg {

namespace ps = gg::generated::pullup;
namespace vp = gg::generated::vehicle;
static_assert(ps::hash32 == vp::hash32, "pullup_schedule.hpp was generated for another vehicle file");

namespace {
float interp(const float (&col)[ps::n], float t) {
    float f = t / ps::step;
    if (f <= 0.0f) return col[0];
    if (f >= static_cast<float>(ps::n - 1)) return col[ps::n - 1];
    const int i = static_cast<int>(f);
    f -= static_cast<float>(i);
    return (1.0f - f) * col[i] + f * col[i + 1];
}
}  // namespace

float PullupPlayer::duration() const { return ps::t_f; }

void PullupPlayer::start(float t, bool mirror, float pump_volume_now) {
    t0_ = t;
    mirror_ = mirror;
    volume_ = pump_volume_now;
    active_ = true;
}

bool PullupPlayer::step(float t, float dt, PullupSetpoint& sp) {
    if (!active_) return false;
    const float tau = t - t0_;
    const float s = mirror_ ? -1.0f : 1.0f;
    // Trapezoid: exact on the schedule's piecewise-linear pump rate (a right Riemann sum would
    // miss dt/2 (Q(t_f) - Q(0)), 10 cc on the default schedule).
    volume_ += s * 0.5f * (interp(ps::pump_rate, tau - dt) + interp(ps::pump_rate, tau)) * dt;
    const float lo = vp::pump_volume_min, hi = vp::pump_volume_max;
    volume_ = volume_ < lo ? lo : (volume_ > hi ? hi : volume_);
    const float h = 0.5f * ps::step;
    sp.r1x = s * interp(ps::r1x, tau);
    sp.pump_volume = volume_;
    sp.theta = s * interp(ps::theta, tau);
    sp.q = s * (interp(ps::theta, tau + h) - interp(ps::theta, tau - h)) / (2.0f * h);
    sp.gamma = s * interp(ps::gamma, tau);
    sp.V = interp(ps::V, tau);
    if (tau >= duration()) active_ = false;
    return true;
}

PullupCommand track(const PullupSetpoint& sp, float theta, float q, std::uint16_t& flags) {
    const float U_fb = params::k_theta * (sp.theta - theta) - params::k_q * (q - sp.q);
    const float alpha_est = theta - sp.gamma;
    const float U = U_fb + stall_guard(alpha_est, params::alpha_limit, flags);
    return {sp.r1x + (mass_from_uq(U, theta) - mass_from_uq(0.0f, theta)), U, alpha_est};
}

}  // namespace gg
