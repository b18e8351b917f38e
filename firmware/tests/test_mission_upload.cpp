// Missions uploaded over the bus (issue 12): the block glider_tools.mission_block encodes (from
// the DBC, by cantools) is decoded into the mission it describes; a block that is corrupt,
// inconsistent or incomplete is refused with its reason and nothing is flown.
#include <gtest/gtest.h>

#include <limits>

#include "../generated/can_vectors.hpp"
#include "crc8.hpp"
#include "crc16.hpp"
#include "frames.hpp"
#include "glider.h"
#include "lockstep.hpp"
#include "mission_upload.hpp"

namespace {
namespace cv = gg::generated::can_vectors;
constexpr int block_frames = static_cast<int>(sizeof(cv::mission_block) / sizeof(cv::mission_block[0]));
// The block's order as glider_tools.mission_block sends it (checked by TheBlockIsSentInItsOrder)
constexpr int kHeader = 0, kBand = 1, kPriors = 2, kPolar = 3, kWaypoint0 = 4;

std::uint32_t no_cost(bool) { return 0; }

gg::bus::CanFrame frame(const cv::Vector& v) {
    gg::bus::CanFrame f;
    f.id = v.id;
    f.dlc = 8;
    for (int i = 0; i < 8; ++i) f.data[i] = v.data[i];
    return f;
}

// Sends the block's frames (edit: changes frame i before it goes; the CRC-8 is made good again, so
// only the block's own checks can find the change). Returns the MISSION_ACK reason, or -1 if none.
template <class Edit>
int upload(gg::Lockstep& ls, Edit edit, int skip = -1) {
    int reason = -1;
    for (int i = 0; i < block_frames; ++i) {
        if (i == skip) continue;
        gg::bus::CanFrame f = frame(cv::mission_block[i]);
        if (edit(i, f)) f.data[7] = gg::bus::frame_crc(f.id, f.data);
        gg::bus::CanFrame out[gg::Lockstep::max_out];
        const int n = ls.on_frame(f, out);
        if (n == 0) continue;
        EXPECT_EQ(n, 1);
        EXPECT_EQ(out[0].id, GLIDER_MISSION_ACK_FRAME_ID);
        EXPECT_EQ(out[0].data[7], gg::bus::frame_crc(out[0].id, out[0].data));
        glider_mission_ack_t a;
        glider_mission_ack_unpack(&a, out[0].data, 8);
        reason = a.reason;
    }
    return reason;
}
bool unchanged(int, gg::bus::CanFrame&) { return false; }

int reason(gg::Refusal r) { return static_cast<int>(r); }

// The first tick after the upload: the number of frames answered and whether the loop stepped.
int first_tick(gg::Lockstep& ls, gg::bus::CanFrame* out) {
    gg::bus::Transmitter plant;
    return ls.on_frame(plant.sim_tick(0, 0), out);
}
}  // namespace

TEST(Crc16, CcittFalseCheckValue) {
    const std::uint8_t digits[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
    EXPECT_EQ(gg::bus::crc16_ccitt(digits, 9), 0x29B1u);  // the catalogue's check value of CRC-16/CCITT-FALSE
}

TEST(MissionUpload, TheEncodedBlockIsTheMissionItDescribes) {
    gg::Config base;
    gg::Lockstep ls(base, no_cost);
    EXPECT_EQ(upload(ls, unchanged), reason(gg::Refusal::ACCEPTED));
    const gg::Config& c = ls.config();
    // codegen.py MISSION_VECTOR; the waypoint LSB is 0.5 m, so x.5 m survives exactly
    EXPECT_FLOAT_EQ(c.target_depth, 100.0f);
    EXPECT_FLOAT_EQ(c.depth_min, 5.0f);
    EXPECT_FLOAT_EQ(c.nav.capture_radius, 100.0f);
    EXPECT_EQ(c.dives, 12);
    EXPECT_EQ(c.yos_per_surfacing, 3);
    EXPECT_EQ(c.guidance, gg::Guidance::OPTIMAL);
    EXPECT_FALSE(c.nav.straight);
    ASSERT_EQ(c.nav.count, 3);
    EXPECT_FLOAT_EQ(c.nav.waypoints[0].east, 1500.0f);
    EXPECT_FLOAT_EQ(c.nav.waypoints[0].north, 0.0f);
    EXPECT_FLOAT_EQ(c.nav.waypoints[1].north, 1500.5f);
    EXPECT_FLOAT_EQ(c.nav.waypoints[2].east, -250.5f);
    EXPECT_FLOAT_EQ(c.nav.waypoints[2].north, 1500.0f);
    // the priors: LSB 0.001 of C_D0 and 1e-7 m^3, exact to float
    EXPECT_NEAR(c.priors.drag, 0.12f, 1e-6f);
    EXPECT_NEAR(c.priors.drag_sigma, 0.05f, 1e-6f);
    EXPECT_NEAR(c.priors.ballast, -15e-6f, 1e-11f);
    EXPECT_NEAR(c.priors.ballast_sigma, 5e-6f, 1e-11f);
    // the polar's shape (MISSION_POLAR): LSB 0.001, exact to float
    EXPECT_NEAR(c.priors.K, 0.14f, 1e-6f);
    EXPECT_NEAR(c.priors.K_sigma, 0.04f, 1e-6f);
    EXPECT_NEAR(c.priors.lift, -0.09f, 1e-6f);
    EXPECT_NEAR(c.priors.lift_sigma, 0.03f, 1e-6f);
    EXPECT_TRUE(c.priors.polar_known()) << "a carried fit is flown from the start";
    gg::bus::CanFrame out[gg::Lockstep::max_out];
    const int n = first_tick(ls, out);
    EXPECT_EQ(ls.steps(), 1u);
    EXPECT_GE(n, 8) << "a waypoint mission's step sends the rudder and the navigation frames";
}

TEST(MissionUpload, TheBlockIsSentInItsOrder) {
    ASSERT_EQ(block_frames, kWaypoint0 + 3);
    EXPECT_EQ(cv::mission_block[kHeader].id, GLIDER_MISSION_HEADER_FRAME_ID);
    EXPECT_EQ(cv::mission_block[kBand].id, GLIDER_MISSION_BAND_FRAME_ID);
    EXPECT_EQ(cv::mission_block[kPriors].id, GLIDER_MISSION_PRIORS_FRAME_ID);
    EXPECT_EQ(cv::mission_block[kPolar].id, GLIDER_MISSION_POLAR_FRAME_ID);
    for (int i = kWaypoint0; i < block_frames; ++i) EXPECT_EQ(cv::mission_block[i].id, GLIDER_MISSION_WAYPOINT_FRAME_ID);
}

// The frames of one ID keep their counter's order (a frame from the past is refused), but the band,
// the priors and the waypoints may interleave in any way after the header.
TEST(MissionUpload, TheBandMayComeAfterTheWaypoints) {
    gg::Lockstep ls(gg::Config{}, no_cost);
    gg::bus::CanFrame out[gg::Lockstep::max_out];
    int n = 0;
    for (int i : {kHeader, kWaypoint0, kWaypoint0 + 1, kPolar, kWaypoint0 + 2, kPriors, kBand})
        n = ls.on_frame(frame(cv::mission_block[i]), out);
    EXPECT_EQ(n, 1);
    EXPECT_EQ(ls.mission().state(), gg::bus::MissionLoader::State::ACCEPTED);
}

TEST(MissionUpload, ACorruptedFrameIsDroppedAndTheBlockNeverCompletes) {
    gg::Lockstep ls(gg::Config{}, no_cost);
    // A flipped bit with the CRC-8 left as sent: the receiver drops the frame (counted).
    EXPECT_EQ(upload(ls, [](int i, gg::bus::CanFrame& f) { if (i == 3) f.data[2] ^= 0x10u; return false; }), -1);
    EXPECT_EQ(ls.rx_stats().bad_crc, 1u);
    gg::bus::CanFrame out[gg::Lockstep::max_out];
    const int n = first_tick(ls, out);
    ASSERT_EQ(n, 2) << "a tick with the block incomplete: the refusal and STEP_DONE, nothing else";
    glider_mission_ack_t a;
    glider_mission_ack_unpack(&a, out[0].data, 8);
    EXPECT_EQ(a.reason, reason(gg::Refusal::INCOMPLETE));
    EXPECT_EQ(out[1].id, GLIDER_STEP_DONE_FRAME_ID);
    EXPECT_EQ(ls.steps(), 0u) << "nothing is flown";
}

TEST(MissionUpload, AChangedWaypointBreaksTheBlockCrc) {
    gg::Lockstep ls(gg::Config{}, no_cost);
    const int r = upload(ls, [](int i, gg::bus::CanFrame& f) { if (i == 2) f.data[3] ^= 0x01u; return i == 2; });
    EXPECT_EQ(r, reason(gg::Refusal::BLOCK_CRC));
    EXPECT_EQ(ls.config().nav.count, 0) << "the configured mission stays";
    gg::bus::CanFrame out[gg::Lockstep::max_out];
    EXPECT_EQ(first_tick(ls, out), 2);
    EXPECT_EQ(ls.steps(), 0u);
}

TEST(MissionUpload, AnotherFormatVersionIsRefused) {
    gg::Lockstep ls(gg::Config{}, no_cost);
    const int r = upload(ls, [](int i, gg::bus::CanFrame& f) {
        if (i == 0) f.data[0] = static_cast<std::uint8_t>((f.data[0] & 0xF0u) | 0x0Fu);
        return i == 0;
    });
    EXPECT_EQ(r, reason(gg::Refusal::VERSION));
}

TEST(MissionUpload, AWaypointBeyondTheCountIsRefused) {
    gg::Lockstep ls(gg::Config{}, no_cost);
    const int r = upload(ls, [](int i, gg::bus::CanFrame& f) {
        if (i == kWaypoint0) f.data[0] = static_cast<std::uint8_t>((f.data[0] & 0xF0u) | 0x05u);  // index 5 of 3
        return i == kWaypoint0;
    });
    EXPECT_EQ(r, reason(gg::Refusal::WAYPOINT_INDEX));
}

TEST(MissionUpload, AMissingWaypointLeavesItIncomplete) {
    gg::Lockstep ls(gg::Config{}, no_cost);
    EXPECT_EQ(upload(ls, unchanged, kWaypoint0 + 1), -1);
    EXPECT_EQ(ls.mission().state(), gg::bus::MissionLoader::State::RECEIVING);
    gg::bus::CanFrame out[gg::Lockstep::max_out];
    EXPECT_EQ(first_tick(ls, out), 2);
    EXPECT_EQ(ls.steps(), 0u);
    // The same block again, whole (new counters): accepted, and the next tick flies.
    EXPECT_EQ(upload(ls, [](int, gg::bus::CanFrame& f) { f.data[6] = static_cast<std::uint8_t>((f.data[6] + 5u) & 0x0Fu); return true; }),
              reason(gg::Refusal::ACCEPTED));
    gg::bus::Transmitter plant;
    plant.set_counter(GLIDER_SIM_TICK_FRAME_ID, 1);
    ls.on_frame(plant.sim_tick(100, 1), out);
    EXPECT_EQ(ls.steps(), 1u);
}

// A consistent block (the CRC made good) with a rule of the mission broken: refused with that rule.
TEST(MissionUpload, AnInconsistentMissionIsRefusedWithItsRule) {
    // depth_min (band bytes 0..1, 0.01 m) at 150 m, below the 100 m target depth: an empty yo band
    auto band_edit = [](std::uint16_t depth_min_raw) {
        return [depth_min_raw](int i, gg::bus::CanFrame& f) {
            if (i == 1) { f.data[0] = static_cast<std::uint8_t>(depth_min_raw & 0xFFu); f.data[1] = static_cast<std::uint8_t>(depth_min_raw >> 8); }
            if (i == 0 || i == 1) {  // the header's block CRC over the edited band
                std::uint8_t band[6], hdr[4];
                for (int k = 0; k < 6; ++k) band[k] = cv::mission_block[1].data[k];
                band[0] = static_cast<std::uint8_t>(depth_min_raw & 0xFFu);
                band[1] = static_cast<std::uint8_t>(depth_min_raw >> 8);
                for (int k = 0; k < 4; ++k) hdr[k] = cv::mission_block[0].data[k];
                std::uint16_t crc = gg::bus::crc16_ccitt(band, 6, gg::bus::crc16_ccitt(hdr, 4));
                for (int w = 2; w < block_frames; ++w) crc = gg::bus::crc16_ccitt(cv::mission_block[w].data, 6, crc);
                if (i == 0) { f.data[4] = static_cast<std::uint8_t>(crc & 0xFFu); f.data[5] = static_cast<std::uint8_t>(crc >> 8); }
            }
            return i <= 1;
        };
    };
    {
        gg::Lockstep ls(gg::Config{}, no_cost);
        EXPECT_EQ(upload(ls, band_edit(15000)), reason(gg::Refusal::DEPTH_BAND));
    }
    {
        gg::Lockstep ls(gg::Config{}, no_cost);
        EXPECT_EQ(upload(ls, band_edit(500)), reason(gg::Refusal::ACCEPTED)) << "the edit itself is sound";
    }
}

TEST(MissionUpload, NotTakenOnceTheMissionHasStarted) {
    gg::Lockstep ls(gg::Config{}, no_cost);
    gg::bus::CanFrame out[gg::Lockstep::max_out];
    first_tick(ls, out);
    ASSERT_EQ(ls.steps(), 1u);
    EXPECT_EQ(upload(ls, unchanged), reason(gg::Refusal::STARTED));
    EXPECT_EQ(ls.config().nav.count, 0);
}

TEST(MissionUpload, WithoutAnUploadTheConfiguredMissionFlies) {
    gg::Lockstep ls(gg::Config{}, no_cost);
    gg::bus::CanFrame out[gg::Lockstep::max_out];
    EXPECT_GE(first_tick(ls, out), 5);
    EXPECT_EQ(ls.steps(), 1u);
}

TEST(CheckMission, RulesOfTheMissionSpec) {
    gg::Config c;
    EXPECT_EQ(gg::check_mission(c), gg::Refusal::ACCEPTED);
    c.target_depth = 0.5f;  // below spec target_depth min (1 m)
    EXPECT_EQ(gg::check_mission(c), gg::Refusal::OUT_OF_RANGE);
    c = gg::Config{};
    c.dives = 0;
    EXPECT_EQ(gg::check_mission(c), gg::Refusal::OUT_OF_RANGE);
    c = gg::Config{};
    c.nav.count = 1;
    c.nav.waypoints[0] = gg::Waypoint{1000.0f, 0.0f};
    EXPECT_EQ(gg::check_mission(c), gg::Refusal::ACCEPTED);
    c.nav.waypoints[0].north = std::numeric_limits<float>::quiet_NaN();
    EXPECT_EQ(gg::check_mission(c), gg::Refusal::OUT_OF_RANGE);
    c.nav.waypoints[0].north = 0.0f;
    c.nav.capture_radius = 1.0f;  // spec min 5 m
    EXPECT_EQ(gg::check_mission(c), gg::Refusal::OUT_OF_RANGE);
    c.nav.capture_radius = 100.0f;
    c.depth_min = 120.0f;  // deeper than the 100 m target
    EXPECT_EQ(gg::check_mission(c), gg::Refusal::DEPTH_BAND);
    c = gg::Config{};
    c.priors.drag = 1.5f;  // spec prior_drag max +100 %
    EXPECT_EQ(gg::check_mission(c), gg::Refusal::OUT_OF_RANGE);
    c = gg::Config{};
    c.priors.drag_sigma = 0.0f;  // a certainty the estimator cannot leave
    EXPECT_EQ(gg::check_mission(c), gg::Refusal::OUT_OF_RANGE);
    c = gg::Config{};
    c.priors.ballast = std::numeric_limits<float>::quiet_NaN();
    EXPECT_EQ(gg::check_mission(c), gg::Refusal::OUT_OF_RANGE);
    c = gg::Config{};
    c.priors.K = 0.6f;  // spec prior_K max +50 %
    EXPECT_EQ(gg::check_mission(c), gg::Refusal::OUT_OF_RANGE);
    c = gg::Config{};
    c.priors.lift_sigma = std::numeric_limits<float>::quiet_NaN();
    EXPECT_EQ(gg::check_mission(c), gg::Refusal::OUT_OF_RANGE);
    c = gg::Config{};
    EXPECT_FALSE(c.priors.polar_known()) << "the spec's defaults are the file's shape";
}

// The priors at the spec's edges, as the wire carries them (the raw value Python's encoder rounds to,
// decoded in float), are a mission the rules accept.
TEST(CheckMission, ThePriorsAtTheSpecsEdgesSurviveTheWire) {
    auto wire = [](auto decode, float v) {
        const float lsb = decode(1) - decode(0);
        return decode(static_cast<decltype(std::lround(v))>(std::lround(v / lsb)));
    };
    for (int edge = 0; edge < 2; ++edge) {
        gg::Config c;
        const bool hi = edge == 1;
        c.priors.drag = wire(glider_mission_priors_drag_decode, hi ? gg::spec::prior_drag_max : gg::spec::prior_drag_min);
        c.priors.drag_sigma = wire(glider_mission_priors_drag_sigma_decode,
                                   hi ? gg::spec::prior_drag_sigma_max : gg::spec::prior_drag_sigma_min);
        c.priors.ballast = wire(glider_mission_priors_ballast_decode, hi ? gg::spec::prior_ballast_max : gg::spec::prior_ballast_min);
        c.priors.ballast_sigma = wire(glider_mission_priors_ballast_sigma_decode,
                                      hi ? gg::spec::prior_ballast_sigma_max : gg::spec::prior_ballast_sigma_min);
        c.priors.K = wire(glider_mission_polar_k_decode, hi ? gg::spec::prior_K_max : gg::spec::prior_K_min);
        c.priors.K_sigma = wire(glider_mission_polar_k_sigma_decode, hi ? gg::spec::prior_K_sigma_max : gg::spec::prior_K_sigma_min);
        c.priors.lift = wire(glider_mission_polar_lift_decode, hi ? gg::spec::prior_lift_max : gg::spec::prior_lift_min);
        c.priors.lift_sigma = wire(glider_mission_polar_lift_sigma_decode,
                                   hi ? gg::spec::prior_lift_sigma_max : gg::spec::prior_lift_sigma_min);
        EXPECT_EQ(gg::check_mission(c), gg::Refusal::ACCEPTED) << (hi ? "max" : "min") << " ballast " << c.priors.ballast;
    }
}

// Without MISSION_PRIORS (format 2 on) or MISSION_POLAR (format 3) the block is incomplete: never flown.
TEST(MissionUpload, ABlockWithoutItsPriorsIsIncomplete) {
    gg::Lockstep ls(gg::Config{}, no_cost);
    gg::bus::CanFrame out[gg::Lockstep::max_out];
    int n = 0;
    for (int i = 0; i < block_frames; ++i)
        if (i != kPriors) n = ls.on_frame(frame(cv::mission_block[i]), out);
    EXPECT_EQ(n, 0);
    EXPECT_EQ(ls.mission().state(), gg::bus::MissionLoader::State::RECEIVING);
    EXPECT_EQ(first_tick(ls, out), 2) << "the refusal (INCOMPLETE) and STEP_DONE";
    EXPECT_EQ(ls.steps(), 0u);
}

TEST(MissionUpload, ABlockWithoutItsPolarIsIncomplete) {
    gg::Lockstep ls(gg::Config{}, no_cost);
    EXPECT_EQ(upload(ls, unchanged, kPolar), -1);
    EXPECT_EQ(ls.mission().state(), gg::bus::MissionLoader::State::RECEIVING);
    gg::bus::CanFrame out[gg::Lockstep::max_out];
    EXPECT_EQ(first_tick(ls, out), 2) << "the refusal (INCOMPLETE) and STEP_DONE";
    EXPECT_EQ(ls.steps(), 0u);
}
