#include "fault_monitor.hpp"

#include <cmath>

#include "../generated/dbc_ranges.hpp"
#include "params.hpp"

namespace gg {

namespace {
namespace vp = gg::generated::vehicle;
constexpr float depth_lsb = gg::generated::dbc::nav_depth_depth_lsb;  // smaller changes are no change
}  // namespace

float DepthMonitor::gate() const {
    const float g = params::depth_gate_sigmas * std::sqrt(innovation_ms_);
    return g > params::depth_gate_min ? g : params::depth_gate_min;
}

DepthMonitor::Verdict DepthMonitor::check(float depth, float t, float predicted, bool have_prediction, bool moving) {
    if (!have_ref_ || std::fabs(depth - ref_depth_) > depth_lsb) {
        ref_depth_ = depth;
        ref_t_ = t;
        have_ref_ = true;
    }
    if (!moving) ref_t_ = t;  // holding still (surface, inflections) is no sign of a frozen sensor
    if (t - ref_t_ > params::depth_frozen_time) return Verdict::FROZEN;
    if (!have_prediction) return Verdict::OK;
    const float innovation = depth - predicted;
    if (std::fabs(innovation) > gate()) {
        const bool consistent = rejected_in_row_ > 0 && std::fabs(depth - last_rejected_) <= gate();
        rejected_in_row_ = consistent || rejected_in_row_ == 0 ? rejected_in_row_ + 1 : 1;
        last_rejected_ = depth;
        if (rejected_in_row_ < params::depth_reacquire_samples) return Verdict::SPIKE;
        rejected_in_row_ = 0;
        return Verdict::REACQUIRED;  // the caller restarts its depth filter on this sample
    }
    rejected_in_row_ = 0;
    innovation_ms_ += params::depth_innovation_memory * (innovation * innovation - innovation_ms_);
    return Verdict::OK;
}

bool SurfaceDepthZero::on_fix(float raw_depth, float stamp) {
    static_assert(params::depth_zero_fixes <= capacity, "depth_zero_fixes beyond the ring");
    if (!std::isfinite(raw_depth) || stamp == last_stamp_) return false;  // each fix once
    if (stamp - last_stamp_ > params::depth_fix_gap) n_ = 0;  // another surfacing: start again
    last_stamp_ = stamp;
    depths_[n_ % params::depth_zero_fixes] = raw_depth;
    ++n_;
    if (n_ < params::depth_zero_fixes) return false;
    float lo = depths_[0], hi = depths_[0], sum = 0.0f;
    for (int i = 0; i < params::depth_zero_fixes; ++i) {
        lo = std::fmin(lo, depths_[i]);
        hi = std::fmax(hi, depths_[i]);
        sum += depths_[i];
    }
    const float mean = sum / static_cast<float>(params::depth_zero_fixes);
    if (hi - lo > params::depth_zero_spread || std::fabs(mean) > params::depth_zero_max) return false;
    const float zero = std::fabs(mean) > params::depth_zero_deadband ? mean : 0.0f;
    if (std::fabs(zero - zero_) <= depth_lsb) return false;
    zero_ = zero;
    return true;
}

bool JamMonitor::check(float measured, float commanded, float t, float error, float time, float max_offset) {
    if (!std::isfinite(measured) || !std::isfinite(commanded)) return false;
    const float still = 0.25f * error;  // a slower actuator still moves by this much: not a jam
    if (!started_ || std::fabs(measured - ref_) > still) { since_ = t; ref_ = measured; }
    if (!started_ || std::fabs(commanded - cmd_ref_) > still) { cmd_since_ = t; cmd_ref_ = commanded; }
    started_ = true;
    const float residual = measured - commanded;
    const bool settled = t - since_ >= time && t - cmd_since_ >= time;
    if (settled && !learned_ && std::fabs(residual) <= max_offset) {
        // Once: a mis-zero is constant, and anything learned later could be a jam. Within the
        // still band it is the servo's own error and the feedback's noise: 0, the feedback is used
        // as it is (a learned 0.1 cc of noise moved every pinned range by up to 2 cm).
        offset_ = std::fabs(residual) > still ? residual : 0.0f;
        learned_ = true;
    }
    const bool off = std::fabs(residual - offset_) > error;
    if (!off || !off_) off_since_ = t;
    off_ = off;
    return off && t - since_ >= time && t - off_since_ >= time;  // off, and not moving, for `time`
}

bool PitchMonitor::check(float theta, float r1x, float eps, float dt) {
    const float c = std::cos(theta);
    if (!(c > 0.1f)) return false;  // a glide is never this steep: no balance to read
    const float residual = (eps - vp::mm_r1z * std::sin(theta)) / c - r1x;
    if (!std::isfinite(residual)) return false;
    // The average starts on the first sample, then follows with time constant pitch_residual_tau
    // (weights from dt, so it means the same at any step).
    const float k = sampled_ == 0.0f ? 1.0f : dt / (params::pitch_residual_tau + dt);
    mean_ += k * (residual - mean_);
    sampled_ += dt;
    if (!learned_) {
        if (sampled_ >= params::pitch_trim_time) {
            trim_ = mean_;
            learned_ = true;
        }
        return false;
    }
    return std::fabs(mean_ - trim_) > params::pitch_residual_max;
}

}  // namespace gg
