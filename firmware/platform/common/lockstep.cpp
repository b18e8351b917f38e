#include "lockstep.hpp"

#include "glider.h"

#include <new>
#include <type_traits>

namespace gg {

namespace {
bool same_frame(const bus::CanFrame& a, const bus::CanFrame& b) {
    if (a.id != b.id || a.dlc != b.dlc) return false;
    for (int i = 0; i < 8; ++i)
        if (a.data[i] != b.data[i]) return false;
    return true;
}
}  // namespace

int Lockstep::answer(const bus::CanFrame& tick, const bus::CanFrame* out, int n) {
    last_tick_ = tick;
    n_answer_ = n;
    for (int i = 0; i < n; ++i) answer_[i] = out[i];
    return n;
}

static_assert(std::is_trivially_destructible<GuidanceLoop>::value, "the loop is rebuilt in place (on_frame)");

int Lockstep::on_frame(const bus::CanFrame& f, bus::CanFrame* out) {
    if (bus::is_mission_frame(f.id)) {  // taken at once, not at the tick: a block is longer than a step's frames
        bus::MissionAck ack;
        if (!rx_.check(f) || !mission_.feed(f, cfg_, steps_ > 0, ack)) return 0;
        if (ack.reason == Refusal::ACCEPTED) {
            cfg_ = mission_.mission();
            // Before the first step: nothing of the old mission has run. Built in place, not assigned:
            // the loop's member-wise assignment (its Eigen members copied one by one) cost 0.5 KiB of
            // the M4F's flash, and it is trivially destructible.
            new (&loop_) GuidanceLoop(cfg_);
        }
        out[0] = tx_.mission_ack(ack);
        return 1;
    }
    if (f.id != GLIDER_SIM_TICK_FRAME_ID) {
        if (n_pending_ < max_pending) pending_[n_pending_++] = f; else ++overflows_;
        return 0;
    }
    if (n_answer_ > 0 && same_frame(f, last_tick_)) {
        // The plant sent this step again (our answer was lost or late): the step already ran, so
        // its frames are repeats (counted by the receiver) and the same answer goes out again.
        // The tick itself is a repeat too: counted, so every frame the plant sends is (faults.md).
        bus::Tick ignored;
        rx_.accept(f, inputs_.t, inputs_, ignored);
        for (int i = 0; i < n_pending_; ++i) rx_.accept(pending_[i], inputs_.t, inputs_, ignored);
        n_pending_ = 0;
        ++retransmits_;
        for (int i = 0; i < n_answer_; ++i) out[i] = answer_[i];
        return n_answer_;
    }
    bus::Tick tick;
    if (!rx_.accept(f, 0.0f, inputs_, tick) || !tick.received) {  // a bad tick: no step (the plant times out)
        n_pending_ = 0;
        return 0;
    }
    for (int i = 0; i < n_pending_; ++i) rx_.accept(pending_[i], tick.sim_time, inputs_, tick);
    n_pending_ = 0;
    bus::MissionAck ack;
    if (steps_ == 0 && mission_.blocks_flight(ack)) {  // a refused or incomplete upload: nothing is flown
        out[0] = tx_.mission_ack(ack);
        out[1] = tx_.step_done(tick.step, 0);
        return answer(f, out, 2);
    }
    inputs_.t = tick.sim_time;
    cost_(true);
    loop_.step(inputs_, outputs_);
    last_cost_ = cost_(false);
    ++steps_;
    const int n = tx_.encode_outputs(outputs_, tick.step, out, max_out - 1);
    out[n] = tx_.step_done(tick.step, last_cost_);
    return answer(f, out, n + 1);
}

}  // namespace gg
