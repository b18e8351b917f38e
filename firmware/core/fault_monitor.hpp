// Plausibility of the inputs the mission trusts most, beyond valid/fresh/in range:
//  - depth: a sample far from the depth filter's prediction is a spike (rejected; after
//    depth_reacquire_samples consistent ones in a row the filter restarts on them, a real jump);
//    a depth that does not change while the steady glide says the vehicle moves is frozen;
//  - depth zero: a pressure sensor that reads deep (or shallow) at the surface, where GPS fixes
//    come, has its zero learned there (SurfaceDepthZero);
//  - actuators: a moving mass or pump that stays away from its last command is jammed; a steady
//    offset of its feedback (a mis-zeroed sensor, the servo following) is learned, bounded, not;
//  - pitch: a reading that leaves the steady glide's pitch-moment balance with the moving mass
//    (PitchMonitor).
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

class SurfaceDepthZero {
public:
    // A GPS fix at time `stamp` (one already seen is ignored), with the raw depth reading of the
    // step. Returns true when the zero changed (the caller restarts its depth filter on the
    // corrected depth).
    bool on_fix(float raw_depth, float stamp);
    float zero() const { return zero_; }  // m, subtracted from every raw depth reading
private:
    static constexpr int capacity = 16;
    float depths_[capacity] = {};
    int n_ = 0;
    float last_stamp_ = -1e9f;
    float zero_ = 0.0f;
};

class JamMonitor {
public:
    // measured: the actuator's feedback; commanded: the command sent the step before. Returns
    // true once measured - offset() has been more than `error` from the command for `time`
    // seconds, all that time without moving by a quarter of it.
    // The offset: the first time feedback and command have both held still for `time`, their
    // difference is the feedback's offset if it is within max_offset (a larger one stays a
    // jam), once: a mis-zeroed sensor stays so, and whatever is learned later (a command that
    // creeps by less than the still band, an actuator that stops following it) could be a jam.
    bool check(float measured, float commanded, float t, float error, float time, float max_offset);
    float offset() const { return offset_; }  // feedback minus command, learned (0 until then)
    bool learned() const { return learned_; }
private:
    float since_ = 0.0f, ref_ = 0.0f;          // since when the feedback holds still, and where
    float cmd_since_ = 0.0f, cmd_ref_ = 0.0f;  // since when the command holds still, and where
    float off_since_ = 0.0f;                   // since when it is off its command
    float offset_ = 0.0f;
    bool started_ = false, learned_ = false, off_ = false;
};

// Pitch against the moving mass. In a steady glide (q = q' = 0) the pitch moment of eq. 2.41
// balances the mass's (seed 5.3: Mom = -m_1 g x_1h, x_1h = r1x cos(theta) + r1z sin(theta)):
//     r1x cos(theta) + r1z sin(theta) = eps,   eps = C_m qbar S c / (m_1 g)
// so the mass position the measured pitch needs, (eps - r1z sin(theta)) / cos(theta), less the one
// measured is a residual that a vehicle keeps constant: a centre-of-gravity or C_m0 trim, a
// mis-zeroed mass sensor. It is learned as the trim over the first pitch_trim_time of steady
// glide; a residual that leaves the trim by pitch_residual_max later is a pitch reading gone off
// (a drift of 0.1 mrad/s stalled the climb at 7 deg off, issue 11). eps is small (0.3 mm at the
// best glide), so the model's errors hardly enter: the residual held within 0.12 mm across dive
// and climb on the nominal vehicle and on one 30 % heavier with C_m_alpha -20 % (measured).
class PitchMonitor {
public:
    // One steady-glide sample (the caller decides what is steady): the measured pitch (rad), the
    // measured mass position (m, raw: its constant offset is part of the trim), eps (m), dt (s).
    // Returns true once the averaged residual is off the learned trim by more than the limit.
    bool check(float theta, float r1x, float eps, float dt);
    bool learned() const { return learned_; }
    float trim() const { return trim_; }              // m, 0 until learned
    float residual() const { return mean_ - trim_; }  // m, averaged, from the trim
private:
    float mean_ = 0.0f;      // m, residual averaged over pitch_residual_tau
    float sampled_ = 0.0f;   // s of steady glide seen
    float trim_ = 0.0f;
    bool learned_ = false;
};

}  // namespace gg
