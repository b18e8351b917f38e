// Lockstep over a CAN port, shared by the host and Cortex-M platforms: frames are buffered until
// SIM_TICK, applied with the tick's sim time as their stamp, then exactly one step runs and the
// actuator, status and STEP_DONE frames are produced (STEP_DONE last). The plant owns the clock.
// A lost tick or answer costs a retransmission: the plant sends the step's frames again, and a tick
// identical to the last one (same step, same counter) gets the same answer without another step.
// A mission uploaded over the bus (mission_upload.hpp) is answered as soon as its block is complete
// and replaces the configured mission before the first step; while an upload is refused or
// incomplete, a tick is answered with the refusal and STEP_DONE, and no step runs.
#pragma once

#include <cstdint>

#include "frames.hpp"
#include "guidance_loop.hpp"
#include "mission_upload.hpp"

namespace gg {

class Lockstep {
public:
    static constexpr int max_pending = 24;
    static constexpr int max_out = 10;  // a waypoint mission's step: 9 frames (GUIDANCE_ID and GUIDANCE_EVENT due) and STEP_DONE
    using CostFn = std::uint32_t (*)(bool start);  // start: begin timing; !start: ns since begin

    Lockstep(const Config& cfg, CostFn cost) : cfg_(cfg), loop_(cfg), cost_(cost) {}
    // Feeds one received frame. Returns the number of frames to send (0 until a tick completes).
    int on_frame(const bus::CanFrame& f, bus::CanFrame* out);
    const bus::RxStats& rx_stats() const { return rx_.stats(); }
    std::uint32_t overflows() const { return overflows_; }
    const Outputs& outputs() const { return outputs_; }
    const Inputs& inputs() const { return inputs_; }
    const GuidanceLoop& loop() const { return loop_; }
    const bus::MissionLoader& mission() const { return mission_; }
    const Config& config() const { return cfg_; }  // the mission flown: configured, or uploaded
    std::uint32_t steps() const { return steps_; }
    std::uint32_t retransmits() const { return retransmits_; }  // ticks the plant sent again, answered again
    std::uint32_t last_cost_ns() const { return last_cost_; }

private:
    int answer(const bus::CanFrame& tick, const bus::CanFrame* out, int n);
    Config cfg_;
    GuidanceLoop loop_;
    bus::MissionLoader mission_;
    bus::Receiver rx_;
    bus::Transmitter tx_;
    CostFn cost_;
    bus::CanFrame pending_[max_pending];
    int n_pending_ = 0;
    Inputs inputs_;
    Outputs outputs_;
    std::uint32_t overflows_ = 0, steps_ = 0, last_cost_ = 0, retransmits_ = 0;
    bus::CanFrame last_tick_{};          // the tick of the step that ran last, as received
    bus::CanFrame answer_[max_out];      // and its answer, sent again if the plant repeats the tick
    int n_answer_ = 0;
};

}  // namespace gg
