// The lockstep across the 16-bit step wrap (issue 16): SIM_TICK.step, CMD_*.step and STEP_DONE.step
// are the step modulo 65536 (6553.6 s at 10 Hz, shorter than a long mission). Both sides compare
// modulo 65536, so step 0 after 65535 is a new step, and only a tick identical to the last one is
// a retransmission. And GUIDANCE_EVENT goes out in exactly the steps whose mode changed.
#include <gtest/gtest.h>

#include "frames.hpp"
#include "glider.h"
#include "lockstep.hpp"

namespace {
std::uint32_t no_cost(bool) { return 0; }

struct Answer {
    int n = 0;
    gg::bus::CanFrame f[gg::Lockstep::max_out];
    int count(std::uint32_t id) const {
        int c = 0;
        for (int i = 0; i < n; ++i) c += f[i].id == id;
        return c;
    }
    std::uint16_t done_step() const {
        glider_step_done_t d;
        glider_step_done_unpack(&d, f[n - 1].data, 8);
        return d.step;
    }
};

Answer tick(gg::Lockstep& ls, const gg::bus::CanFrame& t) {
    Answer a;
    a.n = ls.on_frame(t, a.f);
    return a;
}
}  // namespace

TEST(Lockstep, StepNumbersWrapModulo65536) {
    gg::Config cfg;
    gg::Lockstep ls(cfg, no_cost);
    gg::bus::Transmitter plant;
    const std::uint32_t first = 65533;
    gg::bus::CanFrame last{};
    for (std::uint32_t k = first; k < first + 6; ++k) {  // 65533, 65534, 65535, 0, 1, 2
        const auto step = static_cast<std::uint16_t>(k & 0xFFFFu);
        last = plant.sim_tick(k * 100u, step);
        const Answer a = tick(ls, last);
        ASSERT_GE(a.n, 5);
        EXPECT_EQ(a.f[a.n - 1].id, GLIDER_STEP_DONE_FRAME_ID);
        EXPECT_EQ(a.done_step(), step);
        glider_cmd_mass_t m;
        glider_cmd_mass_unpack(&m, a.f[0].data, 8);
        EXPECT_EQ(m.step, step);
        EXPECT_EQ(ls.steps(), k - first + 1) << "step " << step << " was taken for a retransmission";
    }
    EXPECT_EQ(ls.retransmits(), 0u);
    EXPECT_EQ(ls.rx_stats().repeat, 0u);
    // The same tick again (its answer was lost): answered again, no step.
    const Answer again = tick(ls, last);
    EXPECT_EQ(again.done_step(), 2);
    EXPECT_EQ(ls.steps(), 6u);
    EXPECT_EQ(ls.retransmits(), 1u);
}

TEST(Lockstep, GuidanceEventOnlyInStepsThatChangeMode) {
    gg::Config cfg;
    gg::Lockstep ls(cfg, no_cost);
    gg::bus::Transmitter plant;
    std::uint16_t transitions = 0;
    int events = 0;
    for (std::uint32_t k = 0; k < 150; ++k) {  // ticks only: no depth, so INIT holds, then aborts
        const Answer a = tick(ls, plant.sim_tick(k * 100u, static_cast<std::uint16_t>(k)));
        const bool changed = ls.outputs().transitions != transitions;
        EXPECT_EQ(a.count(GLIDER_GUIDANCE_EVENT_FRAME_ID), changed ? 1 : 0) << "step " << k;
        if (changed) {
            glider_guidance_event_t e;
            for (int i = 0; i < a.n; ++i)
                if (a.f[i].id == GLIDER_GUIDANCE_EVENT_FRAME_ID) glider_guidance_event_unpack(&e, a.f[i].data, 8);
            EXPECT_EQ(e.transitions, ls.outputs().transitions);
            EXPECT_EQ(e.to_mode, static_cast<std::uint8_t>(ls.outputs().mode));
            EXPECT_EQ(e.reason, static_cast<std::uint8_t>(ls.outputs().last_reason));
            ++events;
        }
        transitions = ls.outputs().transitions;
    }
    EXPECT_EQ(events, 1);  // INIT -> ABORT (depth stale) after hold_time: it never dives blind
    EXPECT_EQ(ls.outputs().mode, gg::Mode::ABORT);
    EXPECT_EQ(ls.outputs().last_reason, gg::Reason::STALE_DEPTH);
}
