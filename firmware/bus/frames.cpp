#include "frames.hpp"

#include <cmath>

#include "../generated/dbc_ranges.hpp"
#include "clamp.hpp"
#include "crc8.hpp"
#include "glider.h"
#include "params.hpp"

namespace gg::bus {

namespace {
// Receiver counter slots, one per safety frame the firmware receives.
int rx_slot(std::uint32_t id) {
    switch (id) {
        case GLIDER_SIM_TICK_FRAME_ID: return 0;
        case GLIDER_NAV_DEPTH_FRAME_ID: return 1;
        case GLIDER_NAV_ATTITUDE_FRAME_ID: return 2;
        case GLIDER_NAV_FLOW_FRAME_ID: return 3;
        case GLIDER_NAV_GPS_FRAME_ID: return 4;
        case GLIDER_ACT_FEEDBACK_FRAME_ID: return 5;
        case GLIDER_CURRENT_HINT_FRAME_ID: return 6;
        case GLIDER_NAV_HEADING_FRAME_ID: return 7;
        case GLIDER_NAV_GPS_NORTH_FRAME_ID: return 8;
        case GLIDER_MISSION_HEADER_FRAME_ID: return 9;
        case GLIDER_MISSION_BAND_FRAME_ID: return 10;
        case GLIDER_MISSION_WAYPOINT_FRAME_ID: return 11;
        case GLIDER_MISSION_PRIORS_FRAME_ID: return 12;
        case GLIDER_MISSION_POLAR_FRAME_ID: return 13;
        default: return -1;
    }
}
// Transmitter counter slots (any frame ID of the set).
unsigned tx_slot(std::uint32_t id) {
    switch (id) {
        case GLIDER_SIM_TICK_FRAME_ID: return 0;
        case GLIDER_NAV_DEPTH_FRAME_ID: return 1;
        case GLIDER_NAV_ATTITUDE_FRAME_ID: return 2;
        case GLIDER_NAV_FLOW_FRAME_ID: return 3;
        case GLIDER_NAV_GPS_FRAME_ID: return 4;
        case GLIDER_ACT_FEEDBACK_FRAME_ID: return 5;
        case GLIDER_CURRENT_HINT_FRAME_ID: return 6;
        case GLIDER_CMD_MASS_FRAME_ID: return 7;
        case GLIDER_CMD_PUMP_FRAME_ID: return 8;
        case GLIDER_STEP_DONE_FRAME_ID: return 9;
        case GLIDER_GUIDANCE_EVENT_FRAME_ID: return 10;
        case GLIDER_CMD_RUDDER_FRAME_ID: return 11;
        case GLIDER_GUIDANCE_NAV_FRAME_ID: return 12;
        case GLIDER_GUIDANCE_DAC_FRAME_ID: return 13;
        case GLIDER_NAV_HEADING_FRAME_ID: return 14;
        case GLIDER_NAV_GPS_NORTH_FRAME_ID: return 15;
        case GLIDER_MISSION_ACK_FRAME_ID: return 16;
        case GLIDER_GUIDANCE_ID_FRAME_ID: return 17;
        case GLIDER_GUIDANCE_POLAR_FRAME_ID: return 18;
        default: return 19;
    }
}
void stamp(Sample& s, float value, bool valid, float t) {
    s.value = value;
    s.valid = valid && std::isfinite(value);
    s.stamp = t;
}
// cantools' C encoders wrap out-of-range values and truncate toward zero, where its Python
// encoder rounds: check the physical range, then round to the nearest raw value (the LSB and
// offset come from the generated decoder, so no DBC fact is restated here). A value in range is
// moved by half an LSB away from the offset and truncated: at the range's end that is the end's
// raw value (the half LSB beyond it truncates back), where truncating the value itself lost an LSB
// to float rounding (1.023f / 0.001 = 1022.9999: 1.022).
template <typename Raw, typename Enc, typename Dec, typename InRange>
Raw encode_checked(float v, Enc enc, Dec dec, InRange in_range, std::uint32_t& oor) {
    if (!std::isfinite(v) || !in_range(v)) { ++oor; return enc(0.0f); }
    const float offset = dec(static_cast<Raw>(0));
    const float half_lsb = 0.5f * (dec(static_cast<Raw>(1)) - offset);
    return enc(v + (v >= offset ? half_lsb : -half_lsb));
}
#define GG_ENC(var, msg, sig, v)                                                                  \
    encode_checked<decltype(var.sig)>(v, glider_##msg##_##sig##_encode, glider_##msg##_##sig##_decode, \
                                      glider_##msg##_##sig##_is_in_phys_range, out_of_range_)
}  // namespace

bool Receiver::sequence_ok(int slot, std::uint8_t counter) {
    const std::int8_t prev = last_[slot];
    last_[slot] = static_cast<std::int8_t>(counter);
    if (prev < 0) return true;
    const int jump = (counter - prev) & 0xF;
    if (jump == 0) { ++stats_.repeat; return false; }
    if (jump == 1) return true;
    ++stats_.gap;  // frames were lost: this one is accepted, and the sequence goes on from it
    if (jump <= max_counter_jump) return true;
    ++stats_.out_of_sequence;  // too far ahead (or an old frame): rejected, resynchronised
    return false;
}

bool Receiver::check(const CanFrame& f) {
    const int slot = rx_slot(f.id);
    if (slot < 0) { ++stats_.unknown_id; return false; }
    if (f.dlc != 8) { ++stats_.bad_length; return false; }
    if (frame_crc(f.id, f.data) != f.data[7]) { ++stats_.bad_crc; return false; }
    if (!sequence_ok(slot, static_cast<std::uint8_t>(f.data[6] & 0x0Fu))) return false;
    ++stats_.ok;
    return true;
}

bool Receiver::accept(const CanFrame& f, float t, Inputs& in, Tick& tick) {
    if (!check(f)) return false;
    switch (f.id) {
        case GLIDER_SIM_TICK_FRAME_ID: {
            glider_sim_tick_t m;
            glider_sim_tick_unpack(&m, f.data, 8);
            tick.received = true;
            tick.step = m.step;
            tick.sim_time = static_cast<float>(m.sim_time_ms / 1000u) + static_cast<float>(m.sim_time_ms % 1000u) * 1e-3f;
            break;
        }
        case GLIDER_NAV_DEPTH_FRAME_ID: {
            glider_nav_depth_t m;
            glider_nav_depth_unpack(&m, f.data, 8);
            stamp(in.depth, glider_nav_depth_depth_decode(m.depth), m.valid != 0, t);
            break;
        }
        case GLIDER_NAV_ATTITUDE_FRAME_ID: {
            glider_nav_attitude_t m;
            glider_nav_attitude_unpack(&m, f.data, 8);
            stamp(in.pitch, glider_nav_attitude_pitch_decode(m.pitch), m.valid != 0, t);
            stamp(in.pitch_rate, glider_nav_attitude_pitch_rate_decode(m.pitch_rate), m.valid != 0, t);
            break;
        }
        case GLIDER_NAV_FLOW_FRAME_ID: {
            glider_nav_flow_t m;
            glider_nav_flow_unpack(&m, f.data, 8);
            stamp(in.flow_speed, glider_nav_flow_speed_decode(m.speed), m.valid != 0, t);
            stamp(in.flow_aoa, glider_nav_flow_aoa_decode(m.aoa), m.valid != 0, t);
            break;
        }
        case GLIDER_NAV_GPS_FRAME_ID: {
            glider_nav_gps_t m;
            glider_nav_gps_unpack(&m, f.data, 8);
            stamp(in.gps_x, glider_nav_gps_x_decode(m.x), m.valid != 0, t);
            break;
        }
        case GLIDER_NAV_HEADING_FRAME_ID: {
            glider_nav_heading_t m;
            glider_nav_heading_unpack(&m, f.data, 8);
            stamp(in.heading, glider_nav_heading_heading_decode(m.heading), m.valid != 0, t);
            break;
        }
        case GLIDER_NAV_GPS_NORTH_FRAME_ID: {
            glider_nav_gps_north_t m;
            glider_nav_gps_north_unpack(&m, f.data, 8);
            stamp(in.gps_y, glider_nav_gps_north_y_decode(m.y), m.valid != 0, t);
            break;
        }
        case GLIDER_ACT_FEEDBACK_FRAME_ID: {
            glider_act_feedback_t m;
            glider_act_feedback_unpack(&m, f.data, 8);
            stamp(in.mass_position, glider_act_feedback_mass_position_decode(m.mass_position), m.valid != 0, t);
            stamp(in.pump_volume, glider_act_feedback_pump_volume_decode(m.pump_volume), m.valid != 0, t);
            break;
        }
        case GLIDER_CURRENT_HINT_FRAME_ID: {
            glider_current_hint_t m;
            glider_current_hint_unpack(&m, f.data, 8);
            stamp(in.hint_u_c, glider_current_hint_u_c_decode(m.u_c), m.valid_u != 0, t);
            stamp(in.hint_w_c, glider_current_hint_w_c_decode(m.w_c), m.valid_w != 0, t);
            const float sigma = glider_current_hint_sigma_decode(m.sigma);
            in.hint_sigma = sigma > params::hint_sigma_floor ? sigma : params::hint_sigma_floor;
            break;
        }
        default: break;  // a mission frame: the lockstep's mission loader reads it
    }
    return true;
}

std::uint8_t Transmitter::next_counter(std::uint32_t id) {
    std::uint8_t& c = counters_[tx_slot(id)];
    const std::uint8_t out = c;
    c = static_cast<std::uint8_t>((c + 1u) & 0x0Fu);
    return out;
}

void Transmitter::set_counter(std::uint32_t id, std::uint8_t next) { counters_[tx_slot(id)] = static_cast<std::uint8_t>(next & 0x0Fu); }

// A safety frame of DBC message struct m: packed by cantools' generated `pack`, then counter and CRC.
template <class M, class Pack>
CanFrame Transmitter::sealed(std::uint32_t id, const M& m, Pack pack) {
    CanFrame f;
    f.id = id;
    pack(f.data, &m, 8);
    seal(f);
    return f;
}

void Transmitter::seal(CanFrame& f) {
    f.dlc = 8;
    f.data[6] = static_cast<std::uint8_t>((f.data[6] & 0xF0u) | next_counter(f.id));
    f.data[7] = frame_crc(f.id, f.data);
}

#define GG_PACK(msg, ID, frame, m) \
    do { (frame).id = ID; glider_##msg##_pack((frame).data, &(m), 8); } while (0)

CanFrame Transmitter::sim_tick(std::uint32_t sim_time_ms, std::uint16_t step) {
    glider_sim_tick_t m{};
    m.sim_time_ms = sim_time_ms;
    m.step = step;
    return sealed(GLIDER_SIM_TICK_FRAME_ID, m, glider_sim_tick_pack);
}

CanFrame Transmitter::nav_depth(float depth, bool valid) {
    glider_nav_depth_t m{};
    m.depth = GG_ENC(m, nav_depth, depth, depth);
    m.valid = valid ? 1u : 0u;
    return sealed(GLIDER_NAV_DEPTH_FRAME_ID, m, glider_nav_depth_pack);
}

CanFrame Transmitter::nav_attitude(float pitch, float pitch_rate, bool valid) {
    glider_nav_attitude_t m{};
    m.pitch = GG_ENC(m, nav_attitude, pitch, pitch);
    m.pitch_rate = GG_ENC(m, nav_attitude, pitch_rate, pitch_rate);
    m.valid = valid ? 1u : 0u;
    return sealed(GLIDER_NAV_ATTITUDE_FRAME_ID, m, glider_nav_attitude_pack);
}

CanFrame Transmitter::nav_flow(float speed, float aoa, bool valid) {
    glider_nav_flow_t m{};
    m.speed = GG_ENC(m, nav_flow, speed, speed);
    m.aoa = GG_ENC(m, nav_flow, aoa, aoa);
    m.valid = valid ? 1u : 0u;
    return sealed(GLIDER_NAV_FLOW_FRAME_ID, m, glider_nav_flow_pack);
}

CanFrame Transmitter::nav_gps(float x, bool valid) {
    glider_nav_gps_t m{};
    m.x = GG_ENC(m, nav_gps, x, x);
    m.valid = valid ? 1u : 0u;
    return sealed(GLIDER_NAV_GPS_FRAME_ID, m, glider_nav_gps_pack);
}

CanFrame Transmitter::nav_heading(float heading, bool valid) {
    glider_nav_heading_t m{};
    m.heading = GG_ENC(m, nav_heading, heading, heading);
    m.valid = valid ? 1u : 0u;
    return sealed(GLIDER_NAV_HEADING_FRAME_ID, m, glider_nav_heading_pack);
}

CanFrame Transmitter::nav_gps_north(float y, bool valid) {
    glider_nav_gps_north_t m{};
    m.y = GG_ENC(m, nav_gps_north, y, y);
    m.valid = valid ? 1u : 0u;
    return sealed(GLIDER_NAV_GPS_NORTH_FRAME_ID, m, glider_nav_gps_north_pack);
}

CanFrame Transmitter::act_feedback(float mass_position, float pump_volume, bool valid) {
    glider_act_feedback_t m{};
    m.mass_position = GG_ENC(m, act_feedback, mass_position, mass_position);
    m.pump_volume = GG_ENC(m, act_feedback, pump_volume, pump_volume);
    m.valid = valid ? 1u : 0u;
    return sealed(GLIDER_ACT_FEEDBACK_FRAME_ID, m, glider_act_feedback_pack);
}

CanFrame Transmitter::current_hint(float u_c, float w_c, float sigma, bool valid_u, bool valid_w) {
    glider_current_hint_t m{};
    m.u_c = GG_ENC(m, current_hint, u_c, u_c);
    m.w_c = GG_ENC(m, current_hint, w_c, w_c);
    m.sigma = GG_ENC(m, current_hint, sigma, sigma);
    m.valid_u = valid_u ? 1u : 0u;
    m.valid_w = valid_w ? 1u : 0u;
    return sealed(GLIDER_CURRENT_HINT_FRAME_ID, m, glider_current_hint_pack);
}

CanFrame Transmitter::cmd_mass(float mass_position, std::uint16_t step) {
    glider_cmd_mass_t m{};
    m.mass_position = GG_ENC(m, cmd_mass, mass_position, mass_position);
    m.step = step;
    return sealed(GLIDER_CMD_MASS_FRAME_ID, m, glider_cmd_mass_pack);
}

CanFrame Transmitter::cmd_pump(float pump_volume, bool drop_weight, std::uint16_t step) {
    glider_cmd_pump_t m{};
    m.pump_volume = GG_ENC(m, cmd_pump, pump_volume, pump_volume);
    m.drop_weight = drop_weight ? 1u : 0u;
    m.step = step;
    return sealed(GLIDER_CMD_PUMP_FRAME_ID, m, glider_cmd_pump_pack);
}

CanFrame Transmitter::mission_ack(const MissionAck& a) {
    glider_mission_ack_t m{};
    m.reason = static_cast<std::uint8_t>(a.reason);
    m.version = static_cast<std::uint8_t>(a.version & 0x0Fu);
    m.waypoints = static_cast<std::uint8_t>(a.waypoints & 0x1Fu);
    m.block_crc = a.block_crc;
    return sealed(GLIDER_MISSION_ACK_FRAME_ID, m, glider_mission_ack_pack);
}

CanFrame Transmitter::step_done(std::uint16_t step, std::uint32_t cost_ns) {
    glider_step_done_t m{};
    m.step = step;
    m.cost = cost_ns;
    return sealed(GLIDER_STEP_DONE_FRAME_ID, m, glider_step_done_pack);
}

// What the vehicle has learnt (GUIDANCE_ID), in MISSION_PRIORS' terms: the drag as a fraction of
// the file's C_D0 less 1, the ballast offset, their sigmas; saturated at the DBC's ends (a report
// is never dropped for its range). Not valid once the estimator has diverged or is not finite: the
// next mission must not start from it.
CanFrame Transmitter::guidance_id(const Outputs& out) {
    namespace dbc = gg::generated::dbc;
    const bool finite = std::isfinite(out.C_D0_est) && std::isfinite(out.C_D0_sigma) &&
                        std::isfinite(out.ballast_est) && std::isfinite(out.ballast_sigma);
    const bool diverged = (out.flags & FLAG_ESTIMATOR_DIVERGED) != 0u;
    glider_guidance_id_t m{};
    if (finite) {
        const float C_D0 = gg::generated::vehicle::C_D0;
        m.drag = GG_ENC(m, guidance_id, drag, clampf(out.C_D0_est / C_D0 - 1.0f, dbc::guidance_id_drag_min, dbc::guidance_id_drag_max));
        m.drag_sigma = GG_ENC(m, guidance_id, drag_sigma, clampf(out.C_D0_sigma / C_D0, 0.0f, dbc::guidance_id_drag_sigma_max));
        m.ballast = GG_ENC(m, guidance_id, ballast, clampf(out.ballast_est, dbc::guidance_id_ballast_min, dbc::guidance_id_ballast_max));
        m.ballast_sigma = GG_ENC(m, guidance_id, ballast_sigma, clampf(out.ballast_sigma, 0.0f, dbc::guidance_id_ballast_sigma_max));
    }
    m.valid = finite && !diverged ? 1u : 0u;
    return sealed(GLIDER_GUIDANCE_ID_FRAME_ID, m, glider_guidance_id_pack);
}

// The polar's shape it flies (GUIDANCE_POLAR), in MISSION_POLAR's terms: K and the lift slope as
// fractions of the file's less 1, their sigmas; saturated at the DBC's ends, not valid as GUIDANCE_ID.
CanFrame Transmitter::guidance_polar(const Outputs& out) {
    namespace dbc = gg::generated::dbc;
    const bool finite = std::isfinite(out.K_est) && std::isfinite(out.K_sigma) && std::isfinite(out.lift_scale_est) &&
                        std::isfinite(out.lift_sigma);
    const bool diverged = (out.flags & FLAG_ESTIMATOR_DIVERGED) != 0u;
    glider_guidance_polar_t m{};
    if (finite) {
        const float K = gg::generated::vehicle::K;
        m.k = GG_ENC(m, guidance_polar, k, clampf(out.K_est / K - 1.0f, dbc::guidance_polar_k_min, dbc::guidance_polar_k_max));
        m.k_sigma = GG_ENC(m, guidance_polar, k_sigma, clampf(out.K_sigma, 0.0f, dbc::guidance_polar_k_sigma_max));
        m.lift = GG_ENC(m, guidance_polar, lift, clampf(out.lift_scale_est - 1.0f, dbc::guidance_polar_lift_min, dbc::guidance_polar_lift_max));
        m.lift_sigma = GG_ENC(m, guidance_polar, lift_sigma, clampf(out.lift_sigma, 0.0f, dbc::guidance_polar_lift_sigma_max));
    }
    m.valid = finite && !diverged ? 1u : 0u;
    return sealed(GLIDER_GUIDANCE_POLAR_FRAME_ID, m, glider_guidance_polar_pack);
}

int Transmitter::encode_outputs(const Outputs& out, std::uint16_t step, CanFrame* frames, int max) {
    if (max < 4) return 0;
    frames[0] = cmd_mass(out.mass_cmd, step);
    frames[1] = cmd_pump(out.pump_volume_cmd, out.drop_weight, step);
    glider_guidance_status_t s{};
    s.mode = static_cast<std::uint8_t>(out.mode);
    s.dive_index = static_cast<std::uint8_t>(out.dive_index & 0x0Fu);
    set_status_flags(s, out.flags);
    s.theta_target = GG_ENC(s, guidance_status, theta_target, out.theta_target);
    s.c_l_target = GG_ENC(s, guidance_status, c_l_target, out.C_L_target);
    s.transitions = static_cast<std::uint8_t>(out.transitions & 0xFFu);
    GG_PACK(guidance_status, GLIDER_GUIDANCE_STATUS_FRAME_ID, frames[2], s);
    frames[2].dlc = 8;
    glider_guidance_est_t e{};
    e.u_c_est = GG_ENC(e, guidance_est, u_c_est, out.u_c_est);
    e.w_c_est = GG_ENC(e, guidance_est, w_c_est, out.w_c_est);
    // Uncertainties beyond the DBC's sigma range are reported saturated at its end.
    constexpr float sigma_max = gg::generated::dbc::guidance_est_u_c_sigma_max;
    e.u_c_sigma = GG_ENC(e, guidance_est, u_c_sigma, out.u_c_sigma < sigma_max ? out.u_c_sigma : sigma_max);
    e.w_c_sigma = GG_ENC(e, guidance_est, w_c_sigma, out.w_c_sigma < sigma_max ? out.w_c_sigma : sigma_max);
    e.alpha_est = GG_ENC(e, guidance_est, alpha_est, out.alpha_est);
    GG_PACK(guidance_est, GLIDER_GUIDANCE_EST_FRAME_ID, frames[3], e);
    frames[3].dlc = 8;
    int n = 4;
    if (out.navigating && max >= n + 3) {  // a waypoint mission: the rudder and the navigation state
        glider_cmd_rudder_t r{};
        r.rudder = GG_ENC(r, cmd_rudder, rudder, out.rudder_cmd);
        r.step = step;
        frames[n++] = sealed(GLIDER_CMD_RUDDER_FRAME_ID, r, glider_cmd_rudder_pack);
        glider_guidance_nav_t g{};
        g.waypoint = static_cast<std::uint8_t>(out.waypoint & 0x0F);
        g.reached = static_cast<std::uint8_t>(out.waypoints_reached & 0x1F);  // 5 bits: all 16 reached is 16, not 0
        g.heading_target = GG_ENC(g, guidance_nav, heading_target, out.heading_target);
        constexpr float xt_max = gg::generated::dbc::guidance_nav_cross_track_max;  // reported saturated
        g.cross_track = GG_ENC(g, guidance_nav, cross_track, out.cross_track > xt_max ? xt_max : (out.cross_track < -xt_max ? -xt_max : out.cross_track));
        frames[n++] = sealed(GLIDER_GUIDANCE_NAV_FRAME_ID, g, glider_guidance_nav_pack);
        glider_guidance_dac_t d{};
        d.dac_east = GG_ENC(d, guidance_dac, dac_east, out.dac_east);
        d.dac_north = GG_ENC(d, guidance_dac, dac_north, out.dac_north);
        d.surfacings = static_cast<std::uint8_t>(out.dac_count & 0xFF);
        frames[n++] = sealed(GLIDER_GUIDANCE_DAC_FRAME_ID, d, glider_guidance_dac_pack);
    }
    // GUIDANCE_POLAR half a cycle after GUIDANCE_ID: a step sends one of the two at most (lockstep max_out)
    static_assert(gg::generated::dbc::guidance_polar_cycle_steps == gg::generated::dbc::guidance_id_cycle_steps);
    if (id_due_ == 0 && max >= n + 1) frames[n++] = guidance_id(out);
    if (id_due_ == gg::generated::dbc::guidance_id_cycle_steps / 2 && max >= n + 1) frames[n++] = guidance_polar(out);
    if (++id_due_ >= gg::generated::dbc::guidance_id_cycle_steps) id_due_ = 0;
    if (out.transitions == last_transitions_ || max < n + 1) return n;
    // The mode changed in this step: say from what, to what and why (GUIDANCE_EVENT, an event
    // frame). Several changes in one step show as a jump of the transition count.
    glider_guidance_event_t ev{};
    ev.transitions = out.transitions;
    ev.from_mode = static_cast<std::uint8_t>(static_cast<std::uint8_t>(last_mode_) & 0x0Fu);
    ev.to_mode = static_cast<std::uint8_t>(static_cast<std::uint8_t>(out.mode) & 0x0Fu);
    ev.reason = static_cast<std::uint8_t>(out.last_reason);
    ev.dive_index = out.dive_index;
    frames[n] = sealed(GLIDER_GUIDANCE_EVENT_FRAME_ID, ev, glider_guidance_event_pack);
    last_transitions_ = out.transitions;
    last_mode_ = out.mode;
    return n + 1;
}

}  // namespace gg::bus
