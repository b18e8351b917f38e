// Water-current estimate (u_c, w_c) with its uncertainty: a 2-state Kalman filter, Eigen
// fixed size. Measurements:
//  - w_c continuously from the depth-rate residual: z' = -V_r sin(gamma_r) + w_c (ERRATA sign),
//    with V_r, gamma_r from the flight model (or the flow sensor);
//  - u_c at each surfacing: (GPS fix - fix at the dive start - dead reckoning) / time under water;
//  - an external CURRENT_HINT, with its own sigma.
#pragma once

#include <Eigen/Core>

namespace gg {

class CurrentEstimator {
public:
    CurrentEstimator();
    void predict(float dt);                       // random walk
    void update_u(float u_c, float sigma);
    void update_w(float w_c, float sigma);
    float u_c() const { return x_(0); }
    float w_c() const { return x_(1); }
    float sigma_u() const;
    float sigma_w() const;
    bool finite() const;
    void reset();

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
    Eigen::Vector2f x_;
    Eigen::Matrix2f P_;
    float z_ = 0.0f, zdot_ = 0.0f;
    bool depth_init_ = false;
    float x_start_ = 0.0f, t_start_ = 0.0f, x_dr_ = 0.0f;
    bool dr_active_ = false;
};

}  // namespace gg
