// A crude kinematic stand-in for the plant, for mode-logic tests only (the SIL has the real one).
#pragma once

#include <cmath>

#include "flight_model.hpp"
#include "guidance_loop.hpp"
#include "moving_mass.hpp"
#include "vehicle_params.hpp"

namespace test {

struct Kinematic {
    float t = 0.0f, depth = 0.0f, x = 0.0f, theta = -0.3245f, q = 0.0f, mass = 0.0266f;
    float volume = -gg::generated::vehicle::m_net_nominal / gg::generated::vehicle::rho;
    float w_c = 0.0f;  // m/s, vertical current (downdraft > 0)
    float ballast = 0.0f;  // m^3 the hull displaces beyond the vehicle file's (lighter > 0)
    // With balanced, the pitch follows the steady glide's pitch-moment balance (eq. 2.41, 5.3) of
    // the mass plus trim (m: the centre of gravity that far forward of the file's), not the target:
    // r1z sin(theta) + (mass + trim) cos(theta) = eps.
    bool balanced = false;
    float trim = 0.0f;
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
    // The pitch at which the steady glide's moment balance holds for mass + trim, eps from the
    // steady glide at the present pitch: R sin(theta + phi) = eps, R = |(r1z, r)|, phi = atan2(r, r1z).
    float balance_pitch(float W) const {
        namespace vp = gg::generated::vehicle;
        const gg::SteadyState s = gg::steady_from_pitch(theta, W, false, polar);
        const float alpha = s.ok ? theta - s.gamma_r : 0.0f;
        const float V = s.ok ? s.V_r : 0.0f;
        const float eps = gg::moment_arm(alpha, V);
        const float r = mass + trim;
        return std::asin(eps / std::hypot(vp::mm_r1z, r)) - std::atan2(r, vp::mm_r1z);
    }
    // Ideal actuators; pitch follows the target (or, balanced, the mass); the glide is the steady one at that pitch.
    void advance(const gg::Outputs& out, float dt) {
        mass = out.mass_cmd;
        volume = out.pump_volume_cmd;
        const float W = -gg::generated::vehicle::rho * (volume + ballast) * gg::generated::vehicle::g /
                        gg::generated::vehicle::m_eff;
        const float dtheta = 0.2f * ((balanced ? balance_pitch(W) : out.theta_target) - theta);
        theta += dtheta;
        q = dtheta / dt;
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
