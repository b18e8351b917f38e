// glider_fw: the firmware core in the SIL. Joins a CAN bus, runs one guidance step per SIM_TICK
// (lockstep, all timeouts in sim time) or every dt of wall time (--realtime), and publishes its
// guidance state on LCM.
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include <lcm/lcm-cpp.hpp>

#include "can_port.hpp"
#include "gg_lcm/guidance_state_t.hpp"
#include "glider.h"
#include "lockstep.hpp"

namespace {

volatile std::sig_atomic_t stop = 0;
void on_signal(int) { stop = 1; }

std::chrono::steady_clock::time_point t_start;
std::uint32_t cost(bool start) {
    if (start) { t_start = std::chrono::steady_clock::now(); return 0; }
    return static_cast<std::uint32_t>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t_start).count());
}

// Test hook of the host build only (never in the flight image): GLIDER_FW_TEST_FAULT=abort:N makes
// the process abort() when step N arrives, hang:N makes it stop answering from step N on, so the
// SIL's crash and hang handling is tested against the real binary.
struct TestFault {
    enum Kind { NONE, ABORT, HANG } kind = NONE;
    std::uint32_t step = 0;
};
TestFault test_fault_from_env() {
    TestFault f;
    const char* s = std::getenv("GLIDER_FW_TEST_FAULT");
    if (s == nullptr) return f;
    const std::string v = s;
    const auto colon = v.find(':');
    if (colon == std::string::npos) return f;
    const std::string kind = v.substr(0, colon);
    f.step = static_cast<std::uint32_t>(std::strtoul(v.c_str() + colon + 1, nullptr, 10));
    f.kind = kind == "abort" ? TestFault::ABORT : kind == "hang" ? TestFault::HANG : TestFault::NONE;
    if (f.kind != TestFault::NONE)
        std::fprintf(stderr, "glider_fw: test fault %s at step %u\n", kind.c_str(), static_cast<unsigned>(f.step));
    return f;
}

void usage() {
    std::fprintf(stderr,
                 "usage: glider_fw [--can lcm:CAN0|socketcan:vcan0] [--lcm-url URL] [--telemetry CHANNEL]\n"
                 "                 [--target-depth M] [--dives N] [--guidance optimal|ldmax] [--yo]\n"
                 "                 [--idle-exit S] [--realtime] [--node-id N]\n"
                 "                 [--waypoint EAST,NORTH]... [--capture-radius M] [--depth-min M] [--yos N]\n"
                 "                 [--identify-polar]\n"
                 "                 [--steering crab|straight]\n"
                 "                 [--prior-drag FRACTION] [--prior-drag-sigma FRACTION]\n");
}

bool number(const char* s, double& out) {
    char* end = nullptr;
    out = std::strtod(s, &end);
    return end != s && *end == 0 && std::isfinite(out);
}

// "EAST,NORTH" in metres from the mission origin.
bool waypoint(const char* s, gg::Waypoint& w) {
    char* end = nullptr;
    const double e = std::strtod(s, &end);
    if (end == s || *end != ',') return false;
    const char* rest = end + 1;
    const double n = std::strtod(rest, &end);
    if (end == rest || *end != 0 || !std::isfinite(e) || !std::isfinite(n)) return false;
    w.east = static_cast<float>(e);
    w.north = static_cast<float>(n);
    return true;
}

void publish_state(lcm::LCM& lcm, const std::string& channel, const gg::Lockstep& ls, std::int32_t step) {
    const gg::Outputs& o = ls.outputs();
    const gg::Inputs& i = ls.inputs();
    const gg::bus::RxStats& rx = ls.rx_stats();
    gg_lcm::guidance_state_t m{};
    m.utime = static_cast<std::int64_t>(static_cast<double>(i.t) * 1e6);  // sim time: reproducible logs
    m.sim_time = i.t;
    m.step = step;
    m.mode = static_cast<std::int8_t>(o.mode);
    m.last_reason = static_cast<std::int8_t>(o.last_reason);
    m.transitions = static_cast<std::int16_t>(o.transitions);
    m.dive_index = static_cast<std::int8_t>(o.dive_index);
    m.flags = o.flags;
    m.m_depth = i.depth.value;
    m.m_pitch = i.pitch.value;
    m.m_pitch_rate = i.pitch_rate.value;
    m.m_mass_position = i.mass_position.value;
    m.m_pump_volume = i.pump_volume.value;
    m.c_mass_position = o.mass_cmd;
    m.c_pump_volume = o.pump_volume_cmd;
    m.x_C_L_target = o.C_L_target;
    m.x_alpha_target = o.alpha_target;
    m.x_theta_target = o.theta_target;
    m.x_gamma_target = o.gamma_target;
    m.x_V_target = o.V_target;
    m.x_U_q = o.U_q;
    m.x_alpha = o.alpha_est;
    m.x_alpha_held = o.alpha_held;
    m.x_V_r = o.V_r_est;
    m.x_C_D0 = o.C_D0_est;
    m.x_C_D0_sigma = o.C_D0_sigma;
    m.x_K = o.K_est;
    m.x_lift_scale = o.lift_scale_est;
    m.x_alpha_sigma = o.alpha_sigma;
    m.x_ballast = o.ballast_est;
    m.x_ballast_sigma = o.ballast_sigma;
    m.x_u_c = o.u_c_est;
    m.x_w_c = o.w_c_est;
    m.x_u_c_sigma = o.u_c_sigma;
    m.x_w_c_sigma = o.w_c_sigma;
    m.x_step_cost_ns = static_cast<std::int32_t>(ls.last_cost_ns());
    m.rx_ok = static_cast<std::int32_t>(rx.ok);
    m.rx_bad_crc = static_cast<std::int32_t>(rx.bad_crc);
    m.rx_repeat = static_cast<std::int32_t>(rx.repeat);
    m.rx_gap = static_cast<std::int32_t>(rx.gap);
    m.rx_unknown = static_cast<std::int32_t>(rx.unknown_id);
    m.rx_bad_length = static_cast<std::int32_t>(rx.bad_length);
    m.rx_out_of_sequence = static_cast<std::int32_t>(rx.out_of_sequence);
    m.navigating = o.navigating;
    m.x_waypoint = static_cast<std::int8_t>(o.waypoint);
    m.x_waypoints_reached = static_cast<std::int8_t>(o.waypoints_reached);
    m.m_heading = i.heading.value;
    m.c_rudder = o.rudder_cmd;
    m.x_heading_target = o.heading_target;
    m.x_cross_track = o.cross_track;
    m.x_wp_distance = o.wp_distance;
    m.x_east = o.east_est;
    m.x_north = o.north_est;
    m.x_dac_east = o.dac_east;
    m.x_dac_north = o.dac_north;
    m.x_mass_trim = o.mass_trim_est;
    m.x_mass_trim_flown = o.mass_trim_flown;
    lcm.publish(channel, &m);
}

// Prints the mode transitions logged since the last call (stderr: the SIL keeps it as firmware.log).
void print_transitions(const gg::Lockstep& ls, int& printed) {
    const gg::TransitionLog& log = ls.loop().log();
    if (log.count() - printed > gg::TransitionLog::capacity) printed = log.count() - gg::TransitionLog::capacity;
    for (; printed < log.count(); ++printed) {
        const gg::Transition& e = log.at(printed);
        std::fprintf(stderr, "glider_fw: t = %.1f s: %s -> %s (%s)\n", static_cast<double>(e.t), gg::mode_name(e.from),
                     gg::mode_name(e.to), gg::reason_name(e.reason));
    }
}

void report_upload(const gg::Lockstep& ls) {
    const gg::Config& c = ls.config();
    if (ls.mission().state() == gg::bus::MissionLoader::State::ACCEPTED)
        std::fprintf(stderr, "glider_fw: mission uploaded: target %.2f m, %d dive(s), %s guidance, %d waypoint(s)\n",
                     static_cast<double>(c.target_depth), c.dives, c.guidance == gg::Guidance::OPTIMAL ? "optimal" : "ldmax",
                     c.nav.count);
    else
        std::fprintf(stderr, "glider_fw: mission upload refused: %s\n", gg::refusal_text(ls.mission().ack().reason));
}

}  // namespace

int main(int argc, char** argv) {
    std::string can = "lcm:CAN0", url, telemetry = "GUIDANCE";
    gg::Config cfg;
    double idle_exit = 30.0;
    double node_id = 2;
    bool realtime = false;
    for (int k = 1; k < argc; ++k) {
        const std::string a = argv[k];
        const bool has = k + 1 < argc;
        double v = 0.0;
        if (a == "--can" && has) can = argv[++k];
        else if (a == "--lcm-url" && has) url = argv[++k];
        else if (a == "--telemetry" && has) telemetry = argv[++k];
        else if (a == "--target-depth" && has && number(argv[k + 1], v) && v > 0) { cfg.target_depth = static_cast<float>(v); ++k; }
        else if (a == "--dives" && has && number(argv[k + 1], v) && v >= 1) { cfg.dives = static_cast<int>(v); ++k; }
        else if (a == "--guidance" && has) {
            const std::string g = argv[++k];
            if (g == "optimal") cfg.guidance = gg::Guidance::OPTIMAL;
            else if (g == "ldmax") cfg.guidance = gg::Guidance::LDMAX;
            else { std::fprintf(stderr, "glider_fw: unknown guidance '%s'\n", g.c_str()); return 2; }
        } else if (a == "--yo") cfg.surface_between_dives = false;
        else if (a == "--identify-polar") cfg.identify_polar = true;
        else if (a == "--waypoint" && has) {
            gg::Waypoint w;
            if (cfg.nav.count >= gg::NavConfig::max_waypoints || !waypoint(argv[++k], w)) {
                std::fprintf(stderr, "glider_fw: --waypoint EAST,NORTH (metres, at most %d), got '%s'\n",
                             gg::NavConfig::max_waypoints, argv[k]);
                return 2;
            }
            cfg.nav.waypoints[cfg.nav.count++] = w;
        } else if (a == "--capture-radius" && has && number(argv[k + 1], v) && v > 0) { cfg.nav.capture_radius = static_cast<float>(v); ++k; }
        else if (a == "--depth-min" && has && number(argv[k + 1], v) && v > 0) { cfg.depth_min = static_cast<float>(v); ++k; }
        else if (a == "--steering" && has) {
            const std::string g = argv[++k];
            if (g == "crab") cfg.nav.straight = false;
            else if (g == "straight") cfg.nav.straight = true;
            else { std::fprintf(stderr, "glider_fw: unknown steering '%s' (crab or straight)\n", g.c_str()); return 2; }
        } else if (a == "--yos" && has && number(argv[k + 1], v) && v >= 1) { cfg.yos_per_surfacing = static_cast<int>(v); ++k; }
        else if (a == "--prior-drag" && has && number(argv[k + 1], v)) { cfg.priors.drag = static_cast<float>(v); ++k; }
        else if (a == "--prior-drag-sigma" && has && number(argv[k + 1], v)) { cfg.priors.drag_sigma = static_cast<float>(v); ++k; }
        else if (a == "--idle-exit" && has && number(argv[k + 1], v) && v > 0) { idle_exit = v; ++k; }
        else if (a == "--realtime") realtime = true;
        else if (a == "--node-id" && has && number(argv[k + 1], node_id)) ++k;
        else if (a == "--help" || a == "-h") { usage(); return 0; }
        else { std::fprintf(stderr, "glider_fw: bad argument '%s'\n", a.c_str()); usage(); return 2; }
    }
    const gg::Refusal refusal = gg::check_mission(cfg);
    if (refusal != gg::Refusal::ACCEPTED) {
        std::fprintf(stderr, "glider_fw: mission refused: %s\n", gg::refusal_text(refusal));
        return 2;
    }
    std::string error;
    auto port = gg::host::open_can_port(can, url, static_cast<std::int64_t>(node_id), error);
    if (!port) { std::fprintf(stderr, "glider_fw: %s\n", error.c_str()); return 2; }
    lcm::LCM telemetry_lcm(url);
    if (!telemetry_lcm.good()) { std::fprintf(stderr, "glider_fw: cannot open LCM for telemetry\n"); return 2; }
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);

    gg::Lockstep ls(cfg, cost);
    gg::bus::CanFrame in, out[gg::Lockstep::max_out];
    auto last_frame = std::chrono::steady_clock::now();
    auto next_rt = last_frame;
    std::uint32_t rt_step = 0;
    int transitions_printed = 0;
    gg::bus::Transmitter rt_tick;  // real time: the firmware clocks itself with local ticks
    const TestFault test_fault = test_fault_from_env();
    std::fprintf(stderr, "glider_fw: on %s, %s, target %.1f m, %d dive(s), %s guidance\n", can.c_str(),
                 realtime ? "real time" : "lockstep", static_cast<double>(cfg.target_depth), cfg.dives,
                 cfg.guidance == gg::Guidance::OPTIMAL ? "optimal" : "ldmax");
    while (!stop) {
        if (realtime && std::chrono::steady_clock::now() >= next_rt) {
            next_rt += std::chrono::milliseconds(static_cast<int>(cfg.dt * 1000.0f));
            const auto sim_ms = static_cast<std::uint32_t>(std::lround(static_cast<double>(rt_step) * cfg.dt * 1000.0));
            const gg::bus::CanFrame tick = rt_tick.sim_tick(sim_ms, static_cast<std::uint16_t>(rt_step));
            ++rt_step;
            const int n = ls.on_frame(tick, out);
            port->send_batch(out, n);
            if (n > 0) publish_state(telemetry_lcm, telemetry, ls, static_cast<std::int32_t>(ls.steps()));
            print_transitions(ls, transitions_printed);
        }
        if (!port->receive(in, realtime ? 5 : 100)) {
            const double idle = std::chrono::duration<double>(std::chrono::steady_clock::now() - last_frame).count();
            if (!realtime && idle > idle_exit) {
                std::fprintf(stderr, "glider_fw: no frame for %.0f s, exiting\n", idle);
                break;
            }
            continue;
        }
        last_frame = std::chrono::steady_clock::now();
        if (realtime && in.id == GLIDER_SIM_TICK_FRAME_ID) continue;  // we own the clock
        const int n = ls.on_frame(in, out);
        if (n == 0) continue;
        if (gg::bus::is_mission_frame(in.id)) {  // the answer to an upload: no step ran
            report_upload(ls);
            port->send_batch(out, n);
            continue;
        }
        if (test_fault.kind != TestFault::NONE && ls.steps() > test_fault.step) {
            std::fflush(stderr);
            if (test_fault.kind == TestFault::ABORT) std::abort();
            while (!stop) std::this_thread::sleep_for(std::chrono::milliseconds(50));  // hang: never answer
            break;
        }
        publish_state(telemetry_lcm, telemetry, ls, static_cast<std::int32_t>(ls.steps()));
        port->set_time_us(static_cast<std::int64_t>(static_cast<double>(ls.inputs().t) * 1e6));
        port->send_batch(out, n);  // one batch, STEP_DONE last
        print_transitions(ls, transitions_printed);
    }
    const gg::bus::RxStats& rx = ls.rx_stats();
    std::fprintf(stderr, "glider_fw: %u steps, rx ok %u, bad crc %u, repeat %u, gap %u, out of sequence %u, unknown %u, "
                 "malformed datagrams %llu, ticks answered again %u\n", ls.steps(), rx.ok, rx.bad_crc, rx.repeat, rx.gap,
                 rx.out_of_sequence, rx.unknown_id, static_cast<unsigned long long>(port->malformed()), ls.retransmits());
    return 0;
}
