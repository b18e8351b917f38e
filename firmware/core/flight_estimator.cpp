#include "flight_estimator.hpp"

#include <cmath>

#include "params.hpp"

namespace gg {

FlightEstimator::FlightEstimator(const Priors& priors) : prior_(priors) { reset(); }

namespace vp = gg::generated::vehicle;

void FlightEstimator::reset() {
    x_.setZero();
    x_(2) = prior_.drag * vp::C_D0;
    x_(3) = prior_.ballast;
    P_.setZero();
    P_(0, 0) = params::current_initial_sigma * params::current_initial_sigma;
    start_variances();
}

void FlightEstimator::reacquire() {
    for (int i = 0; i < 4; ++i)
        for (int j = 1; j < 4; ++j) P_(j, i) = P_(i, j) = 0.0f;
    start_variances();
}

// w_c, the drag and the ballast as uncertain as at the start (the current's prior, the mission's).
void FlightEstimator::start_variances() {
    const float sd = prior_.drag_sigma * vp::C_D0;
    P_(1, 1) = params::current_initial_sigma * params::current_initial_sigma;
    P_(2, 2) = sd * sd;
    P_(3, 3) = prior_.ballast_sigma * prior_.ballast_sigma;
    rejected_in_a_row_ = 0;
}

void FlightEstimator::predict(float dt) {
    P_(0, 0) += params::current_walk_u * params::current_walk_u * dt;
    P_(1, 1) += params::current_walk_w * params::current_walk_w * dt;
    const float wd = params::drag_walk * vp::C_D0;  // fouling grows over weeks, not minutes
    P_(2, 2) += wd * wd * dt;
    P_(3, 3) += params::ballast_walk * params::ballast_walk * dt;
}

void FlightEstimator::update(int i, float z, float sigma) {
    if (!std::isfinite(z) || !std::isfinite(sigma) || sigma <= 0.0f || std::fabs(z) > params::current_max_abs) return;
    const float S = P_(i, i) + sigma * sigma;
    const Eigen::Matrix<float, 4, 1> K = P_.col(i) / S;
    x_ += K * (z - x_(i));
    P_ -= K * P_.row(i);
    P_ = 0.5f * (P_ + P_.transpose());  // keep it symmetric in float
}

bool FlightEstimator::update_depth_rate(float r, float h, float dC_D0_model, float h_b, float b_model, float sigma) {
    if (!std::isfinite(r) || !std::isfinite(h) || !std::isfinite(dC_D0_model) || !std::isfinite(h_b) ||
        !std::isfinite(b_model)) {
        ++rejected_in_a_row_;
        return false;
    }
    // the model flew at dC_D0_model and b_model
    const float nu = r - (x_(1) + h * (x_(2) - dC_D0_model) + h_b * (x_(3) - b_model));
    return update_gated(Eigen::RowVector4f(0.0f, 1.0f, h, h_b), nu, sigma);
}

bool FlightEstimator::update_held_pitch(float r, float h, float dC_D0_model, float sigma) {
    if (!std::isfinite(r) || !std::isfinite(h) || !std::isfinite(dC_D0_model)) {
        ++rejected_in_a_row_;
        return false;
    }
    return update_gated(Eigen::RowVector4f(0.0f, 0.0f, h, 0.0f), r - h * (x_(2) - dC_D0_model), sigma);
}

// An innovation beyond innovation_gate sigmas, or an update that would take C_D0, w_c or b outside
// its bounds, is rejected.
bool FlightEstimator::update_gated(const Eigen::RowVector4f& H, float nu, float sigma) {
    if (!(sigma > 0.0f) || !std::isfinite(nu)) {
        ++rejected_in_a_row_;
        return false;
    }
    const float S = (H * P_ * H.transpose())(0, 0) + sigma * sigma;
    const Eigen::Matrix<float, 4, 1> K = P_ * H.transpose() / S;
    const Eigen::Matrix<float, 4, 1> x = x_ + K * nu;
    const float lo = (params::drag_min_fraction - 1.0f) * vp::C_D0, hi = (params::drag_max_fraction - 1.0f) * vp::C_D0;
    if (!(nu * nu <= params::innovation_gate * params::innovation_gate * S) || !(x(2) >= lo && x(2) <= hi) ||
        !(std::fabs(x(1)) <= params::current_max_abs) || !(std::fabs(x(3)) <= params::ballast_max)) {
        ++rejected_in_a_row_;
        return false;
    }
    x_ = x;
    P_ -= K * H * P_;
    P_ = 0.5f * (P_ + P_.transpose());
    rejected_in_a_row_ = 0;
    return true;
}

void FlightEstimator::update_u(float u_c, float sigma) { update(0, u_c, sigma); }
void FlightEstimator::update_w(float w_c, float sigma) { update(1, w_c, sigma); }
void FlightEstimator::set_drag(float offset, float sigma) {
    if (!std::isfinite(offset) || !std::isfinite(sigma) || !(sigma > 0.0f)) return;
    x_(2) = offset;
    P_.row(2).setZero();
    P_.col(2).setZero();
    P_(2, 2) = sigma * sigma;
}

float FlightEstimator::sigma_u() const { return std::sqrt(P_(0, 0)); }
float FlightEstimator::sigma_w() const { return std::sqrt(P_(1, 1)); }
float FlightEstimator::sigma_drag() const { return std::sqrt(P_(2, 2)); }
float FlightEstimator::sigma_ballast() const { return std::sqrt(P_(3, 3)); }
bool FlightEstimator::finite() const { return x_.allFinite() && P_.allFinite(); }

float FlightEstimator::filter_depth(float depth, float dt) {
    if (!depth_init_) { reset_depth(depth); return 0.0f; }
    const float pred = z_ + zdot_ * dt;
    const float r = depth - pred;
    z_ = pred + params::depth_filter_alpha * r;
    zdot_ += params::depth_filter_beta * r / dt;
    return zdot_;
}

void FlightEstimator::dead_reckon(float V_r, float gamma_r, float dt) {
    if (dr_active_ && std::isfinite(V_r) && std::isfinite(gamma_r)) x_dr_ += V_r * std::cos(gamma_r) * dt;
}

bool FlightEstimator::surface_fix(float x_fix, float t, float gps_sigma) {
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
