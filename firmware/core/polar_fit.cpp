#include "polar_fit.hpp"

#include <cmath>

#include "clamp.hpp"
#include "params.hpp"

namespace gg {

namespace vp = gg::generated::vehicle;

namespace {
// The glide at C_L on the polar (C_D0, K, lift), net weight W, whose sink rate changes by trend m/s^2:
// its sink rate through the water and its dive pitch. Steady (trend 0): (3.1)-(3.3), (3.6). A glide
// that slows at V' (< 0) flies flatter than the steady one: along its path m V' = m W sin|gamma_r| - D,
// across it L = m W cos|gamma_r|, so tan|gamma_r| = C_D / C_L + V' / (W cos|gamma_r|) and
// V_r^2 = W cos|gamma_r| / (R_m C_L); V' is the sink's trend over sin|gamma_r| (gamma_r nearly still).
// Read steady, combo_tail's held window (slowing at 2e-4 m/s^2 towards its stall) was 4.6 mrad off
// its steady glide, 0.7 with the trend (SIL, truth).
void glide(float C_L, float W, float trend, const Polar& p, float& sink, float& theta) {
    const float C_D = p.C_D(C_L);
    const float n = std::sqrt(C_L * C_L + C_D * C_D);
    const float accel = trend * n / C_D;                            // V' = trend / sin|gamma_r|
    const float gamma = std::atan(C_D / C_L + accel * n / (W * C_L));  // cos|gamma_r| = C_L / n
    const float V_r = std::sqrt(W * std::cos(gamma) / (vp::R_m * C_L));
    sink = V_r * std::sin(gamma);
    theta = p.alpha_of(C_L) - gamma;
}

Polar polar_of(const PolarFit::X& x) {
    return Polar{vp::C_D0 * (1.0f + x(0)), vp::K * (1.0f + x(1)), 0.0f, 0.0f, 1.0f + x(2)};
}

// Within the fit's bounds: the drag the estimator's own, K and the lift the spec's.
void bound(PolarFit::X& x) {
    x(0) = clampf(x(0), params::drag_min_fraction - 1.0f, params::drag_max_fraction - 1.0f);
    x(1) = clampf(x(1), -params::polar_fit_shape_max, params::polar_fit_shape_max);
    x(2) = clampf(x(2), -params::polar_fit_shape_max, params::polar_fit_shape_max);
    for (int i = 3; i < PolarFit::n_x; ++i) x(i) = clampf(x(i), 0.02f, vp::C_L_max);
}
}  // namespace

void PolarFit::start(const GlideReading* readings, int n, const Polar& p, const FitPriors& priors) {
    read_ = readings;
    n_read_ = n < 2 ? 2 : (n > max_readings ? max_readings : n);
    pr_ = priors;
    x_ = X::Zero();
    x_(0) = priors.drag;
    x_(1) = priors.K;
    x_(2) = priors.lift;
    for (int i = 0; i < max_readings; ++i) {  // each glide's C_L on the flown polar, from its pitch's steady glide
        const GlideReading r = i < n_read_ ? read_[i] : GlideReading{};
        // A window too short to say its trend is read steady (its sigma covers the rest).
        trend_[i] = r.last - r.since >= params::polar_fit_trend_window ? r.sink_trend() : 0.0f;
        const SteadyState ss = steady_from_pitch(r.theta, r.W_m, false, p);
        x_(3 + i) = ss.ok ? p.C_L_of(std::fabs(ss.alpha)) : p.C_L_of(p.alpha_peak);
        C_L_start_[i] = x_(3 + i);
    }
    bound(x_);
    iterations_ = 0;
    phase_ = 0;
    converged_ = false;
    state_ = State::RUNNING;
}

PolarFit::R PolarFit::residuals(const X& x) const {
    R r;
    const Polar p = polar_of(x);
    for (int i = 0; i < max_readings; ++i) {
        if (i >= n_read_) {  // no glide: its C_L held where it started (the normal equations stay regular)
            r(2 * i) = x(3 + i) - C_L_start_[i];
            r(2 * i + 1) = 0.0f;
            continue;
        }
        float sink = 0.0f, theta = 0.0f;
        glide(x(3 + i), read_[i].W_m, trend_[i], p, sink, theta);
        r(2 * i) = (sink - read_[i].sink) / params::polar_fit_sink_sigma;
        r(2 * i + 1) = (theta - read_[i].theta) / params::polar_fit_pitch_sigma;
    }
    // The drag prior is a one-number drag, learnt (or assumed) with the file's K: at a glide of C_L it
    // is C_D0 + K C_L^2's error, so K's own uncertainty is in it by K C_L^2 / C_D0 (about 1 at the
    // L/D optimum, 2.5 at a tail's held C_L 0.41), at the readings' largest C_L. Taken as C_D0's,
    // combo_tail's learnt +47 % at 5 % fitted a lift slope 9 % below the vehicle's, flew it 3.3 mrad
    // short of its top and read alpha 0.83 deg RMS; with K's part its fits say the file's lift slope
    // (-0.4 %) and are not flown (2 mrad short of the top): 0.30 deg (SIL, measured).
    float C_L_top = 0.0f;
    for (int i = 0; i < n_read_; ++i) C_L_top = std::fmax(C_L_top, x(3 + i));
    const float K_part = pr_.K_sigma * vp::K * C_L_top * C_L_top / vp::C_D0;
    r(2 * max_readings) = (x(0) - pr_.drag) / std::sqrt(pr_.drag_sigma * pr_.drag_sigma + K_part * K_part);
    r(2 * max_readings + 1) = (x(1) - pr_.K) / pr_.K_sigma;
    r(2 * max_readings + 2) = (x(2) - pr_.lift) / pr_.lift_sigma;
    return r;
}

namespace {
using Square = float[PolarFit::n_x][PolarFit::n_x];
using Vector = float[PolarFit::n_x];

// The Cholesky factor L of a symmetric positive definite N, in place (its lower triangle); false if N
// is not positive definite. By hand, not Eigen's LLT: its fixed-size product and solver templates
// cost 10 KiB of the M4F's flash.
bool cholesky(Square& N) {
    constexpr int n = PolarFit::n_x;
    for (int j = 0; j < n; ++j) {
        float d = N[j][j];
        for (int k = 0; k < j; ++k) d -= N[j][k] * N[j][k];
        if (!(d > 0.0f)) return false;
        N[j][j] = std::sqrt(d);
        for (int i = j + 1; i < n; ++i) {
            float v = N[i][j];
            for (int k = 0; k < j; ++k) v -= N[i][k] * N[j][k];
            N[i][j] = v / N[j][j];
        }
    }
    return true;
}

// x of L L^T x = b.
void solve(const Square& L, const Vector& b, Vector& x) {
    constexpr int n = PolarFit::n_x;
    for (int i = 0; i < n; ++i) {  // L y = b
        float v = b[i];
        for (int k = 0; k < i; ++k) v -= L[i][k] * x[k];
        x[i] = v / L[i][i];
    }
    for (int i = n - 1; i >= 0; --i) {  // L^T x = y
        float v = x[i];
        for (int k = i + 1; k < n; ++k) v -= L[k][i] * x[k];
        x[i] = v / L[i][i];
    }
}
}  // namespace

// Gauss-Newton: J dx = -r in the least-squares sense, through the normal equations (J^T J is
// positive definite: the priors alone make it so). One residual evaluation a step (the residual at
// x, then each Jacobian column by a forward difference), the solve with the last column: an
// iteration is n_x + 1 steps, and no M4F step pays for more than three glides' sink and pitch.
bool PolarFit::advance() {
    if (state_ != State::RUNNING) return state_ != State::IDLE;
    constexpr float h = 1e-3f;
    if (phase_ == 0) {
        r_ = residuals(x_);
        phase_ = 1;
        return false;
    }
    X xh = x_;
    xh(phase_ - 1) += h;
    J_[phase_ - 1] = (residuals(xh) - r_) / h;
    if (++phase_ <= n_x) return false;
    phase_ = 0;
    Square N;
    Vector g, dx;
    for (int a = 0; a < n_x; ++a) {
        g[a] = -J_[a].dot(r_);
        for (int b = 0; b < n_x; ++b) N[a][b] = J_[a].dot(J_[b]);
    }
    bool finite = cholesky(N);
    if (finite) solve(N, g, dx);
    float step = 0.0f;
    for (int a = 0; a < n_x && finite; ++a) {
        finite = std::isfinite(dx[a]);
        x_(a) += dx[a];
        step = std::fmax(step, std::fabs(dx[a]));
    }
    if (!finite) {
        state_ = State::REJECTED;
        return true;
    }
    bound(x_);
    ++iterations_;
    converged_ = step < params::polar_fit_tolerance;
    if (!converged_ && iterations_ < params::polar_fit_iterations) return false;
    for (int j = 0; j < 3; ++j) {  // the posterior covariance of (dC_D0, dK, dlift): N^-1's first block
        Vector e = {}, column;
        e[j] = 1.0f;
        solve(N, e, column);
        for (int i = 0; i < 3; ++i) cov_(i, j) = column[i];
    }
    decide();
    return true;
}

// Accepted only if it explains both readings (each residual within polar_fit_residual_max sigmas:
// a glide that was not steady, or a vehicle outside the model, is not fitted), converged, finite,
// inside the bounds, and its glides span the priors' C_L_span in C_L (else the fit is the priors').
void PolarFit::decide() {
    const R r = residuals(x_);
    worst_ = r.head(2 * n_read_).cwiseAbs().maxCoeff();
    const bool inside = std::fabs(x_(1)) < params::polar_fit_shape_max && std::fabs(x_(2)) < params::polar_fit_shape_max;
    float lo = x_(3), hi = x_(3);
    for (int i = 1; i < n_read_; ++i) {
        lo = std::fmin(lo, x_(3 + i));
        hi = std::fmax(hi, x_(3 + i));
    }
    const bool distinct = hi - lo >= pr_.C_L_span;
    const bool ok = r.allFinite() && std::isfinite(sigma_C_D0()) && worst_ <= params::polar_fit_residual_max &&
                    converged_ && inside && distinct;
    state_ = ok ? State::ACCEPTED : State::REJECTED;
}

float PolarFit::C_D0() const { return vp::C_D0 * (1.0f + x_(0)); }
float PolarFit::K() const { return vp::K * (1.0f + x_(1)); }

}  // namespace gg
