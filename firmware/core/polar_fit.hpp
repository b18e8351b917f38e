// The polar's shape from steady glides (issue 10): C_D0, K and C_L_alpha fitted jointly to a glide
// where pitch pins alpha (a drag-learning glide: the pitch floor's, in a glide whose optimum is held)
// and held glides (alpha read from the sink rate, beyond the pitch limit), or an identification leg's
// steeper glide (GuidanceLoop::follow_identification_leg), as a maximum a posteriori estimate with
// Gaussian priors on the three.
//
// Why: a held glide flies the C_L its sink rate says on the polar flown, and the drag learnt where
// pitch pins alpha, with the file's K, is the polar's value at that glide's C_L only. C_D0 +25 %,
// K -15 %, C_L_alpha -10 % learnt +9 % there (the file's within its sigma) and held C_L 0.34 where its
// optimum is 0.40 (0.9465 of the achievable optimum; SIL, measured); beyond the pitch limit nothing
// else learns. Each steady glide is two equations, its sink rate (3.1)-(3.3) and its pitch (3.3,
// 3.6), in the three coefficients and its own C_L: two glides at two C_L leave one direction to the
// priors (with the spec's, offline, combo_updraft's two fly alpha 0.156 for a true optimum of 0.140,
// 0.992 of its steady optimum: benchmarks/identifiability_map.py), a third decides it.
// Once flown, the held glide moves to the fitted optimum, and a reading there is fitted with the
// first two: combo_updraft's fits went K -18 % to -12 % and C_L_alpha -6 % to -12 % (truth -15 %,
// -10 %) and it flew 0.975 (SIL, measured).
//
// Unknowns x = (dC_D0, dK, dlift, C_L_1..3), fractions of the file's and each glide's C_L; residuals:
// per glide the sink and the pitch against the model's, over their sigmas, and the three priors.
// Gauss-Newton (forward-difference Jacobian, 6x6 normal equations), one residual evaluation per
// advance(), so that no M4F step pays for more than one.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "flight_model.hpp"
#include "params.hpp"

namespace gg {

// A steady glide's reading, the mean over a steady window: its low-passed pitch (dive convention,
// rad, < 0), its sink rate through the water (m/s, > 0) and its net weight |W_m| (m/s^2).
struct GlideReading {
    float theta = 0.0f, sink = 0.0f, W_m = 0.0f;  // the window's means
    float since = 0.0f, last = 0.0f;  // s, the window's first and last sample
    int n = 0;                        // samples
    float t_mean = 0.0f, t_m2 = 0.0f, ts_c = 0.0f;  // running moments of time, for the sink's trend
    void add(float th, float s, float W, float t) {
        if (n == 0) since = t;
        last = t;
        const float k = 1.0f / static_cast<float>(n + 1);
        const float dt = (t - since) - t_mean;  // time from the window's start: float keeps its resolution
        theta += (th - theta) * k;
        W_m += (W - W_m) * k;
        t_mean += dt * k;
        const float ds = s - sink;
        sink += ds * k;
        t_m2 += dt * ((t - since) - t_mean);  // Welford
        ts_c += dt * (s - sink);
        ++n;
    }
    // The sink rate's trend over the window, m/s^2 (least squares; 0 until it spans a few samples):
    // a glide that slows flies flatter than the steady one of its C_L (PolarFit's model).
    float sink_trend() const { return n >= 3 && t_m2 > 0.0f ? ts_c / t_m2 : 0.0f; }
    void clear() { *this = GlideReading{}; }
    // A sample still of this window's glide: within pitch_tol and sink_tol of its mean (an empty
    // window takes any).
    bool holds(float th, float s, float pitch_tol, float sink_tol) const {
        return n == 0 || (std::fabs(th - theta) <= pitch_tol && std::fabs(s - sink) <= sink_tol);
    }
};

// The reading of the exact steady dive at C_L on p at net weight |W_m| (its pitch (3.3, 3.6), its sink
// rate (3.1)-(3.3)), as a window of `samples`: the fit's test and bench data.
inline GlideReading steady_reading(const Polar& p, float C_L, float W_m, int samples = 30) {
    const float C_D = p.C_D(C_L);
    const float n = std::sqrt(C_L * C_L + C_D * C_D);
    GlideReading r;
    r.theta = p.alpha_of(C_L) - std::atan2(C_D, C_L);
    r.sink = steady_speed(n, W_m) * C_D / n;
    r.W_m = W_m;
    r.n = samples;
    return r;
}

struct FitPriors {
    float drag = 0.0f, drag_sigma = 0.25f;  // C_D0, fractions of the file's less 1
    float K_sigma = 0.15f, lift_sigma = 0.10f;
    float K = 0.0f, lift = 0.0f;            // K and C_L_alpha, fractions of the file's less 1 (a carried fit's)
    float C_L_span = params::polar_fit_C_L_separation;  // the glides' C_L must span this, or the fit is the priors' (rejected)
};

class PolarFit {
public:
    enum class State : std::uint8_t { IDLE, RUNNING, ACCEPTED, REJECTED };
    static constexpr int max_readings = 3;
    // Starts the fit of n readings (2 or 3: the first where pitch pins alpha, then held glides), each
    // glide's C_L started from p's. The readings are the caller's, read in place: they must not change
    // while the fit runs.
    void start(const GlideReading* readings, int n, const Polar& p, const FitPriors& priors);
    void reset() { state_ = State::IDLE; }
    // One step of the fit (a residual evaluation; every n_x + 1 steps a Gauss-Newton iteration); true
    // once decided (accepted or rejected).
    bool advance();
    State state() const { return state_; }
    float C_D0() const;  // of the fit
    float K() const;
    float lift_scale() const { return 1.0f + x_(2); }
    float sigma_C_D0() const { return generated::vehicle::C_D0 * std::sqrt(cov_(0, 0)); }  // posterior, absolute
    // The posterior covariance of (C_D0, K, C_L_alpha) as fractions of the file's (the inverse of the
    // last iteration's normal equations): what the readings leave unknown of the polar.
    const Eigen::Matrix3f& covariance() const { return cov_; }
    float worst_residual() const { return worst_; }   // largest |reading residual| / sigma at the fit
    float C_L(int i) const { return x_(3 + i); }

    static constexpr int n_x = 3 + max_readings, n_r = 2 * max_readings + 3;
    using X = Eigen::Matrix<float, n_x, 1>;
    using R = Eigen::Matrix<float, n_r, 1>;
    R residuals(const X& x) const;

private:
    void decide();
    const GlideReading* read_ = nullptr;
    int n_read_ = 0;
    float C_L_start_[max_readings] = {};
    float trend_[max_readings] = {};  // m/s^2, each reading's sink trend the model takes
    FitPriors pr_{};
    X x_ = X::Zero();
    State state_ = State::IDLE;
    int iterations_ = 0, phase_ = 0;  // phase: 0 the residual at x, j > 0 the Jacobian's column j - 1
    R r_, J_[n_x];  // written before they are read (phase 0, then each column)
    bool converged_ = false;
    float worst_ = 0.0f;
    Eigen::Matrix3f cov_ = Eigen::Matrix3f::Zero();
};

}  // namespace gg
