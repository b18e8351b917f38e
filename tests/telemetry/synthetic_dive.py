"""A synthetic recorded dive (TRUTH, GUIDANCE, CAN0 events), written as an LCM event log; the
values it says are named here, so a test compares what a tool reads with what was written."""
import math

import lcm
from gg_lcm import can_batch_t, can_frame_t, guidance_state_t, plant_truth_t

MODE_SEQ = [(0.0, 1), (5.0, 2), (60.0, 3), (90.0, 4)]  # (t, mode)
X_C_D0 = 0.0616  # the identified drag the log says: the Slocum file's 0.056, +10 %
X_K_FRACTION, X_LIFT_SCALE = -0.12, 0.93  # the polar shape flown the log says: K -12 %, C_L_alpha -7 %


def mode_at(t):
    return [m for t0, m in MODE_SEQ if t >= t0][-1]


def write_dive(path, steps=1200, dt=0.1):
    from glider_tools.can_codec import Encoder
    from glider_tools.vehicle import DEFAULT_VEHICLE, load_vehicle
    k_file = load_vehicle(DEFAULT_VEHICLE).K
    enc = Encoder()
    log = lcm.EventLog(str(path), "w", overwrite=True)
    for k in range(steps):
        t = k * dt
        us = int(round(t * 1e6))
        tr = plant_truth_t()
        tr.sim_time, tr.step = t, k
        tr.s_depth = min(0.14 * t, 8.0)
        tr.s_x = tr.s_east = 0.3 * t  # the vertical plane flies east (as the SIL's recorder writes it)
        tr.s_psi = math.pi / 2
        tr.s_theta, tr.s_q, tr.s_alpha = -0.3245, 0.0, 0.0814
        tr.s_V, tr.s_gamma, tr.s_V_r, tr.s_gamma_r = 0.356, -0.406, 0.356, -0.406
        tr.s_u_c, tr.s_w_c, tr.s_mass_position, tr.s_pump_volume, tr.s_m_net = -0.2, 0.0, 0.0266, -2.434e-4, 0.25
        log.write_event(us, "TRUTH", tr.encode())
        g = guidance_state_t()
        g.sim_time, g.step, g.mode = t, k, mode_at(t)
        g.m_depth, g.m_pitch, g.x_theta_target = tr.s_depth, -0.3245, -0.3245
        g.x_u_c, g.x_w_c, g.m_mass_position, g.m_pump_volume = -0.19, 0.0, 0.0266, -2.434e-4
        g.x_C_D0, g.x_ballast = X_C_D0, 12e-6
        g.x_K, g.x_lift_scale = k_file * (1.0 + X_K_FRACTION), X_LIFT_SCALE
        g.x_alpha_sigma, g.x_mass_trim = 0.004, -1.5e-3
        log.write_event(us, "GUIDANCE", g.encode())
        fid, data = enc.encode("NAV_DEPTH", {"depth": tr.s_depth, "valid": 1})
        c = can_frame_t()
        c.utime, c.sender, c.id, c.dlc, c.data = us, 1, fid, 8, data
        b = can_batch_t()
        b.utime, b.sender, b.n_frames, b.frames = us, 1, 1, [c]
        log.write_event(us, "CAN0", b.encode())
    log.write_event(int(steps * dt * 1e6), "SOMETHING_ELSE", b"\x01\x02\x03")
    log.close()
    return path

