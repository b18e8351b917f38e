#include "flight_model.hpp"

#include <cmath>

#include "params.hpp"

namespace gg {

namespace vp = gg::generated::vehicle;

namespace {
// theta(alpha) - theta on the dive family (alpha > 0): rises to alpha_peak, then falls.
float residual(float alpha, float theta, const Polar& p) {
    const float C_L = p.C_L_of(alpha);
    const float C_D = p.C_D(C_L);
    return alpha - std::atan2(C_D, C_L) - theta;
}

// Root of residual(., theta) on [lo, hi] (a sign change required): Illinois regula falsi.
bool solve(float lo, float hi, float theta, const Polar& p, float& alpha) {
    float flo = residual(lo, theta, p), fhi = residual(hi, theta, p);
    if (!(flo * fhi <= 0.0f)) return false;
    int side = 0;
    alpha = lo;
    for (int i = 0; i < 30; ++i) {
        alpha = (lo * fhi - hi * flo) / (fhi - flo);
        const float fa = residual(alpha, theta, p);
        if (std::fabs(fa) < 1e-6f) break;
        if ((fa < 0.0f) == (flo < 0.0f)) { lo = alpha; flo = fa; if (side == -1) fhi *= 0.5f; side = -1; }
        else { hi = alpha; fhi = fa; if (side == 1) flo *= 0.5f; side = 1; }
    }
    return true;
}

// d theta / d alpha on the dive family (central difference).
float pitch_slope(float a, const Polar& p) {
    return (residual(a + 1e-3f, 0.0f, p) - residual(a - 1e-3f, 0.0f, p)) / 2e-3f;
}
}  // namespace

void PolarBuilder::start(float C_D0, float K, float lift_scale) {
    p_ = Polar{C_D0, K, 0.0f, 0.0f, lift_scale};
    a_ = 0.003f;
    b_ = 0.5f;
    phase_ = Phase::PEAK;
}

bool PolarBuilder::advance(int budget) {
    for (; budget >= 2 && busy(); budget -= 2) {
        if (phase_ == Phase::PEAK) {  // golden section for the residual's maximum
            const float m1 = b_ - 0.618034f * (b_ - a_), m2 = a_ + 0.618034f * (b_ - a_);
            const float a = a_, b = b_;
            if (residual(m1, 0.0f, p_) < residual(m2, 0.0f, p_)) a_ = m1; else b_ = m2;
            if (a_ == a && b_ == b) {  // converged in float
                p_.alpha_peak = 0.5f * (a_ + b_);
                a_ = 0.01f;
                b_ = p_.alpha_peak;
                phase_ = Phase::LIMIT;
            }
        } else {  // bisection for d theta / d alpha = min_pitch_sensitivity below the peak
            const float m = 0.5f * (a_ + b_);
            if (m == a_ || m == b_) {
                p_.alpha_pitch_limit = a_;
                phase_ = Phase::DONE;
            } else if (pitch_slope(m, p_) >= params::min_pitch_sensitivity) a_ = m;
            else b_ = m;
        }
    }
    return phase_ == Phase::DONE;
}

Polar Polar::make(float C_D0, float K, float lift_scale) {
    PolarBuilder b;
    b.start(C_D0, K, lift_scale);
    while (!b.advance(1000)) {}
    return b.result();
}

const Polar& Polar::compiled() {
    static const Polar p = make(vp::C_D0, vp::K);
    return p;
}

float alpha_peak() { return Polar::compiled().alpha_peak; }
float alpha_pitch_limit() { return Polar::compiled().alpha_pitch_limit; }

float steady_pitch(float alpha_abs, const Polar& p) { return residual(alpha_abs, 0.0f, p); }

SteadyState steady_from_pitch(float theta, float W_m, bool high_branch, const Polar& p) {
    SteadyState s{0.0f, 0.0f, 0.0f, false};
    if (!std::isfinite(theta) || !std::isfinite(W_m) || W_m == 0.0f) return s;
    const bool climb = W_m < 0.0f;
    const float th = climb ? -theta : theta;  // a climb is the dive mirrored
    float a = 0.0f;
    const bool found = high_branch ? solve(p.alpha_peak, 0.5f, th, p, a) : solve(0.003f, p.alpha_peak, th, p, a);
    if (!found) return s;
    const float C_L = p.C_L_of(a);
    const float C_D = p.C_D(C_L);
    const float sgn = climb ? -1.0f : 1.0f;
    s.alpha = sgn * a;
    s.gamma_r = -sgn * std::atan2(C_D, C_L);
    s.V_r = steady_speed(std::sqrt(C_L * C_L + C_D * C_D), std::fabs(W_m));
    s.ok = true;
    return s;
}

}  // namespace gg
