#include "mission_upload.hpp"

#include "crc16.hpp"
#include "glider.h"
#include "params.hpp"

namespace gg::bus {

namespace {
// A kept payload (data bytes 0..5) as its message: the generated unpacker reads a whole 8-byte frame.
template <class M, int N, class Unpack>
M unpacked(const std::uint8_t (&kept)[N], Unpack unpack) {
    static_assert(N <= 8, "a payload is part of one frame");
    std::uint8_t frame[8] = {};
    for (int i = 0; i < N; ++i) frame[i] = kept[i];
    M m{};
    unpack(&m, frame, 8);
    return m;
}
}  // namespace

bool is_mission_frame(std::uint32_t id) {
    return id == GLIDER_MISSION_HEADER_FRAME_ID || id == GLIDER_MISSION_BAND_FRAME_ID || id == GLIDER_MISSION_PRIORS_FRAME_ID ||
           id == GLIDER_MISSION_POLAR_FRAME_ID || id == GLIDER_MISSION_WAYPOINT_FRAME_ID;
}

bool MissionLoader::refuse(Refusal r, MissionAck& ack) {
    state_ = State::REFUSED;
    ack_.reason = r;
    ack = ack_;
    return true;
}

bool MissionLoader::feed(const CanFrame& f, const Config& base, bool started, MissionAck& ack) {
    if (f.id == GLIDER_MISSION_HEADER_FRAME_ID) {  // a new block, whatever came before
        glider_mission_header_t h;
        glider_mission_header_unpack(&h, f.data, 8);
        ack_ = MissionAck{Refusal::ACCEPTED, h.version, h.waypoints, h.block_crc};
        for (int i = 0; i < 4; ++i) header_[i] = f.data[i];
        seen_ = 0;
        have_band_ = have_priors_ = have_polar_ = false;
        state_ = State::RECEIVING;
        if (started) return refuse(Refusal::STARTED, ack);
        if (h.version != params::mission_format_version) return refuse(Refusal::VERSION, ack);
        if (h.waypoints > NavConfig::max_waypoints) return refuse(Refusal::WAYPOINT_COUNT, ack);
        return complete(base, ack);
    }
    if (state_ != State::RECEIVING) return false;  // no block open: a stray frame, not used
    if (f.id == GLIDER_MISSION_BAND_FRAME_ID) {
        for (int i = 0; i < payload; ++i) band_[i] = f.data[i];
        have_band_ = true;
    } else if (f.id == GLIDER_MISSION_PRIORS_FRAME_ID) {
        for (int i = 0; i < payload; ++i) priors_[i] = f.data[i];
        have_priors_ = true;
    } else if (f.id == GLIDER_MISSION_POLAR_FRAME_ID) {
        for (int i = 0; i < payload; ++i) polar_[i] = f.data[i];
        have_polar_ = true;
    } else {
        glider_mission_waypoint_t w;
        glider_mission_waypoint_unpack(&w, f.data, 8);
        if (w.index >= ack_.waypoints) return refuse(Refusal::WAYPOINT_INDEX, ack);
        for (int i = 0; i < payload; ++i) waypoints_[w.index][i] = f.data[i];
        seen_ |= 1u << w.index;
    }
    return complete(base, ack);
}

// The block is complete once the band, the priors, the polar and every waypoint are in: then its CRC, then the
// mission's rules.
bool MissionLoader::complete(const Config& base, MissionAck& ack) {
    const int n = ack_.waypoints;
    if (!have_band_ || !have_priors_ || !have_polar_ || seen_ != (n >= 32 ? 0xFFFFFFFFu : (1u << n) - 1u)) return false;
    std::uint16_t crc = crc16_ccitt(header_, 4);
    crc = crc16_ccitt(band_, payload, crc);
    crc = crc16_ccitt(priors_, payload, crc);
    crc = crc16_ccitt(polar_, payload, crc);
    for (int i = 0; i < n; ++i) crc = crc16_ccitt(waypoints_[i], payload, crc);
    if (crc != ack_.block_crc) return refuse(Refusal::BLOCK_CRC, ack);

    glider_mission_header_t h;
    std::uint8_t frame[8] = {header_[0], header_[1], header_[2], header_[3], 0, 0, 0, 0};
    glider_mission_header_unpack(&h, frame, 8);
    const auto b = unpacked<glider_mission_band_t>(band_, glider_mission_band_unpack);
    Config c = base;
    c.target_depth = glider_mission_band_depth_max_decode(b.depth_max);
    c.depth_min = glider_mission_band_depth_min_decode(b.depth_min);
    c.nav.capture_radius = glider_mission_band_capture_radius_decode(b.capture_radius);
    c.dives = h.dives;
    c.yos_per_surfacing = h.yos;
    c.identify_polar = h.identify_polar != 0;
    c.guidance = static_cast<Guidance>(h.guidance);
    c.nav.straight = h.steering == GLIDER_MISSION_HEADER_STEERING_STRAIGHT_CHOICE;
    c.nav.count = n;
    decode_priors(c.priors);
    for (int i = 0; i < n; ++i) {
        const auto w = unpacked<glider_mission_waypoint_t>(waypoints_[i], glider_mission_waypoint_unpack);
        c.nav.waypoints[i].east = glider_mission_waypoint_east_decode(w.east);
        c.nav.waypoints[i].north = glider_mission_waypoint_north_decode(w.north);
    }
    const Refusal r = check_mission(c);
    if (r != Refusal::ACCEPTED) return refuse(r, ack);
    mission_ = c;
    state_ = State::ACCEPTED;
    ack_.reason = Refusal::ACCEPTED;
    ack = ack_;
    return true;
}

// The priors of the vehicle's identification: MISSION_PRIORS (drag, ballast) and MISSION_POLAR (K, lift).
void MissionLoader::decode_priors(Priors& p) const {
    const auto m = unpacked<glider_mission_priors_t>(priors_, glider_mission_priors_unpack);
    p.drag = glider_mission_priors_drag_decode(m.drag);
    p.drag_sigma = glider_mission_priors_drag_sigma_decode(m.drag_sigma);
    p.ballast = glider_mission_priors_ballast_decode(m.ballast);
    p.ballast_sigma = glider_mission_priors_ballast_sigma_decode(m.ballast_sigma);
    const auto q = unpacked<glider_mission_polar_t>(polar_, glider_mission_polar_unpack);
    p.K = glider_mission_polar_k_decode(q.k);
    p.K_sigma = glider_mission_polar_k_sigma_decode(q.k_sigma);
    p.lift = glider_mission_polar_lift_decode(q.lift);
    p.lift_sigma = glider_mission_polar_lift_sigma_decode(q.lift_sigma);
}

bool MissionLoader::blocks_flight(MissionAck& ack) {
    if (state_ == State::RECEIVING) refuse(Refusal::INCOMPLETE, ack);
    ack = ack_;
    return state_ == State::REFUSED;
}

}  // namespace gg::bus
