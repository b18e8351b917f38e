#include "guidance_loop.hpp"

#include <cmath>

#include "flight_model.hpp"
#include "params.hpp"
#include "polar_table.hpp"

namespace gg {

namespace vp = gg::generated::vehicle;

namespace {
float clampf(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }
bool finite_in(float x, float lo, float hi) { return std::isfinite(x) && x >= lo && x <= hi; }
std::uint16_t set(std::uint16_t f, Flag b) { return static_cast<std::uint16_t>(f | b); }
constexpr float w_update_period = 1.0f;     // s between vertical-current updates
constexpr float w_meas_sigma = 0.01f;       // m/s, depth-rate residual noise incl. model error
constexpr float settle_time = 40.0f;        // s in a glide mode before residuals are trusted
constexpr float k_guard = 0.5f;             // rad/s^2 per rad of alpha beyond the limit
constexpr float volume_tolerance = 5e-6f;   // m^3 (5 cc)
constexpr float dive_wait_max = 60.0f;      // s of waiting for the nose to come down
constexpr float dive_start_extra_pitch = 0.25f;  // rad steeper than the glide when leaving the surface
constexpr float dive_start_depth = 3.0f;    // m
constexpr float theta_ref_rate = 0.01f;     // rad/s, pitch reference slew toward a flatter glide
constexpr float theta_steepen_rate = 0.05f; // rad/s, toward a steeper one
float net_weight(float pump_volume) { return -vp::rho * pump_volume * vp::g / vp::m_eff; }  // W_m, m/s^2
}  // namespace

GuidanceLoop::GuidanceLoop(const Config& cfg)
    : cfg_(cfg), mass_(0.0f), pump_cmd_(params::dive_volume), pump_target_(params::dive_volume) {}

bool GuidanceLoop::fresh(const Sample& s, float t, float timeout) const {
    return s.valid && std::isfinite(s.value) && std::isfinite(s.stamp) && t - s.stamp <= timeout && s.stamp <= t + 1e-3f;
}

void GuidanceLoop::set_mode(Mode m, Reason r, float t) {
    if (m == mode_) return;
    log_.add(t, mode_, m, r);
    mode_ = m;
    mode_since_ = t;
    last_reason_ = r;
    pitch_.reset();
    theta_ref_ = last_theta_;  // the reference starts where the vehicle is
    climb_check_t_ = t;        // a climb's progress is checked from where it began
    climb_check_depth_ = last_depth_;
}

float GuidanceLoop::glide_mass_command(const Inputs& in, float W_m, bool climb, Outputs& out, std::uint16_t& flags,
                                       float pitch_offset) {
    GlideTarget g = polar_target(est_.u_c(), est_.w_c(), std::fabs(W_m), climb,
                                 est_.finite() ? cfg_.guidance : Guidance::LDMAX);
    if (g.clamped) flags = set(flags, FLAG_TABLE_CLAMPED);
    const float C_L_cap = std::fmin(params::glide_C_L_max, vp::C_L_alpha * alpha_pitch_limit());
    if (std::fabs(g.C_L) > C_L_cap) {  // closer to stall, or to the pitch peak, than pitch control can hold
        g = steady_glide(C_L_cap, std::fabs(W_m), climb);
        flags = set(flags, FLAG_C_L_CAPPED);
    }
    if (g.fallback || !est_.finite()) flags = set(flags, FLAG_LDMAX_FALLBACK);
    // Raising the nose in a dive (lowering it in a climb) is slew-limited to theta_ref_rate: the
    // (L/D)max pitch is next to the maximum of theta(alpha) on the steady family, so a step
    // toward it can overshoot onto the high-alpha glide with the same pitch; a slow reference
    // follows the low branch. Steepening moves away from that branch: unlimited, except on a dive
    // that left the surface from rest, where a +25 -> -40 deg step overshoots to -50 deg (measured)
    // and theta_steepen_rate (about what the 0.4 cm/s mass servo follows) applies.
    const float goal = g.theta + pitch_offset;
    const float d = goal - theta_ref_;
    const bool toward_flat = climb ? d < 0.0f : d > 0.0f;
    if (toward_flat || steep_start_) {
        const float max_move = (toward_flat ? theta_ref_rate : theta_steepen_rate) * cfg_.dt;
        theta_ref_ += clampf(d, -max_move, max_move);
    } else {
        theta_ref_ = goal;
    }
    g.theta = theta_ref_;
    out.C_L_target = g.C_L;
    out.alpha_target = g.alpha;
    out.theta_target = g.theta;
    out.gamma_target = g.gamma_r;
    out.V_target = g.V_r;
    alpha_target_ = g.alpha;
    const SteadyState ss = steady_from_pitch(last_theta_, W_m, std::fabs(g.alpha) > alpha_peak());
    PitchState ps{ss.ok ? ss.V_r : g.V_r, ss.ok ? ss.gamma_r : g.gamma_r, last_theta_, last_q_};
    if (fresh(in.flow_speed, in.t, params::attitude_timeout) && fresh(in.flow_aoa, in.t, params::attitude_timeout) &&
        finite_in(in.flow_speed.value, 0.02f, 3.0f) && finite_in(in.flow_aoa.value, -0.5f, 0.5f)) {
        ps.V_r = in.flow_speed.value;
        ps.gamma_r = last_theta_ - in.flow_aoa.value;
        flags = set(flags, FLAG_FLOW_USED);
    }
    const PitchState reference{g.V_r, g.gamma_r, g.theta, 0.0f};
    float U = pitch_.step(ps, reference, g.theta, g.alpha, W_m, est_.u_c(), est_.w_c(), cfg_.dt, flags);
    const float alpha_est = last_theta_ - ps.gamma_r;
    out.alpha_est = alpha_est;
    const float excess = std::fabs(alpha_est) - params::glide_alpha_limit;
    if (excess > 0.0f) {  // near stall: push the nose toward smaller |alpha|
        U -= (alpha_est > 0.0f ? 1.0f : -1.0f) * k_guard * excess;
        flags = set(flags, FLAG_STALL_GUARD);
    }
    out.U_q = U;
    return mass_from_uq(U, last_theta_);
}

void GuidanceLoop::step(const Inputs& in, Outputs& out) {
    const float t = in.t;
    const float dt = cfg_.dt;
    std::uint16_t flags = 0;

    // 1. Validate inputs: finite, in range, fresh. Invalid ones are never used.
    const bool depth_ok = fresh(in.depth, t, params::depth_timeout) && finite_in(in.depth.value, -5.0f, 2000.0f);
    const bool att_ok = fresh(in.pitch, t, params::attitude_timeout) && fresh(in.pitch_rate, t, params::attitude_timeout) &&
                        finite_in(in.pitch.value, -1.5f, 1.5f) && finite_in(in.pitch_rate.value, -2.0f, 2.0f);
    const bool act_ok = fresh(in.mass_position, t, params::actuator_timeout) && fresh(in.pump_volume, t, params::actuator_timeout) &&
                        finite_in(in.mass_position.value, vp::mm_r1x_min - 0.01f, vp::mm_r1x_max + 0.01f) &&
                        finite_in(in.pump_volume.value, vp::pump_volume_min - 2e-5f, vp::pump_volume_max + 2e-5f);
    if (!started_) {
        last_depth_ok_ = last_att_ok_ = last_act_ok_ = t;
        started_ = true;
        if (act_ok) {  // the first commands start where the actuators are (never a jump later)
            mass_.reset(clampf(in.mass_position.value, vp::mm_r1x_min, vp::mm_r1x_max));
            pump_cmd_ = clampf(in.pump_volume.value, vp::pump_volume_min, vp::pump_volume_max);
        }
    }
    if (depth_ok) { last_depth_ = in.depth.value; last_depth_ok_ = t; } else flags = set(flags, FLAG_DEPTH_STALE);
    if (att_ok) { last_theta_ = in.pitch.value; last_q_ = in.pitch_rate.value; last_att_ok_ = t; } else flags = set(flags, FLAG_ATTITUDE_STALE);
    if (act_ok) last_act_ok_ = t; else flags = set(flags, FLAG_ACTUATOR_STALE);
    const float volume = act_ok ? in.pump_volume.value : pump_cmd_;
    const float W_m = net_weight(volume);

    // External current hints: each new one once.
    if (fresh(in.hint_u_c, t, 5.0f) && in.hint_u_c.stamp != hint_u_stamp_) {
        est_.update_u(in.hint_u_c.value, in.hint_sigma);
        hint_u_stamp_ = in.hint_u_c.stamp;
    }
    if (fresh(in.hint_w_c, t, 5.0f) && in.hint_w_c.stamp != hint_w_stamp_) {
        est_.update_w(in.hint_w_c.value, in.hint_sigma);
        hint_w_stamp_ = in.hint_w_c.stamp;
    }

    // 2. Estimate the current.
    est_.predict(dt);
    const bool underwater = last_depth_ > 0.5f;
    if (depth_ok) est_.filter_depth(in.depth.value, dt);
    const SteadyState ss = steady_from_pitch(last_theta_, W_m, std::fabs(alpha_target_) > alpha_peak());
    const bool gliding = mode_ == Mode::GLIDE_DOWN || mode_ == Mode::GLIDE_UP;
    // Dead reckoning of the water track: the steady model in glides; the pull-up and push-over
    // reckon with their schedule's expected flight (the steady model has no solution there).
    const bool manoeuvre = mode_ == Mode::PULLUP || mode_ == Mode::PUSHOVER;
    if (att_ok && ss.ok && underwater && !manoeuvre) est_.dead_reckon(ss.V_r, ss.gamma_r, dt);
    if (gliding && depth_ok && att_ok && ss.ok && t - mode_since_ > settle_time && t >= next_w_update_ &&
        std::fabs(last_q_) < 0.01f) {
        est_.update_w(est_.depth_rate() + ss.V_r * std::sin(ss.gamma_r), w_meas_sigma);  // z' = -V_r sin + w_c
        next_w_update_ = t + w_update_period;
    }

    // 3. Degradation: missing inputs hold the commands, then abort.
    const bool holding = !depth_ok || !att_ok;
    if (mode_ != Mode::ABORT && mode_ != Mode::COMPLETE) {
        if (t - last_depth_ok_ > params::hold_time) set_mode(Mode::ABORT, Reason::STALE_DEPTH, t);
        else if (t - last_att_ok_ > params::hold_time) set_mode(Mode::ABORT, Reason::STALE_ATTITUDE, t);
        else if (t - last_act_ok_ > params::hold_time) set_mode(Mode::ABORT, Reason::STALE_ACTUATOR, t);
    }

    // 4. Mission modes.
    float mass_target = mass_.value();
    switch (mode_) {
        case Mode::INIT:
            est_.start_dive(fresh(in.gps_x, t, 5.0f) ? in.gps_x.value : 0.0f, t);
            set_mode(Mode::DIVE, Reason::START, t);
            [[fallthrough]];
        case Mode::DIVE:
            // Nose down first, then heavy (as a Slocum leaves the surface): going heavy nose-up
            // from rest sinks the vehicle flat into a high-alpha glide it cannot see without a
            // flow sensor. The pump waits until the pitch is within 0.1 rad of the dive target
            // (or dive_wait_max has passed).
            //
            // From rest the same pitch has two steady glides (low and high alpha, see
            // flight_model.hpp) and a vehicle sinking from rest lands on the high-alpha one (10 deg,
            // at stall; measured in the SIL). So a dive that starts light at the surface pitches
            // dive_start_extra_pitch steeper than the glide down to dive_start_depth, building speed
            // on the low-alpha branch, then eases into the glide.
            if (mode_since_ == t) steep_start_ = volume > params::dive_volume + volume_tolerance && last_depth_ < 0.5f;
            if (!holding) mass_target = glide_mass_command(in, W_m > 0.0f ? W_m : vp::W_m_nominal, false, out, flags,
                                                          steep_start_ ? -dive_start_extra_pitch : 0.0f);
            if (last_theta_ <= out.theta_target + 0.1f || t - mode_since_ > dive_wait_max) pump_target_ = params::dive_volume;
            else pump_target_ = volume;
            if (std::fabs(volume - params::dive_volume) < volume_tolerance && last_depth_ > (steep_start_ ? dive_start_depth : 0.5f))
                set_mode(Mode::GLIDE_DOWN, Reason::SPEED_SETTLED, t);
            break;
        case Mode::GLIDE_DOWN:
            pump_target_ = params::dive_volume;
            if (!holding) mass_target = glide_mass_command(in, W_m, false, out, flags);
            if (depth_ok && last_depth_ >= cfg_.target_depth) {
                ++dives_done_;
                player_.start(t, false, volume);
                set_mode(Mode::PULLUP, Reason::TARGET_DEPTH, t);
            }
            break;
        case Mode::PULLUP:
        case Mode::PUSHOVER: {
            PullupSetpoint sp{};
            if (!player_.step(t, dt, sp) || !player_.active()) {
                set_mode(mode_ == Mode::PULLUP ? Mode::GLIDE_UP : Mode::GLIDE_DOWN, Reason::SCHEDULE_DONE, t);
            }
            pump_target_ = sp.pump_volume;
            est_.dead_reckon(sp.V, sp.gamma, dt);
            // Track the scheduled pitch around the scheduled mass position.
            const float U_fb = params::k_theta * (sp.theta - last_theta_) - params::k_q * (last_q_ - sp.q);
            const float alpha_est = last_theta_ - sp.gamma;
            float U_guard = 0.0f;
            const float excess = std::fabs(alpha_est) - params::alpha_limit;
            if (excess > 0.0f) { U_guard = -(alpha_est > 0.0f ? 1.0f : -1.0f) * k_guard * excess; flags = set(flags, FLAG_STALL_GUARD); }
            out.alpha_est = alpha_est;
            out.theta_target = sp.theta;
            out.gamma_target = sp.gamma;
            out.V_target = sp.V;
            out.U_q = U_fb + U_guard;
            if (!holding) mass_target = sp.r1x + (mass_from_uq(U_fb + U_guard, last_theta_) - mass_from_uq(0.0f, last_theta_));
            break;
        }
        case Mode::GLIDE_UP:
            pump_target_ = params::climb_volume;
            if (!holding) mass_target = glide_mass_command(in, W_m < 0.0f ? W_m : -vp::W_m_nominal, true, out, flags);
            if (depth_ok && t - climb_check_t_ >= cfg_.climb_check_period) {
                if (last_depth_ > climb_check_depth_ - cfg_.climb_check_rise) {
                    set_mode(Mode::ABORT, Reason::NO_CLIMB, t);
                    break;
                }
                climb_check_t_ = t;
                climb_check_depth_ = last_depth_;
            }
            if (depth_ok && last_depth_ <= cfg_.surface_depth) {
                if (!cfg_.surface_between_dives && dives_done_ < cfg_.dives) {
                    player_.start(t, true, volume);
                    set_mode(Mode::PUSHOVER, Reason::NEAR_SURFACE, t);
                } else {
                    surface_since_ = t;
                    set_mode(Mode::SURFACE, Reason::NEAR_SURFACE, t);
                }
            }
            break;
        case Mode::SURFACE:
        case Mode::COMPLETE:
            pump_target_ = vp::pump_volume_max;
            mass_target = vp::mm_r1x_min;
            if (mode_ == Mode::SURFACE) {
                const bool fix = fresh(in.gps_x, t, 2.0f);
                if (fix) est_.surface_fix(in.gps_x.value, t, cfg_.gps_sigma);
                if (fix || t - surface_since_ > cfg_.surface_wait_max) {
                    const Reason r = fix ? Reason::AT_SURFACE_FIX : Reason::SURFACE_TIMEOUT;
                    if (dives_done_ < cfg_.dives) {
                        est_.start_dive(fix ? in.gps_x.value : 0.0f, t);
                        set_mode(Mode::DIVE, r, t);
                    } else {
                        set_mode(Mode::COMPLETE, Reason::MISSION_DONE, t);
                    }
                }
            }
            break;
        case Mode::ABORT:  // full buoyancy, nose up, until someone recovers the vehicle
            pump_target_ = vp::pump_volume_max;
            mass_target = vp::mm_r1x_min;
            break;
    }
    if (holding && mode_ != Mode::ABORT) flags = set(flags, FLAG_HOLDING);

    // 5. Bounded, rate-limited, finite commands.
    out.mass_cmd = mass_.step(mass_target, dt);
    const float pt = std::isfinite(pump_target_) ? clampf(pump_target_, vp::pump_volume_min, vp::pump_volume_max) : pump_cmd_;
    const float dv = vp::pump_rate_max * dt;
    pump_cmd_ = clampf(pump_cmd_ + clampf(pt - pump_cmd_, -dv, dv), vp::pump_volume_min, vp::pump_volume_max);
    out.pump_volume_cmd = pump_cmd_;
    out.mode = mode_;
    out.last_reason = last_reason_;
    out.transitions = static_cast<std::uint16_t>(log_.count());
    out.flags = flags;
    out.u_c_est = est_.u_c();
    out.w_c_est = est_.w_c();
    out.u_c_sigma = est_.sigma_u();
    out.w_c_sigma = est_.sigma_w();
    out.dive_index = static_cast<std::uint8_t>(dives_done_);
}

}  // namespace gg
