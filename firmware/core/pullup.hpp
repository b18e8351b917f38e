// Playback of the generated pull-up schedule (chapter 4, flyable rigid-body solution), and its
// mirror image, the push-over. Once started it runs to completion, like an inflection.
#pragma once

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
    float duration() const;
private:
    float t0_ = 0.0f;
    float volume_ = 0.0f;
    bool mirror_ = false;
    bool active_ = false;
};

}  // namespace gg
