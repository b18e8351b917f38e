// Property tests: random, hostile inputs never yield a NaN or out-of-limit command.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "guidance_loop.hpp"
#include "heap_guard.hpp"
#include "sim_helpers.hpp"
#include "vehicle_params.hpp"

namespace vp = gg::generated::vehicle;

namespace {
struct Rng {
    std::uint64_t s;
    std::uint32_t next() { s = s * 6364136223846793005ull + 1442695040888963407ull; return static_cast<std::uint32_t>(s >> 33); }
    float uniform(float lo, float hi) { return lo + (hi - lo) * static_cast<float>(next() & 0xFFFFFF) / 16777216.0f; }
    // A hostile value: usually plausible, sometimes NaN, inf, huge or negative.
    float hostile(float lo, float hi) {
        switch (next() % 10) {
            case 0: return std::numeric_limits<float>::quiet_NaN();
            case 1: return (next() & 1) ? std::numeric_limits<float>::infinity() : -std::numeric_limits<float>::infinity();
            case 2: return uniform(-1e6f, 1e6f);
            default: return uniform(lo, hi);
        }
    }
    gg::Sample sample(float lo, float hi, float t) {
        gg::Sample s;
        s.value = hostile(lo, hi);
        s.valid = (next() % 8) != 0;
        s.stamp = (next() % 6 == 0) ? hostile(t - 20.0f, t + 5.0f) : t;
        return s;
    }
};
}  // namespace

TEST(Robustness, HostileInputsNeverGiveNaNOrOutOfLimitCommands) {
    const long before = heap_guard::allocations();  // the fault paths allocate nothing either
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
        Rng r{seed};
        gg::Config cfg;
        cfg.target_depth = 50.0f;
        gg::GuidanceLoop loop(cfg);
        gg::Outputs out;
        float last_mass = 0.0f, last_pump = -vp::m_net_nominal / vp::rho;
        for (int i = 0; i < 5000; ++i) {
            const float t = 0.1f * static_cast<float>(i);
            gg::Inputs in;
            in.t = t;
            in.depth = r.sample(-1.0f, 120.0f, t);
            in.pitch = r.sample(-0.8f, 0.8f, t);
            in.pitch_rate = r.sample(-0.1f, 0.1f, t);
            in.flow_speed = r.sample(0.0f, 1.0f, t);
            in.flow_aoa = r.sample(-0.2f, 0.2f, t);
            in.gps_x = r.sample(-1e4f, 1e4f, t);
            in.mass_position = r.sample(-0.09f, 0.09f, t);
            in.pump_volume = r.sample(-3.1e-4f, 3.1e-4f, t);
            in.hint_u_c = r.sample(-0.5f, 0.5f, t);
            in.hint_w_c = r.sample(-0.2f, 0.2f, t);
            in.hint_sigma = r.hostile(0.0f, 0.3f);
            loop.step(in, out);
            ASSERT_TRUE(std::isfinite(out.mass_cmd) && std::isfinite(out.pump_volume_cmd)) << "seed " << seed << " step " << i;
            ASSERT_GE(out.mass_cmd, vp::mm_r1x_min);
            ASSERT_LE(out.mass_cmd, vp::mm_r1x_max);
            ASSERT_GE(out.pump_volume_cmd, vp::pump_volume_min);
            ASSERT_LE(out.pump_volume_cmd, vp::pump_volume_max);
            if (i > 0) {  // the first command starts at the measured actuator position
                ASSERT_LE(std::fabs(out.mass_cmd - last_mass), vp::mm_speed_max * cfg.dt * 1.0001f);
                ASSERT_LE(std::fabs(out.pump_volume_cmd - last_pump), vp::pump_rate_max * cfg.dt * 1.0001f);
            }
            ASSERT_TRUE(std::isfinite(out.u_c_est) && std::isfinite(out.w_c_est));
            last_mass = out.mass_cmd;
            last_pump = out.pump_volume_cmd;
        }
    }
    EXPECT_EQ(heap_guard::allocations() - before, 0);
}

TEST(Robustness, NeverCommandsAlphaPastStallInTheGlide) {
    // Closed loop with the kinematic stand-in: the target alpha stays within C_L_max / C_L_alpha
    // (the seed's bound, just below stall) in every current the table covers and beyond.
    for (float u : {-0.6f, -0.3f, 0.0f, 0.25f}) {
        for (float w : {-0.12f, 0.0f, 0.25f}) {
            gg::GuidanceLoop loop;
            test::Kinematic k;
            gg::Outputs out;
            gg::Inputs in;
            for (int i = 0; i < 3000; ++i) {
                in = k.inputs();
                in.hint_u_c = {u, k.t, true};
                in.hint_w_c = {w, k.t, true};
                in.hint_sigma = 0.01f;
                loop.step(in, out);
                k.advance(out, 0.1f);
                ASSERT_LE(std::fabs(out.alpha_target), vp::alpha_stall + 1e-6f);
            }
        }
    }
}
