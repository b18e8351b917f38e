// The firmware's one entry point: Inputs -> step() -> Outputs, at a fixed step. No I/O, no
// clocks (time comes in Inputs::t), no heap.
#pragma once

#include "current_estimator.hpp"
#include "mission.hpp"
#include "moving_mass.hpp"
#include "pullup.hpp"
#include "singular_arc.hpp"
#include "types.hpp"

namespace gg {

class GuidanceLoop {
public:
    explicit GuidanceLoop(const Config& cfg = Config{});
    void step(const Inputs& in, Outputs& out);
    Mode mode() const { return mode_; }
    const TransitionLog& log() const { return log_; }
    const CurrentEstimator& estimator() const { return est_; }

private:
    void set_mode(Mode m, Reason r, float t);
    bool fresh(const Sample& s, float t, float timeout) const;
    float glide_mass_command(const Inputs& in, float W_m, bool climb, Outputs& out, std::uint16_t& flags,
                             float pitch_offset = 0.0f);

    Config cfg_;
    Mode mode_ = Mode::INIT;
    float mode_since_ = 0.0f;
    TransitionLog log_;
    CurrentEstimator est_;
    PitchController pitch_;
    PullupPlayer player_;
    MassCommand mass_;
    float pump_cmd_;
    float pump_target_;
    float last_depth_ok_ = 0.0f, last_att_ok_ = 0.0f, last_act_ok_ = 0.0f;
    float last_depth_ = 0.0f, last_theta_ = 0.0f, last_q_ = 0.0f;
    float hint_u_stamp_ = -1e9f, hint_w_stamp_ = -1e9f;
    float next_w_update_ = 0.0f;
    float alpha_target_ = 0.0f;  // of the last glide target: selects the flight-model branch
    float surface_since_ = 0.0f;
    float climb_check_t_ = 0.0f, climb_check_depth_ = 0.0f;  // last checkpoint of the climb's progress
    int dives_done_ = 0;
    bool started_ = false;
    bool steep_start_ = false;
    float theta_ref_ = 0.0f;    // rad, slew-limited glide pitch reference  // this dive left the surface light: steeper pitch at first
    Reason last_reason_ = Reason::NONE;
};

}  // namespace gg
