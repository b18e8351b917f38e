// CAN codec: the same bytes as cantools (shared vectors), CRC/counter rejection, SLCAN.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "can_vectors.hpp"
#include "dbc_ranges.hpp"
#include "vehicle_params.hpp"
#include "crc8.hpp"
#include "frames.hpp"
#include "glider.h"
#include "slcan.hpp"

namespace cv = gg::generated::can_vectors;
using gg::bus::CanFrame;

namespace {
const cv::Vector& vec(std::uint32_t id) {
    for (const auto& v : cv::frames) if (v.id == id) return v;
    return cv::frames[0];
}
CanFrame from(const cv::Vector& v) {
    CanFrame f;
    f.id = v.id;
    f.dlc = 8;
    std::memcpy(f.data, v.data, 8);
    return f;
}
void expect_bytes(const CanFrame& f, const cv::Vector& v) {
    EXPECT_EQ(f.id, v.id);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(f.data[i], v.data[i]) << "byte " << i << " of 0x" << std::hex << v.id;
}
}  // namespace

TEST(Bus, Crc8J1850CheckValue) {
    const std::uint8_t msg[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
    EXPECT_EQ(gg::bus::crc8_j1850(msg, 9) ^ 0xFFu, 0x4Bu);  // the catalogued SAE J1850 check value
}

TEST(Bus, SameBytesAsCantools) {
    gg::bus::Transmitter tx;
    auto enc = [&](std::uint32_t id) { tx.set_counter(id, vec(id).counter); };
    enc(GLIDER_NAV_DEPTH_FRAME_ID);      expect_bytes(tx.nav_depth(37.25f, true), vec(GLIDER_NAV_DEPTH_FRAME_ID));
    enc(GLIDER_NAV_ATTITUDE_FRAME_ID);   expect_bytes(tx.nav_attitude(-0.3245f, 0.01234f, true), vec(GLIDER_NAV_ATTITUDE_FRAME_ID));
    enc(GLIDER_NAV_FLOW_FRAME_ID);       expect_bytes(tx.nav_flow(0.3561f, 0.0814f, true), vec(GLIDER_NAV_FLOW_FRAME_ID));
    enc(GLIDER_NAV_GPS_FRAME_ID);        expect_bytes(tx.nav_gps(-1234.56f, true), vec(GLIDER_NAV_GPS_FRAME_ID));
    enc(GLIDER_ACT_FEEDBACK_FRAME_ID);   expect_bytes(tx.act_feedback(0.02661f, -2.4343e-4f, true), vec(GLIDER_ACT_FEEDBACK_FRAME_ID));
    enc(GLIDER_CURRENT_HINT_FRAME_ID);   expect_bytes(tx.current_hint(-0.2f, 0.05f, 0.02f, true, false), vec(GLIDER_CURRENT_HINT_FRAME_ID));
    enc(GLIDER_SIM_TICK_FRAME_ID);       expect_bytes(tx.sim_tick(123400u, 1234u), vec(GLIDER_SIM_TICK_FRAME_ID));
    enc(GLIDER_CMD_MASS_FRAME_ID);       expect_bytes(tx.cmd_mass(-0.0312f, 77u), vec(GLIDER_CMD_MASS_FRAME_ID));
    enc(GLIDER_CMD_PUMP_FRAME_ID);       expect_bytes(tx.cmd_pump(2.4343e-4f, true, 77u), vec(GLIDER_CMD_PUMP_FRAME_ID));
    enc(GLIDER_STEP_DONE_FRAME_ID);      expect_bytes(tx.step_done(77u, 48211u), vec(GLIDER_STEP_DONE_FRAME_ID));
    gg::Outputs learnt;
    const float C_D0 = gg::generated::vehicle::C_D0;
    learnt.C_D0_est = 1.123f * C_D0;
    learnt.C_D0_sigma = 0.031f * C_D0;
    learnt.ballast_est = 2.85e-5f;
    learnt.ballast_sigma = 3.6e-6f;
    enc(GLIDER_GUIDANCE_ID_FRAME_ID);    expect_bytes(tx.guidance_id(learnt), vec(GLIDER_GUIDANCE_ID_FRAME_ID));
}

// GUIDANCE_ID: in the first step and every guidance_id_cycle_steps; saturated, never NaN; not
// valid once the estimator has diverged or is not finite (the next mission must not start there).
TEST(Bus, GuidanceIdIsCyclicSaturatedAndInvalidWhenDiverged) {
    gg::bus::Transmitter tx;
    gg::Outputs out;
    out.C_D0_est = gg::generated::vehicle::C_D0 * 3.0f;  // +200 %: beyond the DBC's +102.3 %
    out.C_D0_sigma = 0.01f;
    out.ballast_sigma = 1e-5f;
    const int cycle = gg::generated::dbc::guidance_id_cycle_steps;
    std::vector<int> sent;
    for (int step = 0; step < 2 * cycle + 1; ++step) {
        CanFrame f[9];
        const int n = tx.encode_outputs(out, static_cast<std::uint16_t>(step), f, 9);
        for (int i = 0; i < n; ++i) {
            if (f[i].id != GLIDER_GUIDANCE_ID_FRAME_ID) continue;
            sent.push_back(step);
            glider_guidance_id_t m{};
            ASSERT_EQ(glider_guidance_id_unpack(&m, f[i].data, 8), 0);
            EXPECT_FLOAT_EQ(static_cast<float>(glider_guidance_id_drag_decode(m.drag)), 1.023f);
            EXPECT_EQ(m.valid, 1u);
        }
    }
    EXPECT_EQ(sent, (std::vector<int>{0, cycle, 2 * cycle}));
    glider_guidance_id_t m{};
    out.flags = gg::FLAG_ESTIMATOR_DIVERGED;
    CanFrame f = tx.guidance_id(out);
    ASSERT_EQ(glider_guidance_id_unpack(&m, f.data, 8), 0);
    EXPECT_EQ(m.valid, 0u);
    out.flags = 0;
    out.ballast_est = std::nanf("");
    f = tx.guidance_id(out);
    ASSERT_EQ(glider_guidance_id_unpack(&m, f.data, 8), 0);
    EXPECT_EQ(m.valid, 0u);
    EXPECT_EQ(m.drag, 0);
    EXPECT_EQ(tx.out_of_range(), 0u);  // saturated, not counted as an encoding fault
}

TEST(Bus, DecodesCantoolsFrames) {
    gg::bus::Receiver rx;
    gg::Inputs in;
    gg::bus::Tick tick;
    ASSERT_TRUE(rx.accept(from(vec(GLIDER_NAV_DEPTH_FRAME_ID)), 5.0f, in, tick));
    EXPECT_NEAR(in.depth.value, 37.25f, 0.005f);
    EXPECT_TRUE(in.depth.valid);
    EXPECT_FLOAT_EQ(in.depth.stamp, 5.0f);
    ASSERT_TRUE(rx.accept(from(vec(GLIDER_NAV_ATTITUDE_FRAME_ID)), 5.0f, in, tick));
    EXPECT_NEAR(in.pitch.value, -0.3245f, 5e-5f);
    EXPECT_NEAR(in.pitch_rate.value, 0.01234f, 1e-5f);
    ASSERT_TRUE(rx.accept(from(vec(GLIDER_ACT_FEEDBACK_FRAME_ID)), 5.0f, in, tick));
    EXPECT_NEAR(in.pump_volume.value, -2.4343e-4f, 5e-9f);
    ASSERT_TRUE(rx.accept(from(vec(GLIDER_CURRENT_HINT_FRAME_ID)), 5.0f, in, tick));
    EXPECT_NEAR(in.hint_u_c.value, -0.2f, 5e-5f);
    EXPECT_TRUE(in.hint_u_c.valid);
    EXPECT_FALSE(in.hint_w_c.valid);
    ASSERT_TRUE(rx.accept(from(vec(GLIDER_SIM_TICK_FRAME_ID)), 5.0f, in, tick));
    EXPECT_TRUE(tick.received);
    EXPECT_EQ(tick.step, 1234u);
    EXPECT_NEAR(tick.sim_time, 123.4f, 1e-3f);
    EXPECT_EQ(rx.stats().ok, 5u);
    EXPECT_EQ(rx.stats().rejected(), 0u);
}

TEST(Bus, RejectsAndCountsBadCrcRepeatGapUnknown) {
    gg::bus::Receiver rx;
    gg::bus::Transmitter tx;
    gg::Inputs in;
    gg::bus::Tick tick;
    CanFrame a = tx.nav_depth(10.0f, true);
    ASSERT_TRUE(rx.accept(a, 0.0f, in, tick));
    EXPECT_FALSE(rx.accept(a, 0.1f, in, tick));           // the same counter again: a repeat
    EXPECT_EQ(rx.stats().repeat, 1u);
    CanFrame b = tx.nav_depth(11.0f, true);
    b.data[0] ^= 0x01u;                                    // one flipped bit
    EXPECT_FALSE(rx.accept(b, 0.2f, in, tick));
    EXPECT_EQ(rx.stats().bad_crc, 1u);
    EXPECT_NEAR(in.depth.value, 10.0f, 0.01f);             // the corrupt value was not used
    tx.nav_depth(12.0f, true);                             // lost on the bus
    EXPECT_TRUE(rx.accept(tx.nav_depth(13.0f, true), 0.3f, in, tick));   // counter jumped: a gap, but a good frame
    EXPECT_EQ(rx.stats().gap, 1u);
    EXPECT_NEAR(in.depth.value, 13.0f, 0.01f);             // one lost frame costs one frame, not two
    EXPECT_TRUE(rx.accept(tx.nav_depth(14.0f, true), 0.4f, in, tick));
    for (int k = 0; k < 8; ++k) tx.nav_depth(15.0f, true);  // 8 lost: a jump of 9 may be an old frame
    EXPECT_FALSE(rx.accept(tx.nav_depth(16.0f, true), 0.5f, in, tick));
    EXPECT_EQ(rx.stats().out_of_sequence, 1u);
    EXPECT_TRUE(rx.accept(tx.nav_depth(17.0f, true), 0.6f, in, tick));   // resynchronised on it
    CanFrame u;
    u.id = 0x555;
    u.dlc = 8;
    EXPECT_FALSE(rx.accept(u, 0.5f, in, tick));
    EXPECT_EQ(rx.stats().unknown_id, 1u);
    CanFrame s = tx.nav_depth(15.0f, true);
    s.dlc = 7;
    EXPECT_FALSE(rx.accept(s, 0.6f, in, tick));
    EXPECT_EQ(rx.stats().bad_length, 1u);
}

TEST(Bus, OutOfRangeValuesAreNotWrapped) {
    gg::bus::Transmitter tx;
    gg::bus::Receiver rx;
    gg::Inputs in;
    gg::bus::Tick tick;
    rx.accept(tx.nav_depth(5000.0f, true), 0.0f, in, tick);  // beyond the DBC's 645 m
    EXPECT_EQ(tx.out_of_range(), 1u);
    EXPECT_LT(in.depth.value, 1.0f);  // encoded as 0 (offset -10 -> -10 m), never wrapped to a plausible depth
}

TEST(Bus, SlcanRoundTripAndMalformedLines) {
    gg::bus::Transmitter tx;
    const CanFrame f = tx.cmd_mass(0.01f, 3u);
    char buf[32];
    const int n = gg::bus::slcan_format(f, buf);
    EXPECT_EQ(buf[0], 't');
    EXPECT_EQ(buf[n - 1], '\r');
    gg::bus::SlcanParser p;
    CanFrame g;
    int r = 0;
    for (int i = 0; i < n; ++i) r = p.feed(buf[i], g);
    ASSERT_EQ(r, 1);
    EXPECT_EQ(g.id, f.id);
    EXPECT_EQ(std::memcmp(g.data, f.data, 8), 0);
    const char* bad = "t2008ZZ\r";
    for (const char* c = bad; *c; ++c) r = p.feed(*c, g);
    EXPECT_EQ(r, -1);
    EXPECT_EQ(p.malformed(), 1u);
    for (const char* c = "O\r"; *c; ++c) r = p.feed(*c, g);
    EXPECT_EQ(r, 2);
    for (const char* c = "t8800\r"; *c; ++c) r = p.feed(*c, g);  // id 0x880 is not an 11-bit id
    EXPECT_EQ(r, -1);
    EXPECT_EQ(p.malformed(), 2u);
    for (const char* c = "t7FF0\r"; *c; ++c) r = p.feed(*c, g);  // 0x7FF is
    EXPECT_EQ(r, 1);
    EXPECT_EQ(g.id, 0x7FFu);
}
