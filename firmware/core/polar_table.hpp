// Lookup of the polar-tangent optimum for the estimated current, eqs. (3.10)-(3.12) and
// (3.26)-(3.29) being the seed's fits of the same optimum. The table (generated) holds C_L
// over normalised currents; the rest of the glide follows from the exact steady relations.
#pragma once

#include "flight_model.hpp"
#include "types.hpp"

namespace gg {

struct GlideTarget {
    float C_L = 0.0f;      // signed: < 0 in a climb
    float alpha = 0.0f;    // rad
    float gamma_r = 0.0f;  // rad, flow-relative glide angle
    float V_r = 0.0f;      // m/s, flow-relative speed
    float theta = 0.0f;    // rad, gamma_r + alpha
    bool clamped = false;  // current outside the table: clamped to its edge
    bool fallback = false; // non-finite input: (L/D)max glide
};

// Steady flow-relative glide at lift coefficient |C_L| and net weight |W_m| (eqs. 3.1-3.2).
GlideTarget steady_glide(float C_L_abs, float W_m_abs, bool climb, const Polar& p = Polar::compiled());

// The target glide: polar-tangent optimum (OPTIMAL) or the still-water best glide (LDMAX).
// In a climb the problem is the dive mirrored in z, so the table is read at -w_c. For the
// compiled polar the generated table gives C_L; for an identified one (another C_D0) the tangent
// is solved onboard (tangent_C_L), over the same normalised domain.
GlideTarget polar_target(float u_c, float w_c, float W_m_abs, bool climb, Guidance guidance,
                         const Polar& p = Polar::compiled());

// Table C_L at normalised currents (bilinear, clamped); exposed for tests.
// The polar-tangent C_L of polar p at normalised currents (the table's domain, clamped): the
// maximum of the range per depth (h + un) / (s + wn), h = C_L n, s = C_D n, n = (C_L^2 + C_D^2)^-3/4
// (the normalised form of 3.10-3.12), by a coarse scan then a golden-section search.
float tangent_C_L(float un, float wn, const Polar& p, bool& clamped);

float table_C_L(float un, float wn, bool& clamped);

float ldmax_C_L(const Polar& p = Polar::compiled());

}  // namespace gg
