#include "selftest.hpp"

#include <cmath>

#include "frames.hpp"
#include "guidance_loop.hpp"
#include "moving_mass.hpp"
#include "polar_table.hpp"
#include "vehicle_params.hpp"

namespace gg::selftest {

namespace vp = gg::generated::vehicle;

namespace {
// Fixed-point text without printf (newlib-nano has no float printf by default).
void fmt(char*& p, float v) {
    if (!std::isfinite(v)) { *p++ = 'n'; *p++ = 'a'; *p++ = 'n'; return; }
    if (v < 0.0f) { *p++ = '-'; v = -v; }
    const auto scaled = static_cast<std::uint64_t>(static_cast<double>(v) * 1e7 + 0.5);
    char tmp[24];
    int n = 0;
    std::uint64_t ip = scaled / 10000000u, fp = scaled % 10000000u;
    do { tmp[n++] = static_cast<char>('0' + ip % 10u); ip /= 10u; } while (ip);
    while (n) *p++ = tmp[--n];
    *p++ = '.';
    for (int i = 6; i >= 0; --i) { tmp[i] = static_cast<char>('0' + fp % 10u); fp /= 10u; }
    for (int i = 0; i < 7; ++i) *p++ = tmp[i];
}
void fmt_int(char*& p, long v) {
    if (v < 0) { *p++ = '-'; v = -v; }
    char tmp[16];
    int n = 0;
    do { tmp[n++] = static_cast<char>('0' + v % 10); v /= 10; } while (v);
    while (n) *p++ = tmp[--n];
}
void str(char*& p, const char* s) { while (*s) *p++ = *s++; }

// The recorded input sequence: a synthetic dive (depth ramp with a pull-up, pitch oscillation,
// LCG noise), identical on every target because it uses only integer arithmetic and exact
// float operations on small integers (Kind::RECORDED: what the host and the Cortex-M compare).
// Its pitch is prescribed while the mass feedback follows the commands, which issue 11's pitch
// monitor reads as a pitch sensor off its mass balance: it aborts (PITCH_IMPLAUSIBLE) at about
// step 1100, and from there on its steps are ABORT steps.
//
// Kind::FLOWN is the same dive with the pitch following the commanded mass through the moment
// balance (a first-order lag), so it is flown whole: the vehicle sinks 15 % slower than the
// file's steady glide (0.120 against 0.1405 m/s), the firmware identifies a higher C_D0 and flies
// it, from step 4000 a +0.1 m/s tail hint puts its glide next to the top of theta(alpha), held
// short of the pitch limit (its drag learnt from its pitch), and from step 5000 to the turn a
// 0.1 m/s updraft hint puts it beyond the top, where it holds alpha from the sink rate. Its step
// cost is the bench's figure.
// Kind::FLOORED flies the same dive with a +0.15 m/s tail hint from its first step to step 5000: its
// glide starts next to the top of theta(alpha) with its drag unknown, so it flies the pitch floor
// (GuidanceLoop::drag_floor_alpha) until its drag is learnt, then the held glide; the bench times its
// first 5000 steps (at 5000 this sequence's crude pitch model leaves the mass balance of the steeper
// glide its floor made it learn, and the pitch monitor aborts: PITCH_IMPLAUSIBLE).
// Its outputs are not compared across targets: the pitch follows the commands, so float libm
// differences grow through the loop (1.6 mm of mass within the held phase, measured).
struct Sequence {
    Kind kind = Kind::RECORDED;
    std::uint32_t seed = 0xC0FFEEu;
    float theta = -0.3245f;  // rad, the flown sequence's pitch
    // The flown sequence's pitch: the balance r1x cos + r1z sin = eps (eps: the glide's aerodynamic
    // arm, 0.3 mm) of the commanded mass, approached with a 5 s lag, plus a small sawtooth.
    float flown_pitch(int k, const Outputs& last) {
        if (k > 0) {
            const float eps = k < 6000 ? -3e-4f : 3e-4f;
            float th = theta;
            for (int i = 0; i < 3; ++i) {  // Newton on f(th) = r1x cos th + r1z sin th - eps
                const float f = last.mass_cmd * std::cos(th) + vp::mm_r1z * std::sin(th) - eps;
                const float df = -last.mass_cmd * std::sin(th) + vp::mm_r1z * std::cos(th);
                th -= f / df;
            }
            if (std::isfinite(th)) theta += (th - theta) * 0.1f / 5.0f;
        }
        return theta + 0.002f * static_cast<float>((k % 200) - 100) / 100.0f;
    }
    float noise() { seed = seed * 1664525u + 1013904223u; return static_cast<float>(static_cast<int>(seed >> 20) - 2048) / 204800.0f; }
    // The actuators echo the last commands (a servo that follows): a fixed feedback reads as a jam
    // and the whole sequence would be flown in ABORT.
    void fill(int k, const Outputs& last, Inputs& in) {
        const float t = static_cast<float>(k) * 0.1f;
        constexpr float per_step = 0.0120f;  // m
        const float depth = k < 6000 ? static_cast<float>(k) * per_step : static_cast<float>(12000 - k) * per_step;
        in.t = t;
        in.depth = {depth + noise(), t, true};
        const float recorded_pitch = (k < 6000 ? -0.3245f : 0.3245f) + 0.01f * static_cast<float>((k % 200) - 100) / 100.0f;
        const bool flown = kind != Kind::RECORDED;
        in.pitch = {flown ? flown_pitch(k, last) : recorded_pitch, t, true};
        in.pitch_rate = {noise() * 0.1f, t, true};
        in.mass_position = {k == 0 ? 0.02f : last.mass_cmd, t, true};
        in.pump_volume = {k == 0 ? -2.434e-4f : last.pump_volume_cmd, t, true};
        in.gps_x = {0.0f, t, depth < 0.5f};
        const bool floored = kind == Kind::FLOORED;
        if ((k >= 1000 || floored) && k % 100 == 0) {  // a CURRENT_HINT every 10 s, as the SIL plant sends
            const bool tail = flown && (floored ? k < 5000 : k >= 4000 && k < 5000);
            const bool updraft = flown && k >= 5000 && k < 6000;
            in.hint_u_c = {updraft ? 0.0f : (tail ? (floored ? 0.15f : 0.1f) : -0.2f), t, true};
            in.hint_w_c = {updraft ? -0.1f : 0.0f, t, true};
            in.hint_sigma = updraft || tail ? 0.002f : 0.02f;
        }
        if (k == 3000) in.depth.value = NAN;  // a bad sample must not propagate
    }
};
}  // namespace

Result run(Print print, Timer timer, int steps, Kind kind) {
    Result r{0, 0};
    Config cfg;
    cfg.target_depth = 70.0f;  // the ramp turns at 72 m
    // static: no large object on a small stack; one per kind, each run from its start
    static GuidanceLoop recorded_loop(cfg), flown_loop(cfg), floored_loop(cfg);
    GuidanceLoop& loop = kind == Kind::FLOWN ? flown_loop : (kind == Kind::FLOORED ? floored_loop : recorded_loop);
    Sequence seq;
    seq.kind = kind;
    const char* prefix = kind == Kind::FLOWN ? "flown " : (kind == Kind::FLOORED ? "floored " : "");
    Inputs in;
    Outputs out;
    char line[160];
    for (int k = 0; k < steps; ++k) {
        seq.fill(k, out, in);
        timer(true);
        loop.step(in, out);
        timer(false);
        ++r.steps;
        const bool finite = std::isfinite(out.mass_cmd) && std::isfinite(out.pump_volume_cmd);
        const bool bounded = out.mass_cmd >= vp::mm_r1x_min && out.mass_cmd <= vp::mm_r1x_max &&
                             out.pump_volume_cmd >= vp::pump_volume_min && out.pump_volume_cmd <= vp::pump_volume_max;
        if (!finite || !bounded) ++r.failures;
        if (k % 500 == 0 || k == steps - 1) {
            char* p = line;
            str(p, prefix);
            str(p, "step ");
            fmt_int(p, k);
            str(p, " mode ");
            fmt_int(p, static_cast<long>(out.mode));
            str(p, " reason ");
            fmt_int(p, static_cast<long>(out.last_reason));
            str(p, " held ");
            fmt_int(p, out.alpha_held ? 1 : 0);
            str(p, " mass ");
            fmt(p, out.mass_cmd);
            str(p, " pump ");
            fmt(p, out.pump_volume_cmd * 1e6f);
            str(p, " theta_t ");
            fmt(p, out.theta_target);
            str(p, " u_c ");
            fmt(p, out.u_c_est);
            str(p, " w_c ");
            fmt(p, out.w_c_est);
            str(p, " C_D0 ");
            fmt(p, out.C_D0_est);
            str(p, " flags ");
            fmt_int(p, static_cast<long>(out.flags));
            str(p, "\n");
            *p = 0;
            print(line);
        }
    }
    // Chapter-5 anchors on the target: limits (5.41) and the still-water best glide.
    float lo, hi;
    uq_limits(-0.3245f, lo, hi);
    if (std::fabs(lo + 0.1039f) > 5e-5f || std::fabs(hi - 0.2092f) > 5e-5f) ++r.failures;
    const GlideTarget g = polar_target(0.0f, 0.0f, vp::W_m_nominal, false, Guidance::OPTIMAL);
    if (std::fabs(g.gamma_r + 0.4060f) > 1e-3f) ++r.failures;
    // The bus: a frame through the encoder and the checked decoder.
    bus::Transmitter tx;
    bus::Receiver rx;
    bus::Tick tick;
    Inputs probe;
    if (!rx.accept(tx.nav_depth(42.0f, true), 1.0f, probe, tick) || std::fabs(probe.depth.value - 42.0f) > 0.01f) ++r.failures;
    char* p = line;
    str(p, prefix);
    str(p, "selftest steps ");
    fmt_int(p, static_cast<long>(r.steps));
    str(p, " failures ");
    fmt_int(p, r.failures);
    str(p, "\n");
    *p = 0;
    print(line);
    return r;
}

}  // namespace gg::selftest
