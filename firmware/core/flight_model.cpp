#include "flight_model.hpp"

#include <cmath>

#include "params.hpp"

namespace gg {

namespace vp = gg::generated::vehicle;

namespace {
// theta(alpha) - theta on the dive family (alpha > 0): rises to alpha_peak, then falls.
float residual(float alpha, float theta, float C_D0, float K) {
    const float C_L = vp::C_L_alpha * alpha;
    const float C_D = C_D0 + K * C_L * C_L;
    return alpha - std::atan2(C_D, C_L) - theta;
}

// Root of residual(., theta) on [lo, hi] (a sign change required): Illinois regula falsi.
bool solve(float lo, float hi, float theta, const Polar& p, float& alpha) {
    float flo = residual(lo, theta, p.C_D0, p.K), fhi = residual(hi, theta, p.C_D0, p.K);
    if (!(flo * fhi <= 0.0f)) return false;
    int side = 0;
    alpha = lo;
    for (int i = 0; i < 30; ++i) {
        alpha = (lo * fhi - hi * flo) / (fhi - flo);
        const float fa = residual(alpha, theta, p.C_D0, p.K);
        if (std::fabs(fa) < 1e-6f) break;
        if ((fa < 0.0f) == (flo < 0.0f)) { lo = alpha; flo = fa; if (side == -1) fhi *= 0.5f; side = -1; }
        else { hi = alpha; fhi = fa; if (side == 1) flo *= 0.5f; side = 1; }
    }
    return true;
}

// Golden-section search for the residual's maximum; no heap.
float find_peak(float C_D0, float K) {
    float a = 0.003f, b = 0.5f;
    for (int i = 0; i < 60; ++i) {
        const float m1 = b - 0.618034f * (b - a), m2 = a + 0.618034f * (b - a);
        if (residual(m1, 0.0f, C_D0, K) < residual(m2, 0.0f, C_D0, K)) a = m1; else b = m2;
    }
    return 0.5f * (a + b);
}

// Bisection on d theta / d alpha (central difference) below the peak.
float find_pitch_limit(float C_D0, float K, float peak) {
    const auto slope = [&](float a) { return (residual(a + 1e-3f, 0.0f, C_D0, K) - residual(a - 1e-3f, 0.0f, C_D0, K)) / 2e-3f; };
    float lo = 0.01f, hi = peak;
    for (int i = 0; i < 40; ++i) {
        const float m = 0.5f * (lo + hi);
        if (slope(m) >= params::min_pitch_sensitivity) lo = m; else hi = m;
    }
    return lo;
}
}  // namespace

Polar Polar::make(float C_D0, float K) {
    const float peak = find_peak(C_D0, K);
    return Polar{C_D0, K, peak, find_pitch_limit(C_D0, K, peak)};
}

const Polar& Polar::compiled() {
    static const Polar p = make(vp::C_D0, vp::K);
    return p;
}

float alpha_peak() { return Polar::compiled().alpha_peak; }
float alpha_pitch_limit() { return Polar::compiled().alpha_pitch_limit; }

SteadyState steady_from_pitch(float theta, float W_m, bool high_branch, const Polar& p) {
    SteadyState s{0.0f, 0.0f, 0.0f, false};
    if (!std::isfinite(theta) || !std::isfinite(W_m) || W_m == 0.0f) return s;
    const bool climb = W_m < 0.0f;
    const float th = climb ? -theta : theta;  // a climb is the dive mirrored
    float a = 0.0f;
    const bool found = high_branch ? solve(p.alpha_peak, 0.5f, th, p, a) : solve(0.003f, p.alpha_peak, th, p, a);
    if (!found) return s;
    const float C_L = vp::C_L_alpha * a;
    const float C_D = p.C_D(C_L);
    const float sgn = climb ? -1.0f : 1.0f;
    s.alpha = sgn * a;
    s.gamma_r = -sgn * std::atan2(C_D, C_L);
    s.V_r = std::sqrt(std::fabs(W_m) / (vp::R_m * std::sqrt(C_L * C_L + C_D * C_D)));
    s.ok = true;
    return s;
}

}  // namespace gg
