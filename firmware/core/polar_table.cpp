#include "polar_table.hpp"

#include <cmath>

#include "../generated/polar_table_data.hpp"
#include "params.hpp"

namespace gg {

namespace pt = gg::generated::polar_table;
namespace vp = gg::generated::vehicle;

// A table made for another vehicle file does not build.
static_assert(pt::hash32 == vp::hash32, "polar_table_data.hpp was generated for another vehicle file");

namespace {

// Largest i with axis[i] <= x, limited to [0, n-2]; the axis is increasing.
int segment(const float* axis, int n, float x) {
    int lo = 0, hi = n - 2;
    while (lo < hi) {
        const int mid = (lo + hi + 1) / 2;
        if (axis[mid] <= x) lo = mid; else hi = mid - 1;
    }
    return lo;
}

float clampf(float x, float lo, float hi, bool& clamped) {
    if (x < lo) { clamped = true; return lo; }
    if (x > hi) { clamped = true; return hi; }
    return x;
}

// The table's domain is also the onboard tangent's: outside it both clamp and say so.
void clamp_to_table(float un, float wn, float& cu, float& cw, bool& clamped) {
    cu = clampf(un, pt::un[0], pt::un[pt::n_u - 1], clamped);
    cw = clampf(wn, pt::wn[0], pt::wn[pt::n_w - 1], clamped);
}

}  // namespace

float ldmax_C_L(const Polar& p) { return std::sqrt(p.C_D0 / p.K); }  // C_D0 = K C_L^2, sec. 3.1

float table_C_L(float un, float wn, bool& clamped) {
    float cu, cw;
    clamp_to_table(un, wn, cu, cw, clamped);
    const int iu = segment(pt::un, pt::n_u, cu);
    const int iw = segment(pt::wn, pt::n_w, cw);
    const float tu = (cu - pt::un[iu]) / (pt::un[iu + 1] - pt::un[iu]);
    const float tw = (cw - pt::wn[iw]) / (pt::wn[iw + 1] - pt::wn[iw]);
    const auto C_L = [](int w, int u) { return static_cast<float>(pt::C_L_counts[w][u]) * pt::C_L_step; };  // exact
    const float a = (1.0f - tu) * C_L(iw, iu) + tu * C_L(iw, iu + 1);
    const float b = (1.0f - tu) * C_L(iw + 1, iu) + tu * C_L(iw + 1, iu + 1);
    return (1.0f - tw) * a + tw * b;
}

float tangent_C_L(float un, float wn, const Polar& p, bool& clamped) {
    float cu, cw;
    clamp_to_table(un, wn, cu, cw, clamped);
    const auto range_per_depth = [&](float C_L) {
        const float C_D = p.C_D(C_L);
        const float n = 1.0f / std::sqrt((C_L * C_L + C_D * C_D) * std::sqrt(C_L * C_L + C_D * C_D));
        const float sink = C_D * n + cw;
        return sink > 0.0f ? (C_L * n + cu) / sink : -1e30f;  // floating: no range per depth
    };
    constexpr int scan = 16;
    const float lo = vp::C_L_min, hi = vp::C_L_max, step = (hi - lo) / static_cast<float>(scan - 1);
    int best = 0;
    float f_best = range_per_depth(lo);
    for (int i = 1; i < scan; ++i) {
        const float f = range_per_depth(lo + step * static_cast<float>(i));
        if (f > f_best) { f_best = f; best = i; }
    }
    if (f_best <= -1e29f) return hi;  // floats at every C_L: the least sink is at C_L_max
    float a = lo + step * static_cast<float>(best > 0 ? best - 1 : 0);
    float b = lo + step * static_cast<float>(best < scan - 1 ? best + 1 : scan - 1);
    for (int i = 0; i < 24; ++i) {  // the bracket shrinks 0.618^24 ~ 1e-5 of 0.07
        const float m1 = b - 0.618034f * (b - a), m2 = a + 0.618034f * (b - a);
        if (range_per_depth(m1) < range_per_depth(m2)) a = m1; else b = m2;
    }
    return 0.5f * (a + b);
}

GlideTarget steady_glide(float C_L_abs, float W_m_abs, bool climb, const Polar& p) {
    GlideTarget g;
    const float C_D = p.C_D(C_L_abs);                                 // (2.46)
    const float norm = std::sqrt(C_L_abs * C_L_abs + C_D * C_D);
    const float s = climb ? -1.0f : 1.0f;
    g.C_L = s * C_L_abs;
    g.alpha = p.alpha_of(g.C_L);                                      // (2.45)
    g.V_r = steady_speed(norm, W_m_abs);                               // (3.1)-(3.2)
    g.gamma_r = -s * std::atan2(C_D, C_L_abs);                        // (3.3), < 0 diving
    g.theta = g.gamma_r + g.alpha;                                    // (3.6)
    return g;
}

GlideTarget polar_target(float u_c, float w_c, float W_m_abs, bool climb, Guidance guidance, const Polar& p) {
    const bool finite = std::isfinite(u_c) && std::isfinite(w_c) && std::isfinite(W_m_abs) && W_m_abs > 0.0f;
    const float W = finite ? W_m_abs : vp::W_m_nominal;
    if (guidance == Guidance::LDMAX || !finite) {
        GlideTarget g = steady_glide(ldmax_C_L(p), W, climb, p);
        g.fallback = !finite;
        return g;
    }
    const float c = std::sqrt(W / vp::R_m);  // sqrt(W_m / R_m): the table's speed scale
    bool clamped = false;
    const float un = u_c / c, wn = (climb ? -w_c : w_c) / c;
    const bool compiled = p.C_D0 == vp::C_D0 && p.K == vp::K;  // the table is in C_L: the lift scale does not move it
    const float C_L = compiled ? table_C_L(un, wn, clamped) : tangent_C_L(un, wn, p, clamped);
    GlideTarget g = steady_glide(C_L, W, climb, p);
    g.clamped = clamped;
    return g;
}

}  // namespace gg
