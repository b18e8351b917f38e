#include "lockstep.hpp"

#include "glider.h"

namespace gg {

int Lockstep::on_frame(const bus::CanFrame& f, bus::CanFrame* out) {
    if (f.id != GLIDER_SIM_TICK_FRAME_ID) {
        if (n_pending_ < max_pending) pending_[n_pending_++] = f; else ++overflows_;
        return 0;
    }
    bus::Tick tick;
    if (!rx_.accept(f, 0.0f, inputs_, tick) || !tick.received) {  // a bad tick: no step (the plant times out)
        n_pending_ = 0;
        return 0;
    }
    for (int i = 0; i < n_pending_; ++i) rx_.accept(pending_[i], tick.sim_time, inputs_, tick);
    n_pending_ = 0;
    inputs_.t = tick.sim_time;
    cost_(true);
    loop_.step(inputs_, outputs_);
    last_cost_ = cost_(false);
    ++steps_;
    const int n = tx_.encode_outputs(outputs_, tick.step, out, max_out - 1);
    out[n] = tx_.step_done(tick.step, last_cost_);
    return n + 1;
}

}  // namespace gg
