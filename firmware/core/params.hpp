// Vehicle-derived limits of the guidance loop. The tunables (gains, timeouts, thresholds) are in
// the mission spec (interfaces/mission.toml -> generated/mission_spec.hpp, namespace gg::params);
// the vehicle constants in generated/vehicle_params.hpp.
#pragma once

#include "../generated/mission_spec.hpp"
#include "../generated/vehicle_params.hpp"

namespace gg::params {

namespace vp = gg::generated::vehicle;

inline constexpr float pi = 3.14159265358979f;
inline constexpr float two_pi = 2.0f * pi;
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

}  // namespace gg::params
