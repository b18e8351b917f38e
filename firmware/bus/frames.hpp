// CAN frames <-> guidance Inputs/Outputs, on top of the C codec cantools generates from
// interfaces/glider.dbc. Safety frames are checked (CRC, rolling counter) and rejected frames
// are counted, never used.
#pragma once

#include <cstdint>

#include "../generated/dbc_ranges.hpp"
#include "../generated/mission_spec.hpp"
#include "types.hpp"

namespace gg::bus {

struct CanFrame {
    std::uint32_t id = 0;
    std::uint8_t dlc = 0;
    std::uint8_t data[8] = {};
};

// ok counts accepted frames. gap counts counter jumps: a jump of 2..max_counter_jump is frames lost
// on the way, and the frame after them is accepted (AUTOSAR E2E's "OK, some lost"); a longer jump
// may be an old frame and is rejected, and the receiver resynchronises on it.
struct RxStats {
    std::uint32_t ok = 0, bad_crc = 0, repeat = 0, gap = 0, out_of_sequence = 0, unknown_id = 0, bad_length = 0;
    std::uint32_t rejected() const { return bad_crc + repeat + out_of_sequence + unknown_id + bad_length; }
};
inline constexpr int max_counter_jump = gg::generated::dbc::max_counter_jump;  // GGMaxCounterJump in the DBC

struct Tick {
    bool received = false;
    std::uint16_t step = 0;
    float sim_time = 0.0f;  // s
};

// The answer to a mission upload (mission_upload.hpp): accepted, or why not.
struct MissionAck {
    Refusal reason = Refusal::ACCEPTED;
    std::uint8_t version = 0, waypoints = 0;
    std::uint16_t block_crc = 0;
};

class Receiver {
public:
    // Applies one frame to `in`, stamping samples with time t. Returns false if rejected.
    bool accept(const CanFrame& f, float t, Inputs& in, Tick& tick);
    // The checks alone (known ID, length, CRC, counter), counted in stats(): true if the frame may be used.
    bool check(const CanFrame& f);
    const RxStats& stats() const { return stats_; }
private:
    bool sequence_ok(int slot, std::uint8_t counter);
    std::int8_t last_[14] = {-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1};
    RxStats stats_{};
};

// Encodes frames, each safety frame with the next rolling counter and its CRC. The firmware
// sends CMD_MASS, CMD_PUMP, GUIDANCE_STATUS, GUIDANCE_EST and STEP_DONE (and in a waypoint
// mission CMD_RUDDER, GUIDANCE_NAV and GUIDANCE_DAC; GUIDANCE_ID in the first step and every
// guidance_id_cycle_steps after, GUIDANCE_POLAR half a cycle after it; GUIDANCE_EVENT in a step that changes the mode); the plant-side
// encoders serve tests and the on-target self-test.
class Transmitter {
public:
    int encode_outputs(const Outputs& out, std::uint16_t step, CanFrame* frames, int max);
    CanFrame step_done(std::uint16_t step, std::uint32_t cost_ns);
    CanFrame mission_ack(const MissionAck& a);
    CanFrame sim_tick(std::uint32_t sim_time_ms, std::uint16_t step);
    CanFrame nav_depth(float depth, bool valid);
    CanFrame nav_attitude(float pitch, float pitch_rate, bool valid);
    CanFrame nav_flow(float speed, float aoa, bool valid);
    CanFrame nav_gps(float x, bool valid);
    CanFrame nav_heading(float heading, bool valid);
    CanFrame nav_gps_north(float y, bool valid);
    CanFrame act_feedback(float mass_position, float pump_volume, bool valid);
    CanFrame current_hint(float u_c, float w_c, float sigma, bool valid_u, bool valid_w);
    CanFrame cmd_mass(float mass_position, std::uint16_t step);
    CanFrame cmd_pump(float pump_volume, bool drop_weight, std::uint16_t step);
    CanFrame guidance_id(const Outputs& out);  // sent by encode_outputs every guidance_id_cycle_steps
    CanFrame guidance_polar(const Outputs& out);  // and this half a cycle later
    void set_counter(std::uint32_t id, std::uint8_t next);  // tests: force the next counter
    std::uint32_t out_of_range() const { return out_of_range_; }
private:
    std::uint8_t next_counter(std::uint32_t id);
    void seal(CanFrame& f);  // writes the CRC into byte 7
    template <class M, class Pack>
    CanFrame sealed(std::uint32_t id, const M& m, Pack pack);
    std::uint8_t counters_[20] = {};
    std::uint32_t out_of_range_ = 0;
    std::uint16_t last_transitions_ = 0;  // GUIDANCE_EVENT: the mode change already reported
    Mode last_mode_ = Mode::INIT;
    int id_due_ = 0;  // steps until GUIDANCE_ID is due again (0: this step)
};

}  // namespace gg::bus
