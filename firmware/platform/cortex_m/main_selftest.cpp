// Self-test image: runs the core over the recorded and the flown input sequences, prints the reports over
// semihosting with the per-step cost from SysTick, and exits with the failure count.
#include <cmath>

#include "alpha_hold.hpp"
#include "board.hpp"
#include "polar_fit.hpp"
#include "selftest.hpp"

namespace {
std::uint64_t total_ticks = 0;
std::uint32_t max_ticks = 0, max_after_init = 0, t0 = 0, steps_timed = 0;
void timer(bool start) {
    if (start) { t0 = board::systick_now(); return; }
    const std::uint32_t dt = (t0 - board::systick_now()) & 0x00FFFFFFu;  // down-counter
    total_ticks += dt;
    if (dt > max_ticks) max_ticks = dt;
    if (++steps_timed > 1 && dt > max_after_init) max_after_init = dt;  // the first step builds the statics
}
void print_u(const char* label, std::uint32_t v) {
    char buf[48];
    int n = 0;
    for (const char* p = label; *p; ++p) buf[n++] = *p;
    char tmp[12];
    int k = 0;
    do { tmp[k++] = static_cast<char>('0' + v % 10u); v /= 10u; } while (v);
    while (k) buf[n++] = tmp[--k];
    buf[n++] = '\n';
    buf[n] = 0;
    board::semihost_write(buf);
}
void no_timer(bool) {}

// The polar fit's dearest step (polar_fit.hpp: one residual evaluation, and every seventh the 6x6
// solve), run to its decision on three steady glides of C_D0 +25 %, K -15 %, C_L_alpha -10 %.
std::uint32_t polar_fit_step_max() {
    const gg::Polar truth{1.25f * gg::generated::vehicle::C_D0, 0.85f * gg::generated::vehicle::K, 0.0f, 0.0f, 0.9f};
    constexpr float W = gg::generated::vehicle::W_m_nominal;
    const gg::GlideReading r[3] = {gg::steady_reading(truth, 0.22f, W), gg::steady_reading(truth, 0.325f, W),
                                   gg::steady_reading(truth, 0.45f, W)};
    gg::PolarFit fit;
    fit.start(r, 3, gg::Polar::compiled(), gg::FitPriors{});
    std::uint32_t worst = 0;
    for (int k = 0; k < 200 && fit.state() == gg::PolarFit::State::RUNNING; ++k) {
        const std::uint32_t start = board::systick_now();
        fit.advance();
        const std::uint32_t dt = (start - board::systick_now()) & 0x00FFFFFFu;
        if (dt > worst) worst = dt;
    }
    return worst * board::instructions_per_tick;
}

// The held glide's posterior sigma (alpha_hold.hpp: five steady sink rates), paid each step a glide
// is held on a flown fit, in the fit's steps too.
std::uint32_t held_sigma_instructions() {
    Eigen::Matrix3f cov = Eigen::Matrix3f::Identity() * 0.0025f;
    const std::uint32_t start = board::systick_now();
    const volatile float sigma = gg::held_alpha_sigma(0.13f, gg::generated::vehicle::W_m_nominal, gg::Polar::compiled(), cov);
    const std::uint32_t dt = (start - board::systick_now()) & 0x00FFFFFFu;
    (void)sigma;
    return dt * board::instructions_per_tick;
}
}  // namespace

// The recorded sequence first (its report is the one the host's is compared with), then the
// flown one and the floored one, timed: the step cost of whole dives with identification, a pitch
// floor and held glides.
int main() {
    board::systick_start();
    const gg::selftest::Result recorded = gg::selftest::run(board::semihost_write, no_timer, 12000);
    const gg::selftest::Result r = gg::selftest::run(board::semihost_write, timer, 12000, gg::selftest::Kind::FLOWN);
    // The mean is the flown dive's; the floored one (its first 5000 steps: the floor, then the held
    // glide, to the end of its tail current) adds to the worst.
    const auto per_step = static_cast<std::uint32_t>(total_ticks * board::instructions_per_tick / r.steps);
    steps_timed = 0;  // its first step is a first step too
    const gg::selftest::Result f = gg::selftest::run(board::semihost_write, timer, 5000, gg::selftest::Kind::FLOORED);
    print_u("instructions_per_step_mean ", per_step);
    print_u("instructions_per_step_max ", max_ticks * board::instructions_per_tick);
    print_u("instructions_per_step_max_after_init ", max_after_init * board::instructions_per_tick);
    print_u("polar_fit_step_instructions_max ", polar_fit_step_max());
    print_u("held_sigma_instructions ", held_sigma_instructions());
    return recorded.failures + r.failures + f.failures;
}
