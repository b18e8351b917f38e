// A mission uploaded over the bus (issue 12): MISSION_HEADER starts a block, MISSION_BAND,
// MISSION_PRIORS (format 2: the identification's priors) and one MISSION_WAYPOINT per waypoint
// complete it (after the header, the band and the priors anywhere among the waypoints; one ID's
// frames in their counter's order), and the block CRC
// over them all (interfaces/glider.dbc) says they belong together. A complete block is checked
// like any mission (check_mission) and answered with MISSION_ACK: accepted, or refused with the
// reason. An upload is taken before the first step only; a refused or incomplete one blocks the
// mission (nothing is flown) until a good one arrives. Fixed size, no heap.
#pragma once

#include <cstdint>

#include "frames.hpp"
#include "mission.hpp"

namespace gg::bus {

bool is_mission_frame(std::uint32_t id);

class MissionLoader {
public:
    enum class State : std::uint8_t { NONE, RECEIVING, ACCEPTED, REFUSED };

    // One mission frame that passed the receiver's checks (CRC-8, counter). Returns true when the
    // block is complete, or can no longer be: `ack` then says accepted or why not, and once
    // accepted mission() is `base` with the block's fields. started: a step has run.
    bool feed(const CanFrame& f, const Config& base, bool started, MissionAck& ack);
    // At a tick: true when an upload blocks the flight (refused, or still incomplete: then it is
    // refused INCOMPLETE), with the answer in `ack`.
    bool blocks_flight(MissionAck& ack);
    State state() const { return state_; }
    const Config& mission() const { return mission_; }
    const MissionAck& ack() const { return ack_; }  // of the last block

private:
    bool refuse(Refusal r, MissionAck& ack);
    bool complete(const Config& base, MissionAck& ack);
    void decode_priors(Priors& p) const;

    static constexpr int payload = 6;  // data bytes 0..5 of a frame: its signals (6: counter, 7: CRC)
    State state_ = State::NONE;
    MissionAck ack_{};                 // of the block being received, or of the last one
    std::uint8_t header_[4] = {};      // the header's bytes 0..3 (the CRC's first part)
    std::uint8_t band_[payload] = {};
    std::uint8_t priors_[payload] = {};
    std::uint8_t waypoints_[NavConfig::max_waypoints][payload] = {};
    std::uint32_t seen_ = 0;           // bit i: waypoint i received
    std::uint8_t polar_[payload] = {};
    bool have_band_ = false, have_priors_ = false, have_polar_ = false;
    Config mission_{};
};

}  // namespace gg::bus
