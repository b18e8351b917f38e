#include "current_estimator.hpp"

#include <cmath>

namespace gg {

namespace {
constexpr float initial_sigma = 0.3f;       // m/s: nothing known at start
constexpr float walk_u = 2e-4f;             // m/s per sqrt(s): currents drift slowly
constexpr float walk_w = 1e-3f;
constexpr float max_abs_current = 2.0f;     // m/s: anything beyond is a fault, not ocean
// Alpha-beta gains for 10 Hz depth at ~1 cm noise: ~10 s rate time constant.
constexpr float ab_alpha = 0.15f;
constexpr float ab_beta = 0.004f;
}  // namespace

CurrentEstimator::CurrentEstimator() { reset(); }

void CurrentEstimator::reset() {
    x_.setZero();
    P_ = Eigen::Matrix2f::Identity() * (initial_sigma * initial_sigma);
}

void CurrentEstimator::predict(float dt) {
    P_(0, 0) += walk_u * walk_u * dt;
    P_(1, 1) += walk_w * walk_w * dt;
}

void CurrentEstimator::update(int i, float z, float sigma) {
    if (!std::isfinite(z) || !std::isfinite(sigma) || sigma <= 0.0f || std::fabs(z) > max_abs_current) return;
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
    z_ = pred + ab_alpha * r;
    zdot_ += ab_beta * r / dt;
    return zdot_;
}

void CurrentEstimator::dead_reckon(float V_r, float gamma_r, float dt) {
    if (dr_active_ && std::isfinite(V_r) && std::isfinite(gamma_r)) x_dr_ += V_r * std::cos(gamma_r) * dt;
}

bool CurrentEstimator::surface_fix(float x_fix, float t, float gps_sigma) {
    if (!dr_active_ || !std::isfinite(x_fix)) return false;
    dr_active_ = false;
    const float T = t - t_start_;
    if (T < 30.0f) return false;  // too short to separate current from fix noise
    // depth-averaged current = (ground track - water track) / time (x' = V_r cos + u_c)
    const float u = (x_fix - x_start_ - x_dr_) / T;
    const float model_sigma = 0.01f;  // dead-reckoning model error, m/s
    update_u(u, std::sqrt(2.0f * gps_sigma * gps_sigma / (T * T) + model_sigma * model_sigma));
    return true;
}

}  // namespace gg
