// Inputs and outputs of one guidance step. Plain structs, no heap, no I/O.
#pragma once

#include <cstdint>

#include "../generated/mission_spec.hpp"

namespace gg {

// A measurement with the sim time it was taken and whether the sender marked it valid.
struct Sample {
    float value = 0.0f;
    float stamp = -1e9f;  // s, sim time of the measurement
    bool valid = false;
};

// Mode, Reason, Guidance and Flag come from the mission spec (interfaces/mission.toml).

// What the vehicle is believed to be at the start: the priors of its identification
// (FlightEstimator), part of the mission (the spec's prior_* keys, MISSION_PRIORS).
struct Priors {
    float drag = spec::prior_drag;                    // C_D0 / the vehicle file's - 1
    float drag_sigma = spec::prior_drag_sigma;        // 1-sigma, a fraction of the file's C_D0
    float ballast = spec::prior_ballast;              // m^3 displaced beyond the file's (lighter)
    float ballast_sigma = spec::prior_ballast_sigma;  // m^3, 1-sigma
    // The polar's shape (MISSION_POLAR): a polar fit's from the last deployment, or the file's
    float K = spec::prior_K;                          // K / the vehicle file's - 1
    float K_sigma = spec::prior_K_sigma;              // 1-sigma, a fraction of the file's K
    float lift = spec::prior_lift;                    // C_L_alpha / the vehicle file's - 1
    float lift_sigma = spec::prior_lift_sigma;        // 1-sigma, a fraction of the file's C_L_alpha
    // A shape known better than the file's (a carried fit): flown from the start, as the fit was.
    // Judged to half MISSION_POLAR's LSB (0.001): the spec's defaults come back from the wire in float.
    bool polar_known() const {
        constexpr float half_lsb = 0.0005f;
        return K > spec::prior_K + half_lsb || K < spec::prior_K - half_lsb || lift > spec::prior_lift + half_lsb ||
               lift < spec::prior_lift - half_lsb || K_sigma < spec::prior_K_sigma - half_lsb ||
               lift_sigma < spec::prior_lift_sigma - half_lsb;
    }
};

struct Inputs {
    float t = 0.0f;                 // s, sim time of this step
    Sample depth;                   // m, z positive down
    Sample pitch;                   // rad, nose up positive
    Sample pitch_rate;              // rad/s
    Sample flow_speed;              // m/s, water-relative speed V_r (optional sensor)
    Sample flow_aoa;                // rad, angle of attack from the flow sensor (optional)
    Sample gps_x;                   // m, position fix east of the origin (at the surface only)
    Sample gps_y;                   // m, position fix north of the origin (waypoint missions)
    Sample heading;                 // rad from north, clockwise, [0, 2 pi) (compass; waypoint missions)
    Sample mass_position;           // m, moving-mass r1x feedback
    Sample pump_volume;             // m^3, pumped oil volume feedback (> 0 lighter)
    Sample hint_u_c, hint_w_c;      // m/s, external current hint
    float hint_sigma = 0.05f;       // m/s, 1-sigma of the hint
};

struct Outputs {
    float mass_cmd = 0.0f;          // m, commanded moving-mass position (bounded, rate limited)
    float pump_volume_cmd = 0.0f;   // m^3, commanded pump volume (bounded, rate limited)
    bool drop_weight = false;       // release the drop weight (latched: once released, always)
    Mode mode = Mode::INIT;
    Reason last_reason = Reason::NONE;
    std::uint16_t transitions = 0;  // count of mode changes
    std::uint16_t flags = 0;
    float C_L_target = 0.0f;
    float alpha_target = 0.0f;      // rad
    float theta_target = 0.0f;      // rad
    float gamma_target = 0.0f;      // rad, flow-relative
    float V_target = 0.0f;          // m/s, flow-relative
    float U_q = 0.0f;               // rad/s^2, pitch acceleration command before the mass map
    float u_c_est = 0.0f, w_c_est = 0.0f;          // m/s
    float u_c_sigma = 0.0f, w_c_sigma = 0.0f;      // m/s
    float alpha_est = 0.0f;         // rad
    bool alpha_held = false;        // alpha held from the sink rate (alpha_hold.hpp); alpha_est is its reading
    float V_r_est = 0.0f;           // m/s, flow-relative speed: the steady glide of the measured pitch, or of the held alpha
    float C_D0_est = 0.0f;          // parasite drag identified in flight
    float C_D0_sigma = 0.0f;
    float K_est = 0.0f;             // induced-drag factor of the polar flown (the file's until a polar fit is flown)
    float lift_scale_est = 1.0f;    // its C_L_alpha as a fraction of the file's
    float K_sigma = 0.0f, lift_sigma = 0.0f;  // their 1-sigmas, fractions of the file's (the fit's posterior, or the priors')
    float alpha_sigma = 0.0f;       // rad: a held glide's posterior sigma of its true alpha on a flown fit (0: none)
    float ballast_est = 0.0f;       // m^3, ballast offset identified in flight (the hull displaces this beyond the file's)
    float ballast_sigma = 0.0f;
    float mass_trim_est = 0.0f;     // m, the pitch trim learned in flight (moving-mass metres, + the centre of gravity forward)
    float mass_trim_flown = 0.0f;   // m, the trim the mass commands are moved by (0: not flown)
    std::uint8_t dive_index = 0;
    // Waypoint missions (issue 12)
    bool navigating = false;        // a waypoint mission: the frames below are sent
    float rudder_cmd = 0.0f;        // rad, bounded and rate limited
    float heading_target = 0.0f;    // rad, the course plus the crab
    float cross_track = 0.0f;       // m, right of the leg > 0
    int waypoint = 0, waypoints_reached = 0;
    float dac_east = 0.0f, dac_north = 0.0f;  // m/s, depth-averaged current from the last surfacing
    int dac_count = 0;
    float east_est = 0.0f, north_est = 0.0f;  // m, the position the navigation believes (dead reckoning between fixes)
    float wp_distance = 0.0f;       // m, from it to the active waypoint
};

}  // namespace gg
