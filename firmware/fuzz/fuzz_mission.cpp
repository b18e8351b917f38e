// libFuzzer target: mission uploads (issue 12) into the lockstep. Input: records of 8 bytes
// (kind, data bytes 0..5, option). kind % 6: 0 MISSION_HEADER, 1 MISSION_BAND, 2 MISSION_PRIORS,
// 3 MISSION_WAYPOINT, 4 SIM_TICK, 5 MISSION_POLAR. The harness gives each frame the next counter of its ID and a good CRC-8, so the
// fuzzer explores the block itself rather than the frame checks fuzz_lockstep covers; a header whose
// option is odd gets the block CRC of the frames that follow it, so accepted blocks are reached too.
// Properties: an accepted mission obeys check_mission; while an upload is refused or incomplete a
// tick is answered with MISSION_ACK and STEP_DONE only and no step runs; commands stay finite and
// inside their limits.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "crc16.hpp"
#include "crc8.hpp"
#include "glider.h"
#include "lockstep.hpp"
#include "vehicle_params.hpp"

namespace {
std::uint32_t no_cost(bool) { return 0; }
namespace vp = gg::generated::vehicle;
constexpr std::size_t rec = 8;
constexpr int kinds = 6;
constexpr std::uint32_t ids[kinds] = {GLIDER_MISSION_HEADER_FRAME_ID, GLIDER_MISSION_BAND_FRAME_ID,
                                      GLIDER_MISSION_PRIORS_FRAME_ID, GLIDER_MISSION_WAYPOINT_FRAME_ID,
                                      GLIDER_SIM_TICK_FRAME_ID,       GLIDER_MISSION_POLAR_FRAME_ID};
constexpr int tick = 4;

// The block CRC the firmware computes for the header at record h: the last band, the last priors, the
// last polar and the last of each waypoint index among the records after it (up to the next header), as the
// receiver keeps them.
std::uint16_t block_crc_after(const std::uint8_t* data, std::size_t size, std::size_t h) {
    const int n = (data[h + 1] >> 4) | ((data[h + 2] & 0x01) << 4);
    const std::uint8_t* band = nullptr;
    const std::uint8_t* priors = nullptr;
    const std::uint8_t* polar = nullptr;
    const std::uint8_t* wp[16] = {};
    for (std::size_t i = h + rec; i + rec <= size && data[i] % kinds != 0; i += rec) {
        if (data[i] % kinds == 1) band = data + i + 1;
        if (data[i] % kinds == 2) priors = data + i + 1;
        if (data[i] % kinds == 5) polar = data + i + 1;
        if (data[i] % kinds == 3) wp[data[i + 1] & 0x0F] = data + i + 1;
    }
    std::uint16_t crc = gg::bus::crc16_ccitt(data + h + 1, 4);
    if (band != nullptr) crc = gg::bus::crc16_ccitt(band, 6, crc);
    if (priors != nullptr) crc = gg::bus::crc16_ccitt(priors, 6, crc);
    if (polar != nullptr) crc = gg::bus::crc16_ccitt(polar, 6, crc);
    for (int k = 0; k < n && k < 16; ++k)
        if (wp[k] != nullptr) crc = gg::bus::crc16_ccitt(wp[k], 6, crc);
    return crc;
}

void check_commands(const gg::Outputs& o) {
    if (!std::isfinite(o.mass_cmd) || o.mass_cmd < vp::mm_r1x_min || o.mass_cmd > vp::mm_r1x_max) std::abort();
    if (!std::isfinite(o.pump_volume_cmd) || o.pump_volume_cmd < vp::pump_volume_min ||
        o.pump_volume_cmd > vp::pump_volume_max) std::abort();
    if (!std::isfinite(o.rudder_cmd)) std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static gg::Config cfg;
    gg::Lockstep ls(cfg, no_cost);
    gg::bus::CanFrame out[gg::Lockstep::max_out];
    std::uint8_t counter[kinds] = {};
    std::uint16_t step = 0;
    for (std::size_t i = 0; i + rec <= size; i += rec) {
        const int kind = data[i] % kinds;
        gg::bus::CanFrame f;
        f.id = ids[kind];
        f.dlc = 8;
        for (int k = 0; k < 6; ++k) f.data[k] = data[i + 1 + k];
        if (kind == tick) {  // a tick: sim time and step in sequence, whatever the record says
            glider_sim_tick_t t{};
            t.step = step;
            t.sim_time_ms = 100u * step;
            glider_sim_tick_pack(f.data, &t, 8);
            ++step;
        }
        if (kind == 0 && (data[i + 7] & 1u)) {
            const std::uint16_t crc = block_crc_after(data, size, i);
            f.data[4] = static_cast<std::uint8_t>(crc & 0xFFu);
            f.data[5] = static_cast<std::uint8_t>(crc >> 8);
        }
        f.data[6] = counter[kind];
        counter[kind] = static_cast<std::uint8_t>((counter[kind] + 1u) & 0x0Fu);
        f.data[7] = gg::bus::frame_crc(f.id, f.data);
        const std::uint32_t steps_before = ls.steps();
        const bool blocked_before = ls.mission().state() == gg::bus::MissionLoader::State::RECEIVING ||
                                    ls.mission().state() == gg::bus::MissionLoader::State::REFUSED;
        const int n = ls.on_frame(f, out);
        if (n < 0 || n > gg::Lockstep::max_out) std::abort();
        if (kind != tick) {
            if (n > 1) std::abort();  // an upload frame is answered by MISSION_ACK alone, or not at all
            if (n == 1 && out[0].id != GLIDER_MISSION_ACK_FRAME_ID) std::abort();
            if (ls.mission().state() == gg::bus::MissionLoader::State::ACCEPTED &&
                gg::check_mission(ls.config()) != gg::Refusal::ACCEPTED) std::abort();
            continue;
        }
        if (steps_before == 0 && blocked_before) {  // nothing may be flown
            if (n != 2 || out[0].id != GLIDER_MISSION_ACK_FRAME_ID || out[1].id != GLIDER_STEP_DONE_FRAME_ID ||
                ls.steps() != 0) std::abort();
            continue;
        }
        if (n > 0 && ls.steps() > steps_before) check_commands(ls.outputs());
    }
    return 0;
}
