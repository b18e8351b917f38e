// A crude kinematic stand-in for the plant, for mode-logic tests only (the SIL has the real one).
#pragma once

#include <cmath>

#include "flight_model.hpp"
#include "guidance_loop.hpp"
#include "vehicle_params.hpp"

namespace test {

struct Kinematic {
    float t = 0.0f, depth = 0.0f, x = 0.0f, theta = -0.3245f, q = 0.0f, mass = 0.0266f;
    float volume = -gg::generated::vehicle::m_net_nominal / gg::generated::vehicle::rho;
    float w_c = 0.0f;  // m/s, vertical current (downdraft > 0)
    float ballast = 0.0f;  // m^3 the hull displaces beyond the vehicle file's (lighter > 0)
    gg::Polar polar = gg::Polar::compiled();  // the vehicle in the water (its drag may not be the file's)

    gg::Inputs inputs() const {
        gg::Inputs in;
        in.t = t;
        in.depth = {depth, t, true};
        in.pitch = {theta, t, true};
        in.pitch_rate = {q, t, true};
        in.mass_position = {mass, t, true};
        in.pump_volume = {volume, t, true};
        in.gps_x = {x, t, depth < 0.5f};
        return in;
    }
    // Ideal actuators; pitch follows the target; the glide is the steady one at that pitch.
    void advance(const gg::Outputs& out, float dt) {
        mass = out.mass_cmd;
        volume = out.pump_volume_cmd;
        const float dtheta = 0.2f * (out.theta_target - theta);
        theta += dtheta;
        q = dtheta / dt;
        const float W = -gg::generated::vehicle::rho * (volume + ballast) * gg::generated::vehicle::g /
                        gg::generated::vehicle::m_eff;
        const gg::SteadyState s = gg::steady_from_pitch(theta, W, false, polar);
        depth += w_c * dt;
        if (s.ok) {
            depth += -s.V_r * std::sin(s.gamma_r) * dt;
            x += s.V_r * std::cos(s.gamma_r) * dt;
        } else {
            depth += (W > 0.0f ? 0.05f : -0.05f) * dt;
        }
        if (depth < 0.0f) depth = 0.0f;
        t += dt;
    }
};

}  // namespace test
