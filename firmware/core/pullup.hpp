// Playback of the generated pull-up schedule (chapter 4, flyable rigid-body solution), and its
// mirror image, the push-over. Once started it runs to completion, like an inflection.
#pragma once

#include <cstdint>

namespace gg {

struct PullupSetpoint {
    float r1x;          // m, scheduled mass position (feed-forward)
    float pump_volume;  // m^3, integrated scheduled pump volume
    float theta;        // rad, expected pitch
    float q;            // rad/s, expected pitch rate
    float gamma;        // rad, expected glide angle
    float V;            // m/s, expected speed
};

class PullupPlayer {
public:
    void start(float t, bool mirror, float pump_volume_now);
    // Advances to time t (dt since the last call) and fills sp; returns false once done.
    bool step(float t, float dt, PullupSetpoint& sp);
    bool active() const { return active_; }
    void stop() { active_ = false; }
    float duration() const;
private:
    float t0_ = 0.0f;
    float volume_ = 0.0f;
    bool mirror_ = false;
    bool active_ = false;
};

// Tracking of a setpoint: the scheduled mass position plus the mass that makes the pitch feedback
// (k_theta, k_q around the scheduled pitch and rate) and the stall guard (params::alpha_limit).
struct PullupCommand {
    float mass;       // m, before the servo's limits
    float U_q;        // rad/s^2, feedback part
    float alpha_est;  // rad, measured pitch less the scheduled glide angle
};
PullupCommand track(const PullupSetpoint& sp, float theta, float q, std::uint16_t& flags);

}  // namespace gg
