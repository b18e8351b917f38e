#include "current_estimator.hpp"

#include <cmath>

#include "params.hpp"

namespace gg {

CurrentEstimator::CurrentEstimator() { reset(); }

void CurrentEstimator::reset() {
    x_.setZero();
    P_ = Eigen::Matrix2f::Identity() * (params::current_initial_sigma * params::current_initial_sigma);
}

void CurrentEstimator::predict(float dt) {
    P_(0, 0) += params::current_walk_u * params::current_walk_u * dt;
    P_(1, 1) += params::current_walk_w * params::current_walk_w * dt;
}

void CurrentEstimator::update(int i, float z, float sigma) {
    if (!std::isfinite(z) || !std::isfinite(sigma) || sigma <= 0.0f || std::fabs(z) > params::current_max_abs) return;
    const float S = P_(i, i) + sigma * sigma;
    const Eigen::Vector2f K = P_.col(i) / S;
    x_ += K * (z - x_(i));
    P_ -= K * P_.row(i);
    P_ = 0.5f * (P_ + P_.transpose());  // keep it symmetric in float
}

void CurrentEstimator::update_u(float u_c, float sigma) { update(0, u_c, sigma); }
void CurrentEstimator::update_w(float w_c, float sigma) { update(1, w_c, sigma); }
float CurrentEstimator::sigma_u() const { return std::sqrt(P_(0, 0)); }
float CurrentEstimator::sigma_w() const { return std::sqrt(P_(1, 1)); }
bool CurrentEstimator::finite() const { return x_.allFinite() && P_.allFinite(); }

float CurrentEstimator::filter_depth(float depth, float dt) {
    if (!depth_init_) { reset_depth(depth); return 0.0f; }
    const float pred = z_ + zdot_ * dt;
    const float r = depth - pred;
    z_ = pred + params::depth_filter_alpha * r;
    zdot_ += params::depth_filter_beta * r / dt;
    return zdot_;
}

void CurrentEstimator::dead_reckon(float V_r, float gamma_r, float dt) {
    if (dr_active_ && std::isfinite(V_r) && std::isfinite(gamma_r)) x_dr_ += V_r * std::cos(gamma_r) * dt;
}

bool CurrentEstimator::surface_fix(float x_fix, float t, float gps_sigma) {
    if (!dr_active_ || !std::isfinite(x_fix)) return false;
    dr_active_ = false;
    const float T = t - t_start_;
    if (T < params::dac_min_time) return false;  // too short to separate current from fix noise
    // depth-averaged current = (ground track - water track) / time (x' = V_r cos + u_c)
    const float u = (x_fix - x_start_ - x_dr_) / T;
    update_u(u, std::sqrt(2.0f * gps_sigma * gps_sigma / (T * T) + params::dac_model_sigma * params::dac_model_sigma));
    return true;
}

}  // namespace gg
