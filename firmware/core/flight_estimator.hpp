// What the glider learns in flight: the water current (u_c, w_c), the offset of its parasite
// drag from the vehicle file, dC_D0, and its ballast offset b (m^3 the hull displaces beyond the
// file's: a ballasting error, or water lighter or denser than the file's rho), jointly, in a
// 4-state Kalman filter (Eigen fixed size), with their uncertainties. Measurements:
//  - the depth-rate residual in steady glides: z' = -V_r sin(gamma_r) + w_c (ERRATA sign) with
//    V_r, gamma_r the steady glide (3.1)-(3.3) of the measured pitch on the identified polar at
//    the net weight of the pump's volume plus b (the buoyancy term of 2.41's force balance);
//    linearised in C_D0 and b, H = [0, 1, d z'/d C_D0, d z'/d b]. A current adds to the dive's
//    and the climb's depth rate with the same sign, a drag error with opposite signs: the pair
//    separates them. A ballast error also adds with the same sign (lighter: a slower dive, a
//    faster climb), so it is told from w_c by a vertical-current reference (CURRENT_HINT, or a
//    flow sensor) and by staying constant while the current wanders, and from drag by the climb
//    (the guidance loop learns it only once the vehicle has climbed, GuidanceLoop::
//    update_from_depth_rate); within one leg only the priors (and hints) split the residual.
//  - in a held glide (alpha read from the sink rate, alpha_hold.hpp), where the depth rate at a fixed
//    pitch cannot say C_D0 (near the top of theta(alpha) the pitch does not pin alpha), the pitch
//    residual against the steady glide of the measured sink rate: there the pitch says the drag
//    (the top of theta(alpha) is steeper the draggier the wing), H = [0, 0, d theta / d C_D0, 0];
//  - u_c at each surfacing: (GPS fix - fix at the dive start - dead reckoning) / time under water;
//  - an external CURRENT_HINT, with its own sigma.
// Why not alpha from the moving mass (the pitch-moment balance, 2.41 and 5.3): in a steady glide
// it gives alpha V^2 = W cos(gamma) / (R_m C_L_alpha), i.e. only the lift = weight balance, and
// its hydrodynamic part is 0.28 mm of a 31 mm mass position (the rest is the r1z pendulum):
// between alpha 0.08 and 0.11 it moves 2 micrometres. Measured, not used.
#pragma once

#include <Eigen/Core>

#include "types.hpp"

namespace gg {

class FlightEstimator {
public:
    // Starts from the mission's priors: the drag offset and the ballast, with their sigmas.
    explicit FlightEstimator(const Priors& priors = Priors{});
    void predict(float dt);                       // random walk
    void update_u(float u_c, float sigma);
    void update_w(float w_c, float sigma);
    // Depth-rate residual r = z'_measured - z'_model, z'_model on the polar with C_D0 offset
    // dC_D0_model and ballast b_model (the flying ones), h = d z'_model / d C_D0 and
    // h_b = d z'_model / d b there. Gated: an innovation beyond params::innovation_gate sigmas, or
    // an update that would take C_D0 or b outside its bounds, is rejected (returns false).
    bool update_depth_rate(float r, float h, float dC_D0_model, float h_b, float b_model, float sigma);
    // Pitch residual of a held glide r = theta - theta_model (dive convention), theta_model the
    // pitch of the steady glide that sinks at the measured rate through the water, on the polar
    // with C_D0 offset dC_D0_model; h = d theta_model / d C_D0 at that sink rate. Gated as above.
    bool update_held_pitch(float r, float h, float dC_D0_model, float sigma);
    float u_c() const { return x_(0); }
    float w_c() const { return x_(1); }
    float drag_offset() const { return x_(2); }  // identified C_D0 - the vehicle file's
    float ballast() const { return x_(3); }      // m^3, identified: the hull displaces this beyond the file's
    float sigma_ballast() const;
    float sigma_u() const;
    float sigma_w() const;
    float sigma_drag() const;
    int rejected_in_a_row() const { return rejected_in_a_row_; }
    bool finite() const;
    void reset();  // to the priors
    // After a divergence: the vertical current, the drag and the ballast are as uncertain as at start again
    // (their values kept), so the next residuals are taken up instead of gated away forever.
    void reacquire();
    // The drag offset a fit of the polar's shape found (polar_fit.hpp), with its sigma: it replaces the
    // state, uncorrelated with the others (the fit read the same glides on another K).
    void set_drag(float offset, float sigma);

    // Depth-rate filter (alpha-beta) fed every step; returns the filtered z'.
    float filter_depth(float depth, float dt);
    float depth_rate() const { return zdot_; }
    float depth() const { return z_; }                                   // m, filtered
    bool depth_started() const { return depth_init_; }
    float predicted_depth(float dt) const { return z_ + zdot_ * dt; }    // for the next sample
    void reset_depth(float depth) { z_ = depth; zdot_ = 0.0f; depth_init_ = true; }

    // Dead reckoning of the flow-relative horizontal distance under water.
    void start_dive(float x_fix, float t) { x_start_ = x_fix; t_start_ = t; x_dr_ = 0.0f; dr_active_ = true; }
    void dead_reckon(float V_r, float gamma_r, float dt);
    bool surface_fix(float x_fix, float t, float gps_sigma);  // true: u_c updated

private:
    void update(int i, float z, float sigma);
    void start_variances();
    // The gated scalar update with row H and innovation nu; false (and counted) when rejected.
    bool update_gated(const Eigen::RowVector4f& H, float nu, float sigma);
    Priors prior_;
    Eigen::Matrix<float, 4, 1> x_;
    Eigen::Matrix4f P_;
    int rejected_in_a_row_ = 0;
    float z_ = 0.0f, zdot_ = 0.0f;
    bool depth_init_ = false;
    float x_start_ = 0.0f, t_start_ = 0.0f, x_dr_ = 0.0f;
    bool dr_active_ = false;
};

}  // namespace gg
