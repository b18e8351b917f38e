#include "guidance_loop.hpp"

#include <cmath>

#include "../generated/dbc_ranges.hpp"
#include "alpha_hold.hpp"
#include "flight_model.hpp"
#include "clamp.hpp"
#include "params.hpp"
#include "polar_table.hpp"
#include "stall_guard.hpp"

namespace gg {

namespace vp = gg::generated::vehicle;
namespace dbc = gg::generated::dbc;

namespace {
bool finite_in(float x, float lo, float hi) { return std::isfinite(x) && x >= lo && x <= hi; }
// Within a DBC signal's range: a reading saturated at the range's end is valid, and its decoded
// value may pass the end by float rounding, so half a resolution step of slack.
bool in_signal_range(float x, float lo, float hi, float lsb) { return finite_in(x, lo - 0.5f * lsb, hi + 0.5f * lsb); }
std::uint16_t set(std::uint16_t f, Flag b) { return static_cast<std::uint16_t>(f | b); }
float net_weight(float pump_volume) { return -vp::rho * pump_volume * vp::g / vp::m_eff; }  // W_m, m/s^2
// The steady glides (not the dive entry, the manoeuvres, the surface or an abort).
bool gliding(Mode m) { return m == Mode::GLIDE_DOWN || m == Mode::GLIDE_UP; }
// The modes of a vehicle under way, diving or climbing (not at the surface, not in an abort).
bool under_way(Mode m) {
    return m == Mode::DIVE || m == Mode::GLIDE_DOWN || m == Mode::PULLUP || m == Mode::PUSHOVER || m == Mode::GLIDE_UP;
}
// Valid, finite, and measured within `timeout` before t (never in its future).
bool fresh(const Sample& s, float t, float timeout) {
    return s.valid && std::isfinite(s.value) && std::isfinite(s.stamp) && t - s.stamp <= timeout &&
           s.stamp <= t + params::future_stamp_tolerance;
}

// The glide to fly: the polar-tangent optimum for the estimated current (or (L/D)max), capped
// where it can no longer be held (closer to stall; beyond the top of theta(alpha) unless alpha is
// held from the sink rate).
// alpha_cap: the pitch limit, or the held glide's limit where alpha is held from the sink rate.
// alpha_optimal: |alpha| of the optimum before the cap.
GlideTarget glide_target(float u_c, const FlightEstimator& est, Guidance guidance, const Polar& polar, float W_m,
                         bool climb, float alpha_cap, float& alpha_optimal, std::uint16_t& flags) {
    GlideTarget g = polar_target(u_c, est.w_c(), std::fabs(W_m), climb, est.finite() ? guidance : Guidance::LDMAX, polar);
    alpha_optimal = std::fabs(g.alpha);
    if (g.clamped) flags = set(flags, FLAG_TABLE_CLAMPED);
    const float C_L_cap = std::fmin(params::glide_C_L_max, polar.C_L_of(alpha_cap));
    if (std::fabs(g.C_L) > C_L_cap) {
        g = steady_glide(C_L_cap, std::fabs(W_m), climb, polar);
        flags = set(flags, FLAG_C_L_CAPPED);
    }
    if (g.fallback || !est.finite()) flags = set(flags, FLAG_LDMAX_FALLBACK);
    return g;
}
}  // namespace

// Cold code (once at init, or once a window) is built for size: flash is the M4F's tightest budget.
[[gnu::cold]] GuidanceLoop::GuidanceLoop(const Config& cfg)
    : cfg_(cfg), est_(cfg.priors), polar_(Polar::compiled()), mass_(0.0f), pump_cmd_(params::dive_volume), pump_target_(params::dive_volume) {
    nav_.configure(cfg.nav);
    carry_polar_prior();
}

// A polar shape carried from the last deployment (MISSION_POLAR: its fit, GUIDANCE_POLAR) is flown
// from the start, as that flight flew it once fitted: its K and lift scale with the prior drag. Later
// fits start from it and are pulled to it at its sigmas (follow_polar_fit). The stall cap of a held
// glide (held_alpha_sigma) reads it at no less than the spec's sigmas until this flight's own fit is
// accepted: a fit's posterior says what its own glides left unknown, not how far the vehicle is from
// it. Carried at its posterior (lift -0.8 % at 6.6 %, K -19 % at 3 %; truth -10 %, -15 %), combo_updraft
// seed 3's next flight held alpha 0.133 read, 0.178 true, past the stall (SIL, measured 2026-12-24).
// Its landmarks are searched here (about 23,000 M4F instructions, once, before the first step).
[[gnu::cold]] void GuidanceLoop::carry_polar_prior() {
    const Priors& p = cfg_.priors;
    if (!p.polar_known()) return;
    fit_K_ = vp::K * (1.0f + p.K);
    fit_lift_ = 1.0f + p.lift;
    const float sK = std::fmax(p.K_sigma, spec::prior_K_sigma), sL = std::fmax(p.lift_sigma, spec::prior_lift_sigma);
    fit_cov_ = Eigen::Vector3f(p.drag_sigma * p.drag_sigma, sK * sK, sL * sL).asDiagonal();
    fit_flown_ = true;
    polar_ = Polar::make(vp::C_D0 + est_.drag_offset(), fit_K_, fit_lift_);  // its landmarks now, at init
}

// --- the loop's outline ---------------------------------------------------------------------

void GuidanceLoop::step(const Inputs& in, Outputs& out) {
    Step s{in, in.t, false, false, false, false, false, false, false, 0.0f, 0.0f, 0.0f, false, 0, mass_.value()};
    validate(s);     // 1. finite, in range, fresh: invalid inputs are never used
    estimate(s);     // 2. the current, from the depth rate, hints and surface fixes
    degrade(s);      // 3. inputs missing too long: abort
    run_mode(s, out);  // 4. the mission mode's handler sets the targets
    command(s, out);   // 5. bounded, rate-limited, finite commands
}

void GuidanceLoop::validate(Step& s) {
    const Inputs& in = s.in;
    const float t = s.t;
    // Ranges of the sensor signals are the DBC's; the actuator feedback must lie within the travel.
    s.depth_ok = fresh(in.depth, t, params::depth_timeout) &&
                 in_signal_range(in.depth.value, dbc::nav_depth_depth_min, dbc::nav_depth_depth_max, dbc::nav_depth_depth_lsb);
    s.att_ok = fresh(in.pitch, t, params::attitude_timeout) && fresh(in.pitch_rate, t, params::attitude_timeout) &&
               in_signal_range(in.pitch.value, dbc::nav_attitude_pitch_min, dbc::nav_attitude_pitch_max,
                               dbc::nav_attitude_pitch_lsb) &&
               in_signal_range(in.pitch_rate.value, dbc::nav_attitude_pitch_rate_min, dbc::nav_attitude_pitch_rate_max,
                               dbc::nav_attitude_pitch_rate_lsb);
    s.act_ok = fresh(in.mass_position, t, params::actuator_timeout) && fresh(in.pump_volume, t, params::actuator_timeout) &&
               finite_in(in.mass_position.value, vp::mm_r1x_min - params::mass_feedback_slack,
                         vp::mm_r1x_max + params::mass_feedback_slack) &&
               finite_in(in.pump_volume.value, vp::pump_volume_min - params::pump_feedback_slack,
                         vp::pump_volume_max + params::pump_feedback_slack);
    if (!started_) {
        last_depth_ok_ = last_att_ok_ = last_act_ok_ = t;
        started_ = true;
        if (s.act_ok) {  // the first commands start where the actuators are (never a jump later)
            mass_.reset(clampf(in.mass_position.value, vp::mm_r1x_min, vp::mm_r1x_max));
            pump_cmd_ = clampf(in.pump_volume.value, vp::pump_volume_min, vp::pump_volume_max);
            s.mass_target = mass_.value();
        }
    }
    watch_actuators(s);
    // A fix means the antenna is out of the water: the zero of a pressure sensor that reads off
    // there is learned (a depth drifting 5 mm/s read 4 m at the surface and the climb aborted,
    // never seeing the surface; issue 11).
    s.fix = fresh(in.gps_x, t, params::surface_fix_max_age);
    s.heading_ok = fresh(in.heading, t, params::attitude_timeout) &&
                   in_signal_range(in.heading.value, dbc::nav_heading_heading_min, dbc::nav_heading_heading_max,
                                   dbc::nav_heading_heading_lsb);
    if (s.heading_ok) last_heading_ = in.heading.value;
    // A waypoint mission's fix has north too: each new one to the navigator (it closes a dive).
    if (nav_.active() && s.fix && in.gps_x.stamp != gps_stamp_ && fresh(in.gps_y, t, params::surface_fix_max_age)) {
        nav_.fix(in.gps_x.value, in.gps_y.value, t);
        gps_stamp_ = in.gps_x.stamp;
    }
    if (s.depth_ok && s.fix && depth_zero_.on_fix(in.depth.value, in.gps_x.stamp))
        est_.reset_depth(in.depth.value - depth_zero_.zero());
    s.depth = in.depth.value - depth_zero_.zero();
    if (s.depth_ok) s.depth_ok = plausible_depth(s.depth, s);
    if (s.depth_ok) last_depth_ok_ = t; else s.flags = set(s.flags, FLAG_DEPTH_STALE);
    if (s.att_ok) { last_theta_ = in.pitch.value; last_q_ = in.pitch_rate.value; last_att_ok_ = t; }
    else s.flags = set(s.flags, FLAG_ATTITUDE_STALE);
    if (s.act_ok) last_act_ok_ = t; else s.flags = set(s.flags, FLAG_ACTUATOR_STALE);
    s.holding = !s.depth_ok || !s.att_ok;
    // The pump's volume in the frame of its commands: the feedback less its learned offset (the
    // buoyancy the vehicle has is the one its servo made, which follows the command), plus the
    // ballast offset identified in flight, once flown: the volume the net weight comes from.
    s.volume = (s.act_ok ? in.pump_volume.value - pump_jam_.offset() : pump_cmd_) + ballast_flown_;
    s.W_m = net_weight(s.volume);
}

// A spike against the depth filter's prediction, or a depth frozen while the glide moves, is not
// used (a +50 m spike fired the pull-up at 55.8 m, issue 11); a sustained jump is taken up again
// after depth_reacquire_samples consistent samples.
bool GuidanceLoop::plausible_depth(float depth, Step& s) {
    const DepthMonitor::Verdict v =
        depth_mon_.check(depth, s.t, est_.predicted_depth(cfg_.dt), est_.depth_started(), depth_moving_);
    if (v == DepthMonitor::Verdict::REACQUIRED) est_.reset_depth(depth);
    if (v != DepthMonitor::Verdict::SPIKE && v != DepthMonitor::Verdict::FROZEN) return true;
    s.flags = set(s.flags, FLAG_DEPTH_REJECTED);
    depth_rejected_at_ = s.t;
    return false;
}

// An actuator that stays away from the command it was sent the step before, without moving, is
// jammed (a jammed mass flew the vehicle stalled and tail-first for 420 s, issue 11).
void GuidanceLoop::watch_actuators(Step& s) {
    if (!s.act_ok) return;
    s.mass_jam = mass_jam_.check(s.in.mass_position.value, mass_.value(), s.t, params::mass_jam_error, params::mass_jam_time,
                                 params::mass_offset_max);
    s.pump_jam = pump_jam_.check(s.in.pump_volume.value, pump_cmd_, s.t, params::pump_jam_error, params::pump_jam_time,
                                 params::pump_offset_max);
    if (s.mass_jam || s.pump_jam) s.flags = set(s.flags, FLAG_ACTUATOR_JAM);
}

void GuidanceLoop::estimate(Step& s) {
    const Inputs& in = s.in;
    const float t = s.t, dt = cfg_.dt;
    // External current hints: each new one once.
    if (fresh(in.hint_u_c, t, params::hint_max_age) && in.hint_u_c.stamp != hint_u_stamp_) {
        est_.update_u(in.hint_u_c.value, in.hint_sigma);
        hint_u_stamp_ = in.hint_u_c.stamp;
    }
    if (fresh(in.hint_w_c, t, params::hint_max_age) && in.hint_w_c.stamp != hint_w_stamp_) {
        est_.update_w(in.hint_w_c.value, in.hint_sigma);
        hint_w_stamp_ = in.hint_w_c.stamp;
    }
    est_.predict(dt);
    if (s.depth_ok) {  // the mission decides on the filtered depth (1 m of noise fired the pull-up at 98 m)
        est_.filter_depth(s.depth, dt);
        last_depth_ = est_.depth();
    }
    const bool underwater = last_depth_ > params::underwater_depth;
    low_pass_pitch(s.att_ok, dt);
    const SteadyState ss = pitch_glide(s, s.W_m, target_high_branch());
    const bool glide = gliding(mode_);
    // Dead reckoning of the water track: the steady model in glides; the pull-up and push-over
    // reckon with their schedule's expected flight (the steady model has no solution there).
    const bool manoeuvre = mode_ == Mode::PULLUP || mode_ == Mode::PUSHOVER;
    depth_moving_ = glide && std::fabs(s.W_m) > params::depth_moving_weight * vp::W_m_nominal;
    // Near the top of theta(alpha) (a tail current's glide) the pitch noise crosses the peak and no
    // steady glide has the measured pitch in about a third of the steps: the navigation then keeps
    // the last steady glide of this mode (skipping those steps reckoned 0.20 m/s for 0.30 m/s), and
    // so does the vertical plane's water track in the glides (its dive entry from rest, where no
    // glide is steady yet, still reckons nothing).
    if (ss.ok) {
        nav_ss_ = ss;
        nav_ss_mode_ = mode_;
    }
    const bool held = !ss.ok && nav_ss_.ok && nav_ss_mode_ == mode_;
    const SteadyState& nav_ss = held ? nav_ss_ : ss;
    const SteadyState& track_ss = glide ? nav_ss : ss;
    if (s.att_ok && track_ss.ok && underwater && !manoeuvre) est_.dead_reckon(track_ss.V_r, track_ss.gamma_r, dt);
    if (s.att_ok && nav_ss.ok && underwater && !manoeuvre) reckon_position(s, nav_ss.V_r, nav_ss.gamma_r);
    if (nav_.active() && underwater) nav_.submerged();
    nav_v_h_ = nav_ss.ok ? nav_ss.V_r * std::cos(nav_ss.gamma_r) : 0.0f;  // the crab's speed through the water (navigate)
    watch_depth_rate_steadiness(t);
    const bool residual_due = glide && s.depth_ok && s.att_ok && t - mode_since_ > params::settle_time &&
                              t >= next_w_update_ && std::fabs(last_q_) < params::level_pitch_rate;
    const bool pitch_residual = residual_due && current_known_to_the_hold();
    if (pitch_residual || (residual_due && ss.ok)) {
        if (pitch_residual) update_from_held_pitch(s); else update_from_depth_rate(s);
        if (pitch_residual) read_held_glide(s);  // the polar fit's held windows
        next_w_update_ = t + params::w_update_period;
    }
    if (glide && s.att_ok && s.act_ok && !s.holding && ss.ok && t - mode_since_ > params::settle_time &&
        std::fabs(last_q_) < params::level_pitch_rate)
        watch_pitch(s, ss);
    follow_identification_leg(s);
    follow_polar_fit(s);
    follow_identified_polar(s);
    follow_identified_ballast();
    follow_identified_trim();
}

// A held glide reads its alpha from the depth rate less the vertical current: the residual cannot
// learn that current there once it is known (it would read back the pitch's alpha, and near the top
// of theta(alpha) the pitch's model error is as big as a current: 15 % less induced drag sank 11 mm/s
// faster than the model of its pitch, learnt as a downdraft, which lowered the target out of the
// hold: 0.939 of the achievable optimum, 0.967 held; SIL, measured). Beyond the pitch limit it is
// known by construction (glide_mass_command); short of it, the current is learnt until its sigma is
// alpha_hold_w_sigma, then comes from the hints alone.
bool GuidanceLoop::current_known_to_the_hold() const {
    return hold_beyond_ || (holding_alpha_ && est_.sigma_w() <= params::alpha_hold_w_sigma);
}

// The pitch-moment balance the PitchMonitor checks, on the steady glide's moment arm (eq. 2.41,
// moving_mass.hpp). The trim is learnt only while the
// depth rate holds still too (the steadiness window of the drag): the tail rows' first minute past
// settle_time is still the entry's slow re-trim, and the nominal tail +0.15 m/s row learnt 0.95 mm
// from it (0.08 mm with the window; SIL, measured).
void GuidanceLoop::watch_pitch(const Step& s, const SteadyState& ss) {
    if (!pitch_mon_.learned() && !depth_rate_steady_) return;
    if (pitch_mon_.check(last_theta_, s.in.mass_position.value, moment_arm(ss.alpha, ss.V_r), cfg_.dt))
        pitch_off_ = true;
}

// The steady glide (3.1)-(3.3) of the measured pitch at net weight W_m on the flown polar: the
// estimate and the pitch law ask for the same one in a glide, and it is solved once a step (each
// solve is an iteration of atan2s, the largest part of a step on the M4F). The polar may change
// between the two asks (follow_identified_polar): it is told by its C_D0, K and lift scale.
SteadyState GuidanceLoop::pitch_glide(Step& s, float W_m, bool high_branch) const {
    if (s.pitch_ss_solved && W_m == s.pitch_ss_W_m && high_branch == s.pitch_ss_high && polar_.C_D0 == s.pitch_ss_C_D0 &&
        polar_.K == s.pitch_ss_K && polar_.lift_scale == s.pitch_ss_lift)
        return s.pitch_ss;
    s.pitch_ss = steady_from_pitch(last_theta_, W_m, high_branch, polar_);
    s.pitch_ss_W_m = W_m;
    s.pitch_ss_C_D0 = polar_.C_D0;
    s.pitch_ss_K = polar_.K;
    s.pitch_ss_lift = polar_.lift_scale;
    s.pitch_ss_high = high_branch;
    s.pitch_ss_solved = true;
    return s.pitch_ss;
}

// The pitch the depth-rate residual reads: low-passed over residual_pitch_tau, as the depth rate
// is (FlightEstimator::filter_depth). The steady glide (3.1)-(3.3) is a curved function of pitch
// near the top of theta(alpha), so the mean of the model sinks of noisy readings is not the sink of
// the mean pitch, and the difference is a drag that is not there (mission.toml, residual_pitch_tau).
void GuidanceLoop::low_pass_pitch(bool att_ok, float dt) {
    if (!att_ok) return;  // last_theta_ is a fresh, finite reading then
    theta_lp_ = theta_lp_started_ ? theta_lp_ + (last_theta_ - theta_lp_) * (dt / params::residual_pitch_tau) : last_theta_;
    theta_lp_started_ = true;
}

// A glide's target either learns drag or is held: one between the two gates does neither (mission.toml).
static_assert(params::drag_id_alpha_fraction >= params::alpha_hold_from_fraction,
              "drag_id_alpha_fraction below alpha_hold_from_fraction leaves glides that learn nothing");

// The depth-rate residual against the steady glide of the low-passed pitch (z' = -V_r sin + w_c),
// and its sensitivity to C_D0 by a finite difference on the same branch.
void GuidanceLoop::update_from_depth_rate(Step& s) {
    const bool high = target_high_branch();
    const SteadyState ss = steady_from_pitch(theta_lp_, s.W_m, high, polar_);
    if (!ss.ok) return;
    const float zdot_model = -ss.V_r * std::sin(ss.gamma_r);
    // Drag is learnt only where pitch pins alpha (well below the pitch limit) and the depth rate
    // holds still: near the top of theta(alpha) the plant's own fidelity (m_u != m_w, the moving
    // mass) moves the residual more than drag does (a tail +0.2 m/s row drove C_D0 to its bound and
    // stalled), and the dive entry's phugoid read as -50 % drag. Elsewhere the residual is the
    // current's alone, as before identification.
    // The ballast is learnt where drag is, for the same reasons (its residual, at the top of
    // theta(alpha), is the plant's fidelity as much as buoyancy), and only once the vehicle has
    // climbed: within a dive, drag, lightness and a vertical current all slow the sink, and a third
    // state there only drifts along what the dive cannot see (an induced-drag error +15 % read as
    // 19 cc light and +27 % C_D0 at the pull-up, and stalled). The climb tells them apart.
    // Where alpha is pinned is judged on the glide's target, not on the alpha of the measured pitch:
    // near the pitch limit a pitch noise of 0.002 rad moves that alpha across the gate, and the
    // residuals it let through were those of the steeper-reading pitches (a nominal tail +0.10 m/s
    // row, noise seeds 2 and 3, read +22 % C_D0 from them).
    // An unsteady glide updates nothing, the current included: its residual is the glide's own
    // transient (the dive entry's, a re-trim's), and a current that took it left the drag too little
    // of the steady residual to learn within the leg (C_D0 +25 %: 0.990 of the optimum, 0.998 not).
    if (mode_ == Mode::GLIDE_UP) climbed_ = true;
    if (!depth_rate_steady_) return;
    float h = 0.0f, h_b = 0.0f;
    if (std::fabs(alpha_target_) <= params::drag_id_alpha_fraction * polar_.alpha_pitch_limit) {
        const float dC = params::drag_sensitivity_step * vp::C_D0;
        Polar perturbed = polar_;
        perturbed.C_D0 += dC;
        const SteadyState sp = steady_from_pitch(theta_lp_, s.W_m, high, perturbed);
        if (sp.ok) h = (-sp.V_r * std::sin(sp.gamma_r) - zdot_model) / dC;
        if (climbed_) {
            const float db = params::ballast_sensitivity_step;  // more displacement: lighter
            const SteadyState sb = steady_from_pitch(theta_lp_, net_weight(s.volume + db), high, polar_);
            if (sb.ok) h_b = (-sb.V_r * std::sin(sb.gamma_r) - zdot_model) / db;
        }
    }
    if (est_.update_depth_rate(est_.depth_rate() - zdot_model, h, polar_.C_D0 - vp::C_D0, h_b, ballast_flown_,
                               params::w_meas_sigma)) {
        diverged_ = false;  // explained again
        if (h != 0.0f) {
            read_pinned_glide(s);
            read_identification_glide(s);
        }
    } else
        s.flags = set(s.flags, FLAG_ESTIMATE_REJECTED);
}

// A held glide whose vertical current is known learns its drag from its pitch: the pitch of the steady
// glide that sinks at the measured rate through the water (the rate the hold reads alpha from) is
// steeper the draggier the wing, and near the top of theta(alpha), where the depth rate at a fixed
// pitch cannot say C_D0 (update_from_depth_rate), it says it best (held_pitch).
// With 15 % less induced drag than the file's, the held glide read -16 % C_D0 (K's equivalent at the
// top), held the true alpha to 0.1 deg and flew 0.981 of the achievable optimum (0.967 reading the
// sink rate through the file's polar; SIL, measured). Steady glides only, on the polar the sink's
// alpha was read on (hold_alpha, the step before). Short of the pitch limit only: beyond it (the
// 0.1 m/s updraft's alpha 0.145, past the top) the pitch moves with alpha by half as much, and the
// slow climb up the fold read -16 % C_D0 on the file's own vehicle, flew it, and aborted on a pitch
// that left the mass balance (SIL, measured).
// A glide that slows flies flatter than the steady one of its alpha: along its path m V' = m W_m
// sin|gamma_r| - D, so tan|gamma_r| = C_D / C_L + V' / (W_m cos|gamma_r|), and the residual is
// corrected by V' cos|gamma_r| / W_m (V' over the last steadiness window), and not read beyond
// held_pitch_accel_max. Uncorrected, the nominal tail +0.15 m/s row read +3.7 % C_D0 from its
// settling glide at 150 s (+0.8 % corrected) and flew 0.9978 of its achievable optimum (0.9987).
// Not once a polar fit is flown: the fit has read the held glide's pitch with K and the lift free, and
// this update, their errors left, reads them as drag (combo_updraft's fitted +23 % went to +13 % in
// 90 s and its hold, reading the sink rate through that polar, stalled; SIL, measured).
void GuidanceLoop::update_from_held_pitch(Step& s) {
    if (fit_flown_ || !holding_alpha_ || hold_beyond_ || !depth_rate_steady_ || !held_accel_ok_ || alpha_sink_C_D0_ != polar_.C_D0 ||
        !(std::fabs(held_accel_) <= params::held_pitch_accel_max * alpha_sink_W_))
        return;
    const bool climb = mode_ == Mode::GLIDE_UP;
    const float theta = climb ? -theta_lp_ : theta_lp_;  // the dive convention of the steady family
    const HeldPitch m = held_pitch(alpha_sink_, alpha_sink_W_, polar_);
    const float r = theta - m.theta + held_accel_ * std::cos(m.theta - alpha_sink_) / alpha_sink_W_;
    // The sink rate's alpha is read to about held_pitch_alpha_sigma step to step: its pitch moves with
    // the slope of theta(alpha) there (0 at the top, 0.5 at alpha 0.2).
    const float sigma = std::sqrt(params::held_pitch_sigma * params::held_pitch_sigma +
                                  m.slope * m.slope * params::held_pitch_alpha_sigma * params::held_pitch_alpha_sigma);
    if (est_.update_held_pitch(r, m.drag_sensitivity, polar_.C_D0 - vp::C_D0, sigma))
        diverged_ = false;
    else
        s.flags = set(s.flags, FLAG_ESTIMATE_REJECTED);
}

// A glide is steady when its depth rate has not moved by drag_steady_tolerance over the last
// drag_steady_window, nor the low-passed pitch the residual reads by steady_pitch_tolerance (it lags
// a pitch still settling), and its pitch rate stayed below level_pitch_rate all through it: a phugoid
// (the dive entry's speed transient) is not a drag change. The pitch rate is watched over the whole
// window, not only at the update: at the turn of the dive entry's pitch overshoot it is zero for a
// moment, and a tail +0.15 m/s row (nominal vehicle, noise seed 3) learnt +84 % C_D0 there in one
// update, held alpha on that polar and flew 0.88 of the achievable optimum.
void GuidanceLoop::watch_depth_rate_steadiness(float t) {
    if (std::isfinite(last_q_)) q_max_ = std::fmax(q_max_, std::fabs(last_q_));
    if (t - zdot_ref_t_ < params::drag_steady_window) return;
    depth_rate_steady_ = std::fabs(est_.depth_rate() - zdot_ref_) <= params::drag_steady_tolerance &&
                         std::fabs(theta_lp_ - theta_lp_ref_) <= params::steady_pitch_tolerance &&
                         q_max_ < params::level_pitch_rate;
    // The held glide's along-path acceleration over the window, from the steady speed of the sink
    // rate's alpha at its two ends (update_from_held_pitch).
    const float V_held = holding_alpha_ ? held_speed(alpha_sink_, alpha_sink_W_, false) : 0.0f;
    held_accel_ok_ = holding_alpha_ && V_held_ref_ > 0.0f;  // the window has elapsed: t > zdot_ref_t_
    held_accel_ = held_accel_ok_ ? (V_held - V_held_ref_) / (t - zdot_ref_t_) : 0.0f;
    V_held_ref_ = V_held;
    zdot_ref_ = est_.depth_rate();
    theta_lp_ref_ = theta_lp_;
    zdot_ref_t_ = t;
    q_max_ = 0.0f;
}

// The polar fit's first reading: a steady dive where pitch pins alpha, its drag being learnt
// (update_from_depth_rate; the pitch floor's, in a glide whose optimum is held). A window whose pitch
// moves (the floor rises as the drag sigma falls) starts again; the last complete one is kept. So
// does one across which the vertical current learnt moves by more than the fit's sink sigma: its sink
// through the water is read against that current, and the fit takes it as good to polar_fit_sink_sigma.
// With current_walk_w 5e-4 one update split a residual into w_c -3.9 mm/s and C_D0 -10 %, the window
// read the next 100 s as w_c decayed to -1.9, and the fit took K -8.9 % on the file's own vehicle: it
// held alpha 0.14 at a true 0.21, a stall (table33_up015; now 338.4 m, K the file's; SIL, measured).
[[gnu::cold]] void GuidanceLoop::read_pinned_glide(const Step& s) {
    if (mode_ != Mode::GLIDE_DOWN || fit_.state() != PolarFit::State::IDLE || id_leg_ != IdLeg::WAITING) return;
    GlideReading& w = pinned_window_;
    const float sink = est_.depth_rate() - est_.w_c();
    // Pitch pins alpha here: the sink rate moves with pitch steeply, and the floor is let go within a
    // minute (combo_updraft: 6 steady updates), so the window is the drag's steadiness, not the hold's.
    if (!w.holds(theta_lp_, sink, params::polar_fit_pinned_window_pitch, params::drag_steady_tolerance) ||
        std::fabs(est_.w_c() - pinned_w_c_) > params::polar_fit_sink_sigma)
        w.clear();
    if (w.n == 0) pinned_w_c_ = est_.w_c();
    w.add(theta_lp_, sink, std::fabs(s.W_m), s.t);
    if (w.n >= params::polar_fit_pinned_samples) readings_[0] = w;
}

// The held ones: a dive held beyond the pitch limit (its vertical current known), for
// polar_fit_held_window of its steady updates (update_from_held_pitch's conditions; the others are
// skipped, not the window). Beyond the limit only, where nothing else learns (combo_updraft's held
// dive flew the floor's drag: 0.9465 of its achievable optimum); short of it the held pitch learns
// the one drag number (update_from_held_pitch), which keeps the model right where it is held. Once a
// fit is flown, its glide is read wherever it is held, for the next fit. The glide need not have
// reached its target: the hold climbs to it over hundreds of seconds (combo_updraft: 0.012 rad short
// at 130 s, 0.003 at 500 s), each step a steady glide of its own C_L, which the fit solves for. A
// glide that moves off the window's mean (GlideReading::holds) starts it again: the mean of a
// transient is no steady glide (a window across the re-trim to a fitted optimum read 3 mrad flatter
// than the steady glide of its mean sink rate; SIL, truth).
[[gnu::cold]] void GuidanceLoop::read_held_glide(const Step& s) {
    if (fit_.state() == PolarFit::State::RUNNING) return;
    GlideReading& w = held_window_;
    const float sink = est_.depth_rate() - est_.w_c();
    const bool read = mode_ == Mode::GLIDE_DOWN && holding_alpha_ && (hold_beyond_ || fit_flown_);
    if (!read || !w.holds(theta_lp_, sink, params::polar_fit_window_pitch, params::polar_fit_window_sink)) w.clear();
    const bool steady = read && depth_rate_steady_ && held_accel_ok_ &&
                        std::fabs(held_accel_) <= params::held_pitch_accel_max * alpha_sink_W_;
    if (!steady) return;
    w.add(theta_lp_, sink, alpha_sink_W_, s.t);
    if (w.last - w.since < params::polar_fit_held_window) return;
    readings_[readings_[1].n == 0 ? 1 : 2] = w;
    held_ready_ = true;
    w.clear();
}

// The identification leg (Config::identify_polar). A glide where pitch pins alpha learns one drag
// number, C_D0 + K C_L^2's error at its C_L: at one C_L, C_D0 and K are one unknown (15 % more
// induced drag read +12 % C_D0; SIL, measured) and the lift slope is the priors'. A second steady
// glide polar_id_C_L_step lower in C_L is the polar fit's second reading: steeper, away from the
// stall, and quick to settle (a shallower one, next to the fold, took 100 s). The leg starts in a
// dive once the glide's own pinned reading spans polar_id_pinned_span, while that glide is neither
// held nor floored and pitch pins its alpha, and only if it can end polar_id_depth_margin above the
// target depth; a dive that ends first tries again in the next. Its sink rate is read against the
// vertical current of its start: the current learnt during the leg takes up the model's error at
// the leg's C_L (K's), and read against it, 15 % more induced drag fitted K +0.5 % and C_D0 +8.7 %;
// against its start's, K +13 % and C_D0 -2.9 % (SIL, measured).
[[gnu::cold]] void GuidanceLoop::follow_identification_leg(const Step& s) {
    if (id_leg_ == IdLeg::FLYING && mode_ != Mode::GLIDE_DOWN) id_leg_ = IdLeg::WAITING;
    if (id_leg_ != IdLeg::WAITING || !cfg_.identify_polar || cfg_.guidance != Guidance::OPTIMAL ||
        mode_ != Mode::GLIDE_DOWN || fit_.state() != PolarFit::State::IDLE || fit_flown_ || !s.depth_ok)
        return;
    const float pinned_alpha = params::drag_id_alpha_fraction * polar_.alpha_pitch_limit;
    const GlideReading& r = readings_[0];
    if (r.n == 0 || r.last - r.since < params::polar_id_pinned_span || holding_alpha_ || floor_ == Floor::FLOORED ||
        !(std::fabs(alpha_target_) <= pinned_alpha))
        return;
    const float C_L = polar_.C_L_of(std::fabs(alpha_target_));
    const float C_L_leg = C_L - params::polar_id_C_L_step;
    if (!(C_L_leg > 0.0f)) return;
    // At the leg's sink rate (the glide's over the C_L ratio: a bound, the sink rises more slowly).
    const float rate = est_.depth_rate() * C_L / C_L_leg;
    const float needed = rate * (params::polar_id_settle + params::polar_fit_held_window) + params::polar_id_depth_margin;
    if (!(last_depth_ + needed <= cfg_.target_depth)) return;
    id_leg_ = IdLeg::FLYING;
    id_since_ = s.t;
    id_C_L_ = C_L_leg;
    id_w_c_ = est_.w_c();
    id_window_.clear();
}

// The leg's glide, read as a held window is (steady, the window started again when it moves), once
// polar_id_settle into the leg: polar_fit_held_window of it is the fit's second reading.
[[gnu::cold]] void GuidanceLoop::read_identification_glide(const Step& s) {
    if (id_leg_ != IdLeg::FLYING || s.t - id_since_ < params::polar_id_settle) return;
    GlideReading& w = id_window_;
    const float sink = est_.depth_rate() - id_w_c_;
    if (!w.holds(theta_lp_, sink, params::polar_fit_window_pitch, params::polar_fit_window_sink)) w.clear();
    w.add(theta_lp_, sink, std::fabs(s.W_m), s.t);
    if (w.last - w.since < params::polar_fit_held_window) return;
    readings_[1] = w;
    held_ready_ = true;
    id_leg_ = IdLeg::DONE;
}

// Once a held window completes after a window where pitch pins alpha, the fit runs, an iteration a
// step, on the two (the first fit) or three (the latest held window too, once a fit is flown);
// accepted, its drag replaces the estimator's and its K and lift are flown from then on
// (follow_identified_polar). A rejected fit is flagged; the next held window tries again,
// polar_fit_attempts fits in a mission.
void GuidanceLoop::follow_polar_fit(Step& s) {
    // Never in a step that rebuilds the flown polar: a fit step (7,160 M4F instructions at most, make
    // bench) and a rebuild's share together would pass the worst step's budget.
    if (cfg_.guidance != Guidance::OPTIMAL || builder_.busy()) return;
    if (fit_builder_.busy()) {
        if (fit_builder_.advance(params::polar_build_budget)) judge_fitted_polar(s, fit_builder_.result());
        return;
    }
    if (fit_.state() != PolarFit::State::RUNNING) {
        if (fit_attempts_ >= params::polar_fit_attempts || !held_ready_ || readings_[0].n == 0) return;
        // The identification leg's pair spans its step (polar_id_C_L_separation); held glides, polar_fit_C_L_separation.
        const float span = id_leg_ == IdLeg::DONE && readings_[2].n == 0 ? params::polar_id_C_L_separation
                                                                         : params::polar_fit_C_L_separation;
        const Priors& p = cfg_.priors;  // the mission's: the file's shape, or a carried fit's (MISSION_POLAR)
        const FitPriors priors{p.drag, p.drag_sigma, p.K_sigma, p.lift_sigma, p.K, p.lift, span};
        fit_.start(readings_, readings_[2].n > 0 ? 3 : 2, polar_, priors);
        held_ready_ = false;
        ++fit_attempts_;
        return;
    }
    fit_.advance();
    if (fit_.state() == PolarFit::State::ACCEPTED)
        fit_builder_.start(fit_.C_D0(), fit_.K(), fit_.lift_scale());  // its landmarks, then judged
    else if (fit_.state() == PolarFit::State::REJECTED)
        s.flags = set(s.flags, FLAG_ESTIMATE_REJECTED);
}

// A fitted polar is flown only if this glide's optimum on it sits polar_fit_top_margin of pitch short
// of (or beyond) its top of theta(alpha): within its pitch sigma of the top, pitch says nothing of C_L
// and a fit's own error moves the top across the glide. combo_tail's optimum is 1.2 mrad short of its
// top (the truth's); its fit (+39 % C_D0, the file's K) put the measured pitch past the fitted top, the
// pitch's steady glide had no solution, and the pitch law ran it to alpha 0.19 (SIL, measured), where
// the one-number drag of the file's K flies it 0.995. combo_updraft's sits 6 mrad short.
[[gnu::cold]] void GuidanceLoop::judge_fitted_polar(Step& s, const Polar& fitted) {
    const GlideTarget g = polar_target(est_.u_c(), est_.w_c(), std::fabs(s.W_m), false, Guidance::OPTIMAL, fitted);
    const float margin = steady_pitch(fitted.alpha_peak, fitted) - steady_pitch(std::fabs(g.alpha), fitted);
    if (!(margin >= params::polar_fit_top_margin)) {
        s.flags = set(s.flags, FLAG_ESTIMATE_REJECTED);
        return;
    }
    est_.set_drag(fitted.C_D0 - vp::C_D0, fit_.sigma_C_D0());
    fit_K_ = fitted.K;
    fit_lift_ = fitted.lift_scale;
    fit_cov_ = fit_.covariance();
    fit_flown_ = true;
}

// The glide flies the identified polar once it is significant, rebuilt when it has moved by
// polar_refresh_fraction from the one flown; the (L/D)max baseline flies the file's (what a pilot flies without
// identification), and so does a diverged estimator: it re-acquires (its uncertainty back to the
// start's), and the identified polar is flown again once it is significant again.
void GuidanceLoop::follow_identified_polar(Step& s) {
    if (!est_.finite()) {
        est_.reset();
        diverged_ = true;
    } else if (est_.rejected_in_a_row() >= params::estimator_diverged_after) {
        est_.reacquire();
        diverged_ = true;
    }
    if (diverged_) s.flags = set(s.flags, FLAG_ESTIMATOR_DIVERGED);
    // Flown once significant (beyond the plant-fidelity residual of the file's own vehicle, +0.2..4 %
    // measured), let go below half that: no chatter at the threshold.
    const float offset = std::fabs(est_.drag_offset());
    const float engage = std::fmax(params::drag_fly_fraction * vp::C_D0, params::drag_fly_sigmas * est_.sigma_drag());
    flying_identified_ = fit_flown_ || offset > (flying_identified_ ? 0.5f * engage : engage);
    const bool use = cfg_.guidance == Guidance::OPTIMAL && !diverged_ && flying_identified_;
    const float goal = vp::C_D0 + est_.drag_offset();
    const float goal_K = fit_flown_ ? fit_K_ : vp::K, goal_lift = fit_flown_ ? fit_lift_ : 1.0f;
    if (!use) {
        polar_ = Polar::compiled();
        builder_.cancel();
    } else if (builder_.busy()) {
        if (builder_.advance(params::polar_build_budget)) polar_ = builder_.result();
    } else if (std::fabs(goal - polar_.C_D0) > params::polar_refresh_fraction * vp::C_D0 || goal_K != polar_.K ||
               goal_lift != polar_.lift_scale) {
        builder_.start(goal, goal_K, goal_lift);  // flown a few steps later, once its landmarks are found
    }
    if (!polar_.is_compiled()) s.flags = set(s.flags, FLAG_DRAG_IDENTIFIED);
}

// The identified ballast offset is flown the same way: once significant, the net weight of every
// model comes from the pump's volume plus it, and the pump trims it out in flight (its targets are
// the buoyancy the tables and the pull-up schedule were built for). The (L/D)max baseline and a
// diverged estimator fly the file's ballast.
void GuidanceLoop::follow_identified_ballast() {
    const float engage = std::fmax(params::ballast_fly_volume, params::ballast_fly_sigmas * est_.sigma_ballast());
    flying_ballast_ = std::fabs(est_.ballast()) > (flying_ballast_ ? 0.5f * engage : engage);
    const bool use = cfg_.guidance == Guidance::OPTIMAL && !diverged_ && flying_ballast_;
    ballast_flown_ = use ? est_.ballast() : 0.0f;
}

// The learned pitch trim (PitchMonitor: the mass position the steady glide's moment balance needs,
// eq. 2.41 and 5.3, less the one measured; a centre of gravity off, a mis-zeroed mass servo) is
// flown the same way: once learned, significant and physical, every model's mass position (the
// singular arc's, the pull-up schedule's) is commanded that much aft of where the model puts it.
// Unflown, the pitch loop's integral holds it in a glide (0.019 rad/s^2 for 10 mm), but not in the
// pull-up, whose schedule is a feed-forward, nor at a climb's start, where the integral starts from
// zero: 10 mm forward lagged the climb's pitch 0.12 rad for a minute (alpha 0.142; SIL, measured).
// When it starts to be flown, the integral gives back what it held, so the pitch sees no step.
void GuidanceLoop::follow_identified_trim() {
    const float learned = pitch_mon_.trim();
    const float a = std::fabs(learned);
    const bool use = cfg_.guidance == Guidance::OPTIMAL && !pitch_off_ && a > params::trim_fly_min &&
                     a <= params::trim_fly_max;
    const float next = use ? learned : 0.0f;
    if (next != trim_flown_) {
        const float mass_moved = next - trim_flown_;  // m the flown trim changes by
        pitch_.shift_integral(uq_from_mass(mass_moved, last_theta_) - uq_from_mass(0.0f, last_theta_));
    }
    trim_flown_ = next;
    pitch_.set_mass_trim(mass_trim());
}

float GuidanceLoop::mass_trim() const { return under_way(mode_) ? trim_flown_ : 0.0f; }

// In the flight modes the pump's targets are buoyancies (the volume with the flown ballast); at
// the surface and in an abort they are the pump's own volumes.
float GuidanceLoop::pump_trim() const { return under_way(mode_) ? ballast_flown_ : 0.0f; }

void GuidanceLoop::degrade(Step& s) {
    if (mode_ == Mode::ABORT || mode_ == Mode::COMPLETE) return;
    const bool rejected = depth_rejected_at_ >= last_depth_ok_;  // missing because implausible, not silent
    if (s.t - last_depth_ok_ > params::hold_time)
        set_mode(Mode::ABORT, rejected ? Reason::DEPTH_IMPLAUSIBLE : Reason::STALE_DEPTH, s);
    else if (s.t - last_att_ok_ > params::hold_time) set_mode(Mode::ABORT, Reason::STALE_ATTITUDE, s);
    else if (s.t - last_act_ok_ > params::hold_time) set_mode(Mode::ABORT, Reason::STALE_ACTUATOR, s);
    else if (s.mass_jam) set_mode(Mode::ABORT, Reason::MASS_JAM, s);
    else if (s.pump_jam) set_mode(Mode::ABORT, Reason::PUMP_JAM, s);
    else if (pitch_off_) set_mode(Mode::ABORT, Reason::PITCH_IMPLAUSIBLE, s);
}

void GuidanceLoop::run_mode(Step& s, Outputs& out) {
    switch (mode_) {
        case Mode::INIT:
            // Never dive blind: the first plausible depth decides. Until it comes the actuators
            // hold (degrade() aborts after hold_time without one). Deeper than restart_depth, and
            // without a GPS fix, the firmware was restarted under water: nothing of the mission survived the restart (no
            // state is kept across it), so it surfaces, as a Slocum does after a reset in water.
            if (!s.depth_ok) {
                pump_target_ = pump_cmd_;
                break;
            }
            // A fresh GPS fix says surface whatever the depth reads (a sensor 2 m off at the surface).
            if (last_depth_ > params::restart_depth && !s.fix) {
                set_mode(Mode::ABORT, Reason::RESTART_UNDER_WATER, s);
                float_up(s);
                break;
            }
            set_mode(Mode::DIVE, Reason::START, s);
            on_dive(s, out);  // the first step already flies
            break;
        case Mode::DIVE: on_dive(s, out); break;
        case Mode::GLIDE_DOWN: on_glide_down(s, out); break;
        case Mode::PULLUP:
        case Mode::PUSHOVER: on_manoeuvre(s, out); break;
        case Mode::GLIDE_UP: on_glide_up(s, out); break;
        case Mode::SURFACE: on_surface(s); break;
        case Mode::ABORT:     // until someone recovers the vehicle
            if (last_reason_ == Reason::MASS_JAM) rise_without_pitch(s);
            else float_up(s);
            release_if_jammed_heavy(s);
            watch_abort_rise(s);
            break;
        case Mode::COMPLETE: float_up(s); break;
    }
    navigate(s);
}

void GuidanceLoop::command(const Step& s, Outputs& out) {
    const float dt = cfg_.dt;
    std::uint16_t flags = s.flags;
    if (s.holding && mode_ != Mode::ABORT) flags = set(flags, FLAG_HOLDING);
    out.mass_cmd = mass_.step(s.mass_target, dt);
    const float target = pump_target_ - pump_trim();
    const float pt = std::isfinite(target) ? clampf(target, vp::pump_volume_min, vp::pump_volume_max) : pump_cmd_;
    const float dv = vp::pump_rate_max * dt;
    pump_cmd_ = clampf(pump_cmd_ + clampf(pt - pump_cmd_, -dv, dv), vp::pump_volume_min, vp::pump_volume_max);
    out.pump_volume_cmd = pump_cmd_;
    out.drop_weight = drop_weight_;
    out.mode = mode_;
    out.last_reason = last_reason_;
    out.transitions = static_cast<std::uint16_t>(log_.count());
    out.flags = flags;
    out.u_c_est = est_.u_c();
    out.w_c_est = est_.w_c();
    out.u_c_sigma = est_.sigma_u();
    out.w_c_sigma = est_.sigma_w();
    out.C_D0_est = vp::C_D0 + est_.drag_offset();
    out.C_D0_sigma = est_.sigma_drag();
    out.K_est = polar_.K;              // the polar flown: the file's, or a polar fit's (polar_fit.hpp)
    out.lift_scale_est = polar_.lift_scale;
    out.K_sigma = fit_flown_ ? std::sqrt(fit_cov_(1, 1)) : cfg_.priors.K_sigma;
    out.lift_sigma = fit_flown_ ? std::sqrt(fit_cov_(2, 2)) : cfg_.priors.lift_sigma;
    out.alpha_sigma = held_sigma_;
    out.ballast_est = est_.ballast();
    out.ballast_sigma = est_.sigma_ballast();
    out.mass_trim_est = pitch_mon_.trim();
    out.mass_trim_flown = mass_trim();
    out.dive_index = static_cast<std::uint8_t>(dives_done_);
    out.navigating = nav_.active();
    out.rudder_cmd = rudder_cmd_;
    out.heading_target = nav_cmd_.heading;
    out.cross_track = nav_cmd_.cross_track;
    out.waypoint = nav_.waypoint();
    out.waypoints_reached = nav_.reached();
    out.dac_east = nav_.dac_east();
    out.dac_north = nav_.dac_north();
    out.dac_count = nav_.dac_count();
    out.east_est = nav_.east();
    out.north_est = nav_.north();
    out.wp_distance = nav_cmd_.distance;
}

// --- mode changes ---------------------------------------------------------------------------

void GuidanceLoop::set_mode(Mode m, Reason r, Step& s) {
    if (m == mode_) return;
    log_.add(s.t, mode_, m, r);
    leave(mode_);
    mode_ = m;
    mode_since_ = s.t;
    last_reason_ = r;
    enter(m, s);
}

void GuidanceLoop::enter(Mode m, Step& s) {
    // Every mode: the pitch loop starts afresh, its reference where the vehicle is, and a climb's
    // progress is checked from where it began.
    pitch_.reset();
    hold_.reset();
    holding_alpha_ = hold_beyond_ = false;
    floor_ = Floor::UNDECIDED;
    theta_ref_.reset(last_theta_);
    climb_check_t_ = s.t;
    climb_check_depth_ = last_depth_;
    switch (m) {
        case Mode::DIVE:
            // Leaving the surface light (from rest, floating: buoyant): a steeper pitch first (see
            // on_dive). Buoyant, not "above the dive volume": a pump feedback 30 cc high, not yet
            // learned, made the seed's gliding start a start from rest (93.0 % of the optimum).
            steep_start_ = s.W_m < 0.0f && last_depth_ < params::underwater_depth;
            est_.start_dive(fresh(s.in.gps_x, s.t, params::start_fix_max_age) ? s.in.gps_x.value : 0.0f, s.t);
            break;
        case Mode::PULLUP:
            ++dives_done_;
            ++pullups_since_surface_;
            player_.start(s.t, false, s.volume);
            break;
        case Mode::PUSHOVER: player_.start(s.t, true, s.volume); break;
        case Mode::SURFACE:
            surface_since_ = s.t;
            pullups_since_surface_ = 0;
            ++surfacings_;
            break;
        default: break;
    }
}

void GuidanceLoop::leave(Mode m) {
    if (m == Mode::PULLUP || m == Mode::PUSHOVER) player_.stop();
}

// --- the mode handlers ----------------------------------------------------------------------

// Nose down first, then heavy (as a Slocum leaves the surface): going heavy nose-up from rest sinks
// the vehicle flat into a high-alpha glide it cannot see without a flow sensor. The pump waits
// until the pitch is within pump_start_pitch_margin of the dive target (or dive_wait_max has
// passed).
//
// From rest the same pitch has two steady glides (low and high alpha, see flight_model.hpp) and a
// vehicle sinking from rest lands on the high-alpha one (10 deg, at stall; measured in the SIL).
// So a dive that starts light at the surface pitches dive_start_extra_pitch steeper than the glide
// down to dive_start_depth, building speed on the low-alpha branch, then eases into the glide.
void GuidanceLoop::on_dive(Step& s, Outputs& out) {
    if (!s.holding)
        s.mass_target = glide_mass_command(s, s.W_m > 0.0f ? s.W_m : vp::W_m_nominal, false, out,
                                           steep_start_ ? -params::dive_start_extra_pitch : 0.0f);
    const bool nose_down = last_theta_ <= out.theta_target + params::pump_start_pitch_margin;
    const float leave_depth = steep_start_ ? params::dive_start_depth : params::underwater_depth;
    // From rest the vehicle sinks before it moves forward, at a flow angle beyond stall: on a
    // fraction of the dive weight that transient stays slow until the flow has turned.
    float volume = steep_start_ && last_depth_ < leave_depth ? params::dive_start_weight_fraction * params::dive_volume
                                                               : params::dive_volume;
    // Past it, the rest of the weight comes in at dive_start_pump_rate: still slow, the vehicle sinks
    // faster than it speeds up on a step of weight, and the flow angle overshoots (mission.toml).
    // Volumes heavier are lower: the target falls toward the dive volume, never past it.
    if (steep_start_ && last_depth_ >= leave_depth)
        volume = std::fmax(volume, pump_target_ - params::dive_start_pump_rate * cfg_.dt);
    // Waiting holds the command where it is, not the feedback: a pump reading 30 cc high, held at
    // its reading each step, ran to full buoyancy in 8 s (the servo follows the command).
    pump_target_ = nose_down || s.t - mode_since_ > params::dive_wait_max ? volume : pump_cmd_ + pump_trim();
    if (std::fabs(s.volume - params::dive_volume) < params::volume_tolerance && last_depth_ > leave_depth)
        set_mode(Mode::GLIDE_DOWN, Reason::SPEED_SETTLED, s);
}

void GuidanceLoop::on_glide_down(Step& s, Outputs& out) {
    pump_target_ = params::dive_volume;
    if (!s.holding) s.mass_target = glide_mass_command(s, s.W_m, false, out);
    if (s.depth_ok && last_depth_ >= cfg_.target_depth) set_mode(Mode::PULLUP, Reason::TARGET_DEPTH, s);
    // The last waypoint reached (by dead reckoning): up to the surface now, for the fix that
    // confirms it; the rest of a dive cycle on the last course carried the vehicle hundreds of metres on.
    else if (nav_.active() && nav_.done() && s.depth_ok && last_depth_ >= cfg_.depth_min)
        set_mode(Mode::PULLUP, Reason::WAYPOINT_REACHED, s);
}

// Plays the schedule, tracking its pitch around its mass position; when it is done the glide
// that follows it takes over (a pull-up ends climbing, a push-over diving).
void GuidanceLoop::on_manoeuvre(Step& s, Outputs& out) {
    PullupSetpoint sp{};
    if (!player_.step(s.t, cfg_.dt, sp) || !player_.active())
        set_mode(mode_ == Mode::PULLUP ? Mode::GLIDE_UP : Mode::GLIDE_DOWN, Reason::SCHEDULE_DONE, s);
    pump_target_ = sp.pump_volume;
    est_.dead_reckon(sp.V, sp.gamma, cfg_.dt);
    reckon_position(s, sp.V, sp.gamma);
    const PullupCommand c = track(sp, last_theta_, last_q_, s.flags);
    out.alpha_est = c.alpha_est;
    out.theta_target = sp.theta;
    out.gamma_target = sp.gamma;
    out.V_target = sp.V;
    out.U_q = c.U_q;
    if (!s.holding) s.mass_target = c.mass - mass_trim();
}

void GuidanceLoop::on_glide_up(Step& s, Outputs& out) {
    pump_target_ = params::climb_volume;
    if (!s.holding) s.mass_target = glide_mass_command(s, s.W_m < 0.0f ? s.W_m : -vp::W_m_nominal, true, out);
    if (s.depth_ok && s.t - climb_check_t_ >= cfg_.climb_check_period) {
        if (last_depth_ > climb_check_depth_ - cfg_.climb_check_rise) {
            set_mode(Mode::ABORT, Reason::NO_CLIMB, s);
            return;
        }
        climb_check_t_ = s.t;
        climb_check_depth_ = last_depth_;
    }
    // A waypoint mission yos in its depth band (push-over at depth_min) until yos_per_surfacing
    // pull-ups, then surfaces for a fix; the vertical plane yos at the surface when asked to.
    const bool yo = nav_.active() ? pullups_since_surface_ < cfg_.yos_per_surfacing && !nav_.done()
                                  : !cfg_.surface_between_dives && dives_done_ < cfg_.dives;
    const float top = nav_.active() && yo ? cfg_.depth_min : cfg_.surface_depth;
    if (!s.depth_ok || last_depth_ > top) return;
    set_mode(yo ? Mode::PUSHOVER : Mode::SURFACE, Reason::NEAR_SURFACE, s);
}

void GuidanceLoop::on_surface(Step& s) {
    float_up(s);
    if (s.fix && !nav_.active()) est_.surface_fix(s.in.gps_x.value, s.t, cfg_.gps_sigma);
    if (!s.fix && s.t - surface_since_ <= cfg_.surface_wait_max) return;
    if (nav_.active()) {  // on to the next waypoint, or done (at most `dives` surfacings)
        if (!nav_.done() && surfacings_ < cfg_.dives)
            set_mode(Mode::DIVE, s.fix ? Reason::AT_SURFACE_FIX : Reason::SURFACE_TIMEOUT, s);
        else
            set_mode(Mode::COMPLETE, Reason::MISSION_DONE, s);
        return;
    }
    if (dives_done_ < cfg_.dives) set_mode(Mode::DIVE, s.fix ? Reason::AT_SURFACE_FIX : Reason::SURFACE_TIMEOUT, s);
    else set_mode(Mode::COMPLETE, Reason::MISSION_DONE, s);
}

void GuidanceLoop::float_up(Step& s) {
    pump_target_ = vp::pump_volume_max;
    s.mass_target = vp::mm_r1x_min;
}

// A jammed moving mass leaves no pitch control, and the seed's vehicle has its bladder at the centre
// of buoyancy (section 5.3): pumping does not pitch it. On full buoyancy a mass stuck nose-down
// (32 mm forward in the down glide) rose tail-first at 0.43 m/s, |alpha| 158 deg (measured). It
// rises slowly instead, the flow too slow to load the wing: a PI servo of the pump holds the depth
// rate at -jam_rise_rate, its integral from jam_rise_start above neutral with the error bounded,
// so that it never outruns the vehicle's speed response (30 s and more near rest). The drop
// weight goes only when the pump is full and it still does not rise (watch_abort_rise).
void GuidanceLoop::rise_without_pitch(Step& s) {
    s.mass_target = mass_.value();  // it does not follow; a jam that frees keeps the mass still
    if (!rise_started_) {
        rise_volume_ = clampf(params::jam_rise_start, vp::pump_volume_min, vp::pump_volume_max);
        rise_started_ = true;
    }
    float error = 0.0f;
    if (s.depth_ok) {
        error = est_.depth_rate() + params::jam_rise_rate;  // > 0: rising slower than jam_rise_rate
        const float bounded = clampf(error, -params::jam_rise_rate, params::jam_rise_rate);
        rise_volume_ = clampf(rise_volume_ + params::jam_rise_gain * bounded * cfg_.dt, vp::pump_volume_min, vp::pump_volume_max);
    }
    pump_target_ = rise_volume_ + params::jam_rise_kp * error;
}

// A pump jammed heavy cannot make the vehicle light: waiting for the rise check only sinks it,
// nose up and tail first, for a whole climb_check_period (measured: |alpha| to 180 deg at speed
// until the weight went 60 s later). The drop weight goes at once.
void GuidanceLoop::release_if_jammed_heavy(const Step& s) {
    if (last_reason_ == Reason::PUMP_JAM && s.in.pump_volume.valid && s.in.pump_volume.value - pump_jam_.offset() < 0.0f)
        drop_weight_ = true;
}

// An abort floats up on full buoyancy; one that has not risen climb_check_rise in a
// climb_check_period below the surface cannot rise on buoyancy (a pump jammed heavy sank to 177 m,
// issue 11; a downdraft beyond the climb rate): the drop weight goes. The check restarts in every
// mode (enter()), so the abort gets its own full period first.
void GuidanceLoop::watch_abort_rise(const Step& s) {
    if (drop_weight_ || !s.depth_ok || last_depth_ <= cfg_.surface_depth) return;
    if (last_reason_ == Reason::MASS_JAM && rise_volume_ < vp::pump_volume_max) {  // buoyancy left to use
        climb_check_t_ = s.t;
        climb_check_depth_ = last_depth_;
        return;
    }
    if (s.t - climb_check_t_ < cfg_.climb_check_period) return;
    drop_weight_ = last_depth_ > climb_check_depth_ - cfg_.climb_check_rise;
    climb_check_t_ = s.t;
    climb_check_depth_ = last_depth_;
}

// --- navigation (waypoint missions) ---------------------------------------------------------

// The horizontal speed through the water of the flight the pitch says (or the manoeuvre's
// schedule), along the compass heading.
void GuidanceLoop::reckon_position(const Step& s, float V_r, float gamma_r) {
    if (nav_.active() && s.heading_ok) nav_.dead_reckon(V_r * std::cos(gamma_r), last_heading_, cfg_.dt);
}

// The heading to fly (navigator: the course back onto the leg plus the crab) held by the rudder,
// a proportional loop on the first-order turn (nav_heading_gain), bounded and slewed within the
// vehicle file's rudder; the rudder is centred at the surface, without a compass, or slower than
// nav_min_speed through the water (no flow over it).
void GuidanceLoop::navigate(const Step& s) {
    float target = 0.0f;
    if (nav_.active()) {
        const float v_h = nav_v_h_;  // this step's steady glide, from estimate()
        nav_cmd_ = nav_.guide(v_h, s.t);
        if (under_way(mode_) && s.heading_ok && last_depth_ > params::underwater_depth && v_h > params::nav_min_speed) {
            const float error = std::remainder(nav_cmd_.heading - last_heading_, params::two_pi);
            target = clampf(params::nav_heading_gain * error, -vp::rudder_angle_max, vp::rudder_angle_max);
        }
    }
    const float step = vp::rudder_rate_max * cfg_.dt;
    rudder_cmd_ = clampf(rudder_cmd_ + clampf(target - rudder_cmd_, -step, step), -vp::rudder_angle_max, vp::rudder_angle_max);
}

// --- the glide's pitch control --------------------------------------------------------------

// The pitch offset of a held glide (0 when not held): alpha read from the sink rate through the
// water, the depth rate less the vertical current (estimate() learns that current only where it
// is not held beyond the pitch limit).
float GuidanceLoop::hold_alpha(bool hold_ok, const GlideTarget& g, float W_m, bool climb) {
    holding_alpha_ = hold_ok && std::fabs(g.alpha) > params::alpha_hold_from_fraction * polar_.alpha_pitch_limit;
    hold_beyond_ = holding_alpha_ && std::fabs(g.alpha) > polar_.alpha_pitch_limit;
    if (!holding_alpha_) {
        hold_.reset();
        held_sigma_ = 0.0f;
        return 0.0f;
    }
    const float sink = climb ? est_.w_c() - est_.depth_rate() : est_.depth_rate() - est_.w_c();
    alpha_sink_ = alpha_from_sink(sink, std::fabs(W_m), polar_);
    alpha_sink_W_ = std::fabs(W_m);
    alpha_sink_C_D0_ = polar_.C_D0;
    const float offset = hold_.step(alpha_sink_, std::fabs(g.alpha), climb, cfg_.dt);
    held_sigma_ = fit_flown_ ? held_alpha_sigma(hold_.filtered(), alpha_sink_W_, polar_, fit_cov_) : 0.0f;
    return offset;
}

// The highest |alpha| a held glide targets: alpha_hold_max, and once a fit is flown, its posterior
// sigmas of the held reading's true alpha (held_sigma_, the last step's) short of the stall, C_L_max
// on the flown polar. A fit explains its readings to within their sigmas whatever the direction its
// priors decide (two or three glides near the top of theta(alpha)): combo_updraft's second fit on
// noise seed 3 read lift -0.4 % (truth -10 %) and held a sink rate it took for alpha 0.139, truly
// 0.185, C_L 0.533 of C_L_max 0.55; its posterior sigma there is 0.028 rad (SIL, the fit's readings
// refitted offline). Not below where a glide is held (alpha_hold_from_fraction of the pitch limit):
// short of it pitch pins alpha, and a glide let go of its hold would lose the reading this cap reads.
float GuidanceLoop::held_alpha_cap() const {
    if (!(fit_flown_ && held_sigma_ > 0.0f)) return params::alpha_hold_max;
    const float cap = polar_.alpha_of(vp::C_L_max) - params::alpha_hold_posterior_sigmas * held_sigma_;
    return std::fmin(params::alpha_hold_max, std::fmax(cap, params::alpha_hold_from_fraction * polar_.alpha_pitch_limit));
}

// The speed through the water of a held glide, the estimate's: the steady glide (3.1)-(3.2) of the
// held alpha, not of the measured pitch. Near the top of theta(alpha), where alpha is held, 3 mrad
// of pitch noise moves the pitch's steady speed by 2 cm/s (and past the peak it has none), while
// the sink rate's alpha is known to 0.5 mrad once the glide has settled: the climb of the tail
// +0.2 m/s row read V_r to 0.84 cm/s RMS from the pitch, 0.05 cm/s from the held alpha (SIL,
// measured). The pitch law does not read it (it is evaluated on the target glide).
float GuidanceLoop::held_speed(float alpha_held, float W_m, bool climb) const {
    return steady_glide(polar_.C_L_of(std::fabs(alpha_held)), std::fabs(W_m), climb, polar_).V_r;
}

// A glide whose optimum would be held and sits short of the peak (next to the top of theta(alpha):
// tail currents, weak updrafts) flies, while its drag is not known, no flatter than the top of a
// polar pitch_floor_drag_sigmas draggier: the top is steeper the draggier the wing, and a pitch
// flatter than the vehicle's own top has no low-alpha glide at all. C_D0 +25 %, K +9 %, C_m_alpha
// -18 % has its top at -0.365 rad, the file's at -0.312; the +0.15 m/s tail current's target (-0.314)
// stalled it 30 s into the glide (alpha 0.265), and its pitch, mass and depth rate over those 30 s
// were the nominal vehicle's to a few mrad, mm and mm/s (SIL, measured): nothing in them says which
// vehicle it is before it stalls. At the floor pitch pins alpha (low branch), so its depth rate
// learns the drag (update_from_depth_rate); once its sigma is below pitch_floor_release_fraction, or
// below pitch_floor_confirm_fraction with the drag learnt the mission's prior (the file's unless told)
// within that sigma (a nominal row lets go 60-80 s into the dive, not 120 s: Table 3.5's 0.05 m/s
// updraft flew 0.983 of its achievable optimum, 0.979 held to 7 %), the floor is let go for the rest
// of the glide. Decided at the glide's
// first step on the optimum before any cap: beyond the peak (the 0.1 m/s updraft's alpha 0.145) the
// floor cost 3.6 % of range and no case of the mismatch sweep stalls unfloored. The top moves by
// d theta / d C_D0 = -C_L / (C_L^2 + C_D^2) at alpha_peak (the envelope of (3.3), (3.6)); the floor is
// the alpha of the flown polar's low-branch glide at that pitch (theta(alpha) does not depend on the
// weight), found again only when the sigma or the polar has moved. Its sigma is what this flight
// has measured (floor_drag_sigma). Returns the |alpha| cap (glide_alpha_limit: none).
float GuidanceLoop::drag_floor_alpha(float alpha_optimal) {
    const float sigma = floor_drag_sigma();
    const bool confirmed = sigma <= params::pitch_floor_confirm_fraction * vp::C_D0 &&
                           std::fabs(est_.drag_offset() - cfg_.priors.drag * vp::C_D0) <= sigma;
    const bool unknown = sigma > params::pitch_floor_release_fraction * vp::C_D0 && !confirmed;
    if (floor_ == Floor::UNDECIDED) {
        const bool near_top = alpha_optimal > params::alpha_hold_from_fraction * polar_.alpha_pitch_limit &&
                              alpha_optimal <= polar_.alpha_peak;
        floor_ = cfg_.guidance == Guidance::OPTIMAL && unknown && near_top ? Floor::FLOORED : Floor::NONE;
    } else if (floor_ == Floor::FLOORED && !unknown) {
        floor_ = Floor::NONE;
    }
    if (floor_ != Floor::FLOORED) return params::glide_alpha_limit;
    if (polar_.C_D0 != floor_C_D0_ || !(std::fabs(sigma - floor_sigma_) <= params::pitch_floor_resolve * floor_sigma_)) {
        const float C_L = polar_.C_L_of(polar_.alpha_peak);
        const float C_D = polar_.C_D(C_L);
        const float top = steady_pitch(polar_.alpha_peak, polar_);  // the dive's (negative)
        const float theta_floor = top - params::pitch_floor_drag_sigmas * sigma * C_L / (C_L * C_L + C_D * C_D);
        const SteadyState ss = steady_from_pitch(theta_floor, vp::W_m_nominal, false, polar_);
        floor_alpha_ = ss.ok ? std::fabs(ss.alpha) : polar_.alpha_of(ldmax_C_L(polar_));
        floor_sigma_ = sigma;
        floor_C_D0_ = polar_.C_D0;
    }
    return floor_alpha_;
}

// The drag sigma the pitch floor goes by: the one the file's vehicle (the spec's default prior) would
// have with what this flight has measured, 1 / sigma^2 - 1 / sigma_prior^2 of information, added, or
// the estimator's own where that is larger (a prior less sure than the default). A mission's drag
// prior (the last deployment's, a calibration) says C_D0, not where this vehicle's top of
// theta(alpha) is, and the dive entry's pitch overshoot is what the floor's margin is for:
// C_D0 +25 %, K +9 %, C_m_alpha -18 % in the +0.15 m/s tail, with its learnt +39 % uploaded at a 5 %
// sigma, stalled in its dive entry unfloored (alpha 0.178) and floored at that sigma (0.194: the
// pitch overshot its target by 64 mrad; SIL, measured). With the default prior this is the sigma.
float GuidanceLoop::floor_drag_sigma() const {
    const float s = est_.sigma_drag(), s_prior = cfg_.priors.drag_sigma * vp::C_D0;
    const float s_file = spec::prior_drag_sigma * vp::C_D0;
    if (s_prior >= s_file) return s;  // the estimator's own is then the larger
    const float measured = std::fmax(1.0f / (s * s) - 1.0f / (s_prior * s_prior), 0.0f);
    return std::fmax(s, 1.0f / std::sqrt(1.0f / (s_file * s_file) + measured));
}

// The alpha the stall guard reads: the larger of the pitch's and, in a held glide whose depth rate
// holds still (watch_depth_rate_steadiness), the sink rate's. The sink rate is read through the
// steady family (3.1)-(3.3), and in a transient it is no steady glide's: in the tail rows' dive entry
// the pitch swings by 0.15 rad, and the held reading (0.22 rad for a true 0.10) fired the guard for
// 40 s, whose nose-down push fed the swing (tail +0.2 m/s: 0.9945 of the achievable optimum, alpha
// RMS 0.58 deg; read in steady glides only, 0.9969 and 0.32 deg; SIL, measured). The pitch's reading
// guards all through.
float GuidanceLoop::guarded_alpha(float alpha_pitch, float alpha_held) const {
    const bool read_held = holding_alpha_ && depth_rate_steady_ && std::fabs(alpha_held) > std::fabs(alpha_pitch);
    return read_held ? alpha_held : alpha_pitch;
}

// The optimal glides hold alpha from the sink rate once the depth-rate filter has settled in the
// glide, with a sane depth and estimator; the (L/D)max baseline flies its pitch (what a pilot flies).
// Not gated on the drag being known, though a draggier vehicle than the model sinks faster and
// reads as less alpha (about 0.45 rad per unit fraction of C_D0 near alpha 0.1): gated at 3 %
// sigma, the tail +0.15 and +0.2 rows and C_L_alpha +10 % stalled unheld (alpha 0.19; SIL, measured).
bool GuidanceLoop::alpha_hold_allowed(const Step& s) const {
    return gliding(mode_) && cfg_.guidance == Guidance::OPTIMAL && est_.finite() && !diverged_ && s.depth_ok &&
           s.t - mode_since_ > params::alpha_hold_start;
}

// Flow-relative state of the vehicle for the pitch law: the steady glide at net weight W_m (the
// glide's, not always the measured one: see on_dive) that has the measured pitch, on the target's
// branch of theta(alpha); or the flow sensor where it is fitted and sane.
PitchState GuidanceLoop::measured_pitch_state(Step& s, const GlideTarget& g, float W_m) {
    const SteadyState ss = pitch_glide(s, W_m, std::fabs(g.alpha) > polar_.alpha_peak);
    PitchState ps{ss.ok ? ss.V_r : g.V_r, ss.ok ? ss.gamma_r : g.gamma_r, last_theta_, last_q_};
    const Inputs& in = s.in;
    if (fresh(in.flow_speed, s.t, params::attitude_timeout) && fresh(in.flow_aoa, s.t, params::attitude_timeout) &&
        finite_in(in.flow_speed.value, params::flow_speed_min, params::flow_speed_max) &&
        finite_in(in.flow_aoa.value, -params::flow_aoa_max, params::flow_aoa_max)) {
        ps.V_r = in.flow_speed.value;
        ps.gamma_r = last_theta_ - in.flow_aoa.value;
        s.flags = set(s.flags, FLAG_FLOW_USED);
    }
    return ps;
}

float GuidanceLoop::glide_mass_command(Step& s, float W_m, bool climb, Outputs& out, float pitch_offset) {
    // A waypoint mission's along-track current is the DAC's along the course with the cost of its
    // cross component (navigation.cpp, issue 12); the vertical plane's is the estimator's.
    const float u_c = nav_.active() ? nav_cmd_.tangent_current : est_.u_c();
    // Beyond the pitch limit only with the vertical current known: the held alpha is read from it.
    const bool hold_ok = alpha_hold_allowed(s);
    const float alpha_cap =
        hold_ok && est_.sigma_w() <= params::alpha_hold_w_sigma ? held_alpha_cap() : polar_.alpha_pitch_limit;
    float alpha_optimal = 0.0f;
    GlideTarget g = glide_target(u_c, est_, cfg_.guidance, polar_, W_m, climb, alpha_cap, alpha_optimal, s.flags);
    const float floor_alpha = drag_floor_alpha(alpha_optimal);
    if (std::fabs(g.alpha) > floor_alpha) {
        g = steady_glide(polar_.C_L_of(floor_alpha), std::fabs(W_m), climb, polar_);
        s.flags = set(s.flags, FLAG_C_L_CAPPED);
    }
    if (id_leg_ == IdLeg::FLYING && !climb) g = steady_glide(id_C_L_, std::fabs(W_m), climb, polar_);  // the leg's
    const float hold_offset = hold_alpha(hold_ok && floor_ != Floor::FLOORED, g, W_m, climb);
    g.theta = theta_ref_.follow(g.theta + pitch_offset + hold_offset, climb, steep_start_, cfg_.dt);
    out.C_L_target = g.C_L;
    out.alpha_target = g.alpha;
    out.theta_target = g.theta;
    out.gamma_target = g.gamma_r;
    out.V_target = g.V_r;
    alpha_target_ = g.alpha;
    const PitchState ps = measured_pitch_state(s, g, W_m);
    // The law is evaluated on the target glide: the hold's offset moves where the pitch is asked to
    // be, not the glide the singular arc holds (an offset reference is off the arc, and its law
    // pushed the nose 0.04 rad above the target for 70 s, into a stall; SIL, measured).
    const PitchState reference{g.V_r, g.gamma_r, g.theta - hold_offset, 0.0f};
    const float U_pitch = pitch_.step(ps, reference, g.theta, g.alpha, W_m, est_.u_c(), est_.w_c(), cfg_.dt, s.flags);
    // A held glide's alpha is the sink rate's; the stall guard reads it too (guarded_alpha).
    const float alpha_pitch = last_theta_ - ps.gamma_r;
    const float alpha_held = climb ? -hold_.filtered() : hold_.filtered();  // a transient's reading is not a stall
    const float alpha_est = holding_alpha_ ? alpha_held : alpha_pitch;
    out.alpha_est = alpha_est;
    out.alpha_held = holding_alpha_;
    out.V_r_est = holding_alpha_ && !(s.flags & FLAG_FLOW_USED) ? held_speed(alpha_held, W_m, climb) : ps.V_r;
    // The stall is at a C_L (C_L_max): in the flown polar's alpha (its lift scale), glide_alpha_limit's C_L.
    const float stall_alpha = polar_.alpha_of(vp::C_L_max);  // glide_alpha_limit on the file's polar
    out.U_q = U_pitch + stall_guard(guarded_alpha(alpha_pitch, alpha_held), stall_alpha, s.flags);
    return mass_from_uq(out.U_q, last_theta_) - mass_trim();
}

}  // namespace gg
