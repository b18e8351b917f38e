// Plausibility of the inputs the mission trusts most, beyond valid/fresh/in range:
//  - depth: a sample far from the depth filter's prediction is a spike (rejected; after
//    depth_reacquire_samples consistent ones in a row the filter restarts on them, a real jump);
//    a depth that does not change while the steady glide says the vehicle moves is frozen;
//  - actuators: a moving mass or pump that stays away from its last command is jammed.
// Fixed size, no heap; thresholds in the mission spec (gg::params).
#pragma once

namespace gg {

class DepthMonitor {
public:
    enum class Verdict { OK, SPIKE, FROZEN, REACQUIRED };
    // depth: a valid, fresh, in-range sample at time t; predicted: the filter's prediction for it
    // (have_prediction false before the filter starts); moving: the depth must change (a glide
    // at more than depth_moving_weight of the nominal net weight).
    Verdict check(float depth, float t, float predicted, bool have_prediction, bool moving);
    float gate() const;  // m, current spike gate
private:
    float innovation_ms_ = 0.0f;   // m^2, running mean square of accepted innovations
    int rejected_in_row_ = 0;
    float last_rejected_ = 0.0f;
    float ref_depth_ = 0.0f, ref_t_ = 0.0f;  // where the depth last changed
    bool have_ref_ = false;
};

class JamMonitor {
public:
    // measured: the actuator's feedback; commanded: the command sent the step before. Returns
    // true once the error has exceeded `error` for `time` seconds without a break.
    bool check(float measured, float commanded, float t, float error, float time);
private:
    float since_ = 0.0f, ref_ = 0.0f;  // since when it is off, and where it was then
    bool off_ = false;
};

}  // namespace gg
