// Vehicle and guidance parameters: the generated vehicle constants plus the loop's own tuning.
#pragma once

#include "../generated/vehicle_params.hpp"

namespace gg::params {

namespace vp = gg::generated::vehicle;

inline constexpr float pi = 3.14159265358979f;
// Pump volume that makes the vehicle neutral is 0; net mass = -rho * volume (+ lighter).
inline constexpr float dive_volume = -vp::m_net_nominal / vp::rho;   // m^3
inline constexpr float climb_volume = vp::m_net_nominal / vp::rho;   // m^3
// Stall guards. In a steady glide the admissible bound is the seed's C_L_max ("just less than
// the value at which the wing might stall"); the pull-up's transients keep the extra margin.
inline constexpr float glide_alpha_limit = vp::alpha_stall;                  // rad
inline constexpr float alpha_limit = vp::stall_margin * vp::alpha_stall;     // rad, pull-up
// The glides fly at most the same margin below stall: the optimum in a 0.1 m/s updraft is
// C_L = 0.524 (95 % of C_L_max); flown there, noise and the pitch loop's overshoot took the SIL
// vehicle past stall every ~170 s (Table 3.5 updraft row, measured).
inline constexpr float glide_C_L_max = vp::stall_margin * vp::C_L_max;
// Pitch-only control needs the pitch to move with alpha: glides stay where d theta / d alpha is at
// least this (a 0.3 deg pitch error then moves alpha by at most 1 deg); see alpha_pitch_limit().
// Capped there, the same updraft row flies a steady glide with no stall (SIL, measured).
inline constexpr float min_pitch_sensitivity = 0.3f;

// Pitch loop (10 Hz): U_q = U_ff + k_theta e + k_i int(e) - k_q q, in rad/s^2 per rad (per rad/s).
// Chosen for a closed-loop pitch mode near 0.25 rad/s, well inside the 0.4 cm/s servo's reach.
inline constexpr float k_theta = 0.06f;
inline constexpr float k_q = 0.45f;
inline constexpr float k_i = 0.004f;
// Integral authority for trim errors of the model (a plant with the Munk moment (m_w - m_u) u w
// needs ~0.03 rad/s^2, 1.4 cm of mass, at the best glide).
inline constexpr float integral_limit = 0.05f;  // rad/s^2

// Freshness timeouts (sim time) before an input is treated as missing.
inline constexpr float depth_timeout = 2.0f;      // s
inline constexpr float attitude_timeout = 1.0f;   // s
inline constexpr float actuator_timeout = 2.0f;   // s
inline constexpr float hold_time = 10.0f;         // s of holding before ABORT

}  // namespace gg::params
