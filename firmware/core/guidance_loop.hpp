// The firmware's one entry point: Inputs -> step() -> Outputs, at a fixed step. No I/O, no
// clocks (time comes in Inputs::t), no heap.
//
// One step: validate the inputs, estimate the current, degrade on missing inputs, run the
// handler of the current mode, then bound and rate-limit the commands. Each mode has one
// handler; what happens once when a mode is entered or left is in enter() and leave().
#pragma once

#include "alpha_hold.hpp"
#include "flight_estimator.hpp"
#include "fault_monitor.hpp"
#include "flight_model.hpp"
#include "mission.hpp"
#include "moving_mass.hpp"
#include "navigation.hpp"
#include "pitch_reference.hpp"
#include "polar_fit.hpp"
#include "polar_table.hpp"
#include "pullup.hpp"
#include "singular_arc.hpp"
#include "types.hpp"

namespace gg {

class GuidanceLoop {
public:
    explicit GuidanceLoop(const Config& cfg = Config{});
    void step(const Inputs& in, Outputs& out);
    Mode mode() const { return mode_; }
    const TransitionLog& log() const { return log_; }
    const FlightEstimator& estimator() const { return est_; }
    const Polar& polar() const { return polar_; }

private:
    // What one step knows, shared by its stages and the mode handlers.
    struct Step {
        const Inputs& in;
        float t;
        bool depth_ok, att_ok, act_ok;
        bool mass_jam, pump_jam;  // an actuator stays away from its command, not moving
        bool holding;         // depth or attitude missing: the commands are held
        bool fix;             // a GPS fix within surface_fix_max_age: the antenna is out of the water
        float depth;          // m, the depth reading less the zero learned at the surface
        float volume;         // m^3, measured pump volume (or the last command)
        float W_m;            // m/s^2, net weight at that volume (> 0 heavy)
        bool heading_ok;      // a valid, fresh compass heading
        std::uint16_t flags;
        float mass_target;    // m, the handler's moving-mass target
        // The steady glide of the measured pitch, once solved this step (pitch_glide), and what it was solved for.
        SteadyState pitch_ss{};
        float pitch_ss_W_m = 0.0f, pitch_ss_C_D0 = 0.0f, pitch_ss_K = 0.0f, pitch_ss_lift = 0.0f;
        bool pitch_ss_high = false, pitch_ss_solved = false;
    };

    void validate(Step& s);
    bool plausible_depth(float depth, Step& s);
    void watch_actuators(Step& s);
    void estimate(Step& s);
    void low_pass_pitch(bool att_ok, float dt);
    SteadyState pitch_glide(Step& s, float W_m, bool high_branch) const;
    // The flight-model branch of the last glide target: beyond the peak of theta(alpha).
    bool target_high_branch() const { return std::fabs(alpha_target_) > polar_.alpha_peak; }
    void update_from_depth_rate(Step& s);
    void update_from_held_pitch(Step& s);
    void read_pinned_glide(const Step& s);
    void read_held_glide(const Step& s);
    void follow_identification_leg(const Step& s);
    void read_identification_glide(const Step& s);
    void follow_polar_fit(Step& s);
    void judge_fitted_polar(Step& s, const Polar& fitted);
    void carry_polar_prior();
    void follow_identified_polar(Step& s);
    void follow_identified_ballast();
    void follow_identified_trim();
    float mass_trim() const;  // m the mass commands are moved by (flight modes)
    float pump_trim() const;  // m^3 the pump adds to a buoyancy target (flight modes)
    void watch_depth_rate_steadiness(float t);
    void watch_pitch(const Step& s, const SteadyState& ss);
    bool current_known_to_the_hold() const;  // a held glide does not learn w_c from its residual
    void degrade(Step& s);
    void run_mode(Step& s, Outputs& out);
    void command(const Step& s, Outputs& out);

    void set_mode(Mode m, Reason r, Step& s);
    void enter(Mode m, Step& s);
    void leave(Mode m);

    void on_dive(Step& s, Outputs& out);
    void on_glide_down(Step& s, Outputs& out);
    void on_manoeuvre(Step& s, Outputs& out);  // PULLUP and PUSHOVER: schedule playback
    void on_glide_up(Step& s, Outputs& out);
    void on_surface(Step& s);
    void float_up(Step& s);                    // SURFACE, ABORT, COMPLETE: full buoyancy, nose up
    void navigate(const Step& s);              // waypoint missions: heading to fly, rudder
    void reckon_position(const Step& s, float V_r, float gamma_r);
    void rise_without_pitch(Step& s);          // ABORT for a jammed mass: a slow rise on the pump
    void watch_abort_rise(const Step& s);      // ABORT that does not rise: release the drop weight
    void release_if_jammed_heavy(const Step& s);  // ABORT for a pump jammed heavy: release the drop weight

    float glide_mass_command(Step& s, float W_m, bool climb, Outputs& out, float pitch_offset = 0.0f);
    PitchState measured_pitch_state(Step& s, const GlideTarget& g, float W_m);
    bool alpha_hold_allowed(const Step& s) const;
    float hold_alpha(bool hold_ok, const GlideTarget& g, float W_m, bool climb);
    float held_alpha_cap() const;
    float held_speed(float alpha_held, float W_m, bool climb) const;
    float guarded_alpha(float alpha_pitch, float alpha_held) const;
    float drag_floor_alpha(float alpha_optimal);
    float floor_drag_sigma() const;

    Config cfg_;
    Mode mode_ = Mode::INIT;
    float mode_since_ = 0.0f;
    Reason last_reason_ = Reason::NONE;
    TransitionLog log_;
    FlightEstimator est_;
    Polar polar_;              // the drag polar flown: the file's, or the one identified in flight
    PolarBuilder builder_;     // the next identified polar, built over a few steps
    // The polar's shape fitted to steady dives (polar_fit.hpp): the windows in progress, the readings
    // (the last complete window where pitch pins alpha, the first held one, the latest held one), the
    // fit, and whether its K and lift are flown.
    GlideReading pinned_window_, held_window_;
    float pinned_w_c_ = 0.0f;  // m/s, the vertical current at the pinned window's start
    GlideReading readings_[PolarFit::max_readings];
    bool held_ready_ = false;  // a held (or identification leg's) window completed since the last fit started
    // The identification leg (Config::identify_polar): a steeper steady glide in a dive where pitch
    // pins alpha, read as the fit's second reading (follow_identification_leg).
    enum class IdLeg : std::uint8_t { WAITING, FLYING, DONE };
    IdLeg id_leg_ = IdLeg::WAITING;
    float id_since_ = 0.0f;
    float id_C_L_ = 0.0f;  // the leg's C_L
    float id_w_c_ = 0.0f;  // m/s, the vertical current its sink rate is read against (its start's)
    GlideReading id_window_;
    PolarFit fit_;
    PolarBuilder fit_builder_;  // an accepted fit's landmarks, before it is judged (judge_fitted_polar)
    int fit_attempts_ = 0;
    bool fit_flown_ = false;
    float fit_K_ = 0.0f, fit_lift_ = 1.0f;  // the K and lift scale of the last accepted fit
    Eigen::Matrix3f fit_cov_ = Eigen::Matrix3f::Zero();  // and its posterior covariance (PolarFit::covariance)
    float held_sigma_ = 0.0f;  // rad: the flown fit's posterior sigma of the held glide's true alpha
    bool diverged_ = false;
    bool flying_identified_ = false;  // the identified drag is significant enough to fly
    bool flying_ballast_ = false;     // and the identified ballast offset
    float ballast_flown_ = 0.0f;      // m^3, the ballast offset the models and the pump use (0: the file's)
    float trim_flown_ = 0.0f;         // m, the pitch trim the mass commands are moved by (0: the file's balance)
    bool climbed_ = false;            // a climb has been flown: the ballast can be told from drag
    float zdot_ref_ = 0.0f, zdot_ref_t_ = -1e9f;  // depth rate one steadiness window ago
    float theta_lp_ref_ = 0.0f;                    // low-passed pitch one steadiness window ago
    float q_max_ = 0.0f;                           // largest |pitch rate| in this steadiness window
    bool depth_rate_steady_ = false;
    PitchController pitch_;
    PitchReference theta_ref_;  // slew-limited glide pitch reference
    AlphaHold hold_;            // alpha from the sink rate, near the top of theta(alpha)
    // The pitch floor of a glide whose optimum sits next to the top of theta(alpha) while its drag is
    // not known (drag_floor_alpha): decided at the glide's first step, let go once.
    enum class Floor : std::uint8_t { UNDECIDED, FLOORED, NONE };
    Floor floor_ = Floor::UNDECIDED;
    float floor_alpha_ = 0.0f;                    // rad, |alpha| of the flown polar's glide at the floor
    float floor_sigma_ = -1.0f, floor_C_D0_ = 0.0f;  // the drag sigma and the polar it was found for
    bool holding_alpha_ = false, hold_beyond_ = false;  // held; beyond the pitch limit (w_c is not learnt)
    float alpha_sink_ = 0.0f;   // rad, |alpha| of the held glide's sink rate
    float alpha_sink_W_ = 0.0f, alpha_sink_C_D0_ = 0.0f;  // |W_m| and the polar's C_D0 it was read at
    float V_held_ref_ = 0.0f;   // m/s, the held glide's steady speed one steadiness window ago (0: not held)
    float held_accel_ = 0.0f;   // m/s^2, its change over the last window (update_from_held_pitch)
    bool held_accel_ok_ = false;
    PullupPlayer player_;
    MassCommand mass_;
    float pump_cmd_;
    float pump_target_;
    float last_depth_ok_ = 0.0f, last_att_ok_ = 0.0f, last_act_ok_ = 0.0f;
    float last_depth_ = 0.0f, last_theta_ = 0.0f, last_q_ = 0.0f;
    float theta_lp_ = 0.0f;  // rad, the pitch low-passed over residual_pitch_tau (update_from_depth_rate)
    bool theta_lp_started_ = false;
    float hint_u_stamp_ = -1e9f, hint_w_stamp_ = -1e9f;
    float next_w_update_ = 0.0f;
    float alpha_target_ = 0.0f;  // of the last glide target: selects the flight-model branch
    float surface_since_ = 0.0f;
    float climb_check_t_ = 0.0f, climb_check_depth_ = 0.0f;  // last checkpoint of the climb's progress
    int dives_done_ = 0;
    bool drop_weight_ = false;  // released (it cannot be taken back)
    bool started_ = false;
    bool steep_start_ = false;  // this dive left the surface light: steeper pitch at first
    DepthMonitor depth_mon_;
    SurfaceDepthZero depth_zero_;
    JamMonitor mass_jam_, pump_jam_;
    PitchMonitor pitch_mon_;
    Navigator nav_;
    NavCommand nav_cmd_{};
    float last_heading_ = 0.0f, rudder_cmd_ = 0.0f;
    float nav_v_h_ = 0.0f;             // m/s, horizontal speed through the water of this step's steady glide
    SteadyState nav_ss_{};             // the last steady glide with the measured pitch, and its mode
    Mode nav_ss_mode_ = Mode::INIT;
    float gps_stamp_ = -1e9f;          // the last fix given to the navigator
    int pullups_since_surface_ = 0, surfacings_ = 0;
    bool pitch_off_ = false;           // the pitch reading has left the mass balance
    float rise_volume_ = 0.0f;         // m^3, the jammed-mass rise's pump servo (command frame)
    bool rise_started_ = false;
    float depth_rejected_at_ = -1e9f;  // s, last implausible depth sample
    bool depth_moving_ = false;        // the steady glide says the depth changes
};

}  // namespace gg
