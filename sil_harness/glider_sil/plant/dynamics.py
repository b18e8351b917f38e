"""Vertical-plane rigid-body glider (eqs. 2.39-2.41 with the A.2.2 signs), written independently
of the firmware and of the host tools' point-mass model.

State: x, z (inertial, z down), theta (pitch), u, w (body-frame velocity relative to the water),
q (pitch rate); actuators: moving-mass position r1x and pump volume (their own dynamics in
actuators.py). With relative flow speed V_r = |(u, w)| and alpha = atan2(w, u):
    m_u u' = (C_L sin(alpha) - C_D cos(alpha)) qbar S - m_net g sin(theta) - m_w q w
    m_w w' = (-C_L cos(alpha) - C_D sin(alpha)) qbar S + m_net g cos(theta) + m_u q u
    I_q q' = C_m qbar S c [+ (m_w - m_u) u w] - m_1 g (r1x cos(theta) + r1z sin(theta))
    x' = u cos(theta) + w sin(theta) + u_c,   z' = -u sin(theta) + w cos(theta) + w_c,   theta' = q
(the printed 2.39 has -L sin(alpha); A.2.2 and the geometry give +). What the firmware's model
leaves out, the plant keeps: m_u != m_w in the translational dynamics, the pendulum moment of
the moving mass, the pump changing the net mass, rate-limited actuators, and a post-stall model. The seed's polar is for small
alpha; beyond alpha_s = C_L_max / C_L_alpha the plant's lift decays (exponentially, over 0.2 rad)
and the hull's broadside (crossflow) drag acts on the body-normal velocity w only:
Z_cf = -1/2 rho S CROSSFLOW_CD (w^2 - (V_r sin(alpha_s))^2) sign(w). Without it, lift linear at
every angle gives an unphysical 46 deg "deep stall" glide that a vehicle sinking from rest
falls into (measured); with the crossflow drag in the wind frame instead, its axial part holds
a vehicle falling flat at alpha = 70 deg (measured). Inside alpha_s the polar is the seed's.

The Munk moment (m_w - m_u) u w is off by default: the seed's C_m comes from a panel code
(USAERO), which already contains the potential-flow moment, and adding it again makes the
vehicle's pitch mode unstable (eigenvalues +0.065 +- 0.386i at the best glide, measured; without
it -0.0027 +- 0.418i, the lightly damped mode a Slocum has). Enable it (`munk_moment = true`)
for a vehicle file whose C_m excludes the potential-flow moment. The current is taken as uniform over the body; its change
with depth enters through u_c(z), w_c(z) in the kinematics (no fluid-acceleration force).
Fixed-step RK4 at the plant rate. At the surface a buoyant vehicle floats (z held at 0).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from glider_tools.vehicle import Vehicle

from .currents import CurrentField


@dataclass
class PlantState:
    t: float = 0.0
    x: float = 0.0
    z: float = 0.0
    theta: float = 0.0
    u: float = 0.0
    w: float = 0.0
    q: float = 0.0
    r1x: float = 0.0          # m, moving-mass position (actuator state)
    pump_volume: float = 0.0  # m^3 (actuator state; > 0 lighter)
    floating: bool = False
    # Horizontal motion (issue 12): position east and north, heading psi (from north, clockwise:
    # east is pi/2, the vertical plane's direction), turn rate r, rudder angle (actuator state).
    east: float = 0.0
    north: float = 0.0
    psi: float = math.pi / 2
    r: float = 0.0
    rudder: float = 0.0

    @property
    def V_r(self) -> float:
        return math.hypot(self.u, self.w)

    @property
    def alpha(self) -> float:
        return math.atan2(self.w, self.u) if self.V_r > 1e-9 else 0.0

    @property
    def gamma_r(self) -> float:
        return self.theta - self.alpha


CROSSFLOW_CD = 2.0  # broadside drag of hull and wings, referred to the wing area S


def lift_drag(v, alpha: float) -> tuple[float, float]:
    """C_L, C_D: the seed's polar inside the stall angle, decaying lift beyond."""
    a_s = v.alpha_stall
    C_L = v.C_L_alpha * alpha if abs(alpha) <= a_s else math.copysign(v.C_L_max * math.exp(-(abs(alpha) - a_s) / 0.2), alpha)
    return C_L, v.C_D0 + v.K * C_L * C_L


def crossflow_force(v, u: float, w: float) -> float:
    """Body-z force of the hull's broadside drag beyond the stall angle, N."""
    w_s2 = (u * u + w * w) * math.sin(v.alpha_stall) ** 2
    excess = w * w - w_s2
    return -0.5 * v.rho * v.S * CROSSFLOW_CD * excess * math.copysign(1.0, w) if excess > 0 else 0.0


class Plant:
    def __init__(self, v: Vehicle, current: CurrentField, munk_moment: bool = False, ballast_offset: float = 0.0,
                 trim_offset: float = 0.0):
        self.v = v
        self.current = current
        self.munk = munk_moment
        # m^3 the hull displaces beyond what the vehicle file says (a ballasting error: + is lighter
        # at every pump volume; what `glider-tools calibrate` fits as the volume offset)
        self.ballast_offset = ballast_offset
        # m: the centre of gravity sits as if the moving mass were this much further forward than
        # its actuator (and its reading, PlantState.r1x) says: a trim error (ballast placed off, a
        # mis-zeroed mass servo), + nose down. The pitch moment of eq. 2.41 sees r1x + trim_offset.
        self.trim_offset = trim_offset
        self.s = PlantState()
        self.weight_dropped_at: float | None = None  # s; once released it stays released
        # The right-hand side runs 8 times a step (RK4, 2 substeps): the vehicle's constants are
        # read once here. Each is the same product the equations form (0.5 rho, m_1 g, ...), so
        # the arithmetic, and the result, is bit for bit that of the equations as written above.
        self._horizontal = current.horizontal  # a north current or one that varies with position
        self._k = (v.C_L_alpha, v.C_L_max, v.alpha_stall, v.C_D0, v.K, v.C_m0, v.C_m_alpha, v.C_m_q,
                   0.5 * v.rho, v.S, v.chord, v.m_u, v.m_w, v.I_q, v.mm_mass * v.g, v.mm_r1z,
                   -0.5 * v.rho * v.S * CROSSFLOW_CD, math.sin(v.alpha_stall) ** 2, v.m_w - v.m_u)

    def drop_weight(self) -> None:
        if self.weight_dropped_at is None:
            self.weight_dropped_at = self.s.t

    def m_net(self, pump_volume: float) -> float:
        dropped = self.v.drop_weight_mass if self.weight_dropped_at is not None else 0.0
        return self.v.net_mass(pump_volume + self.ballast_offset) - dropped

    def _rhs(self, x, z, th, u, w, q, r1x, mg, east=0.0, north=0.0, psi=math.pi / 2):
        """The vertical plane's derivative (x, z, theta, u, w, q) and the horizontal current at
        the point, (u east, v north); mg = m_net g (N), constant over a step (the pump holds)."""
        (C_L_alpha, C_L_max, a_s, C_D0, K, C_m0, C_m_alpha, C_m_q, half_rho, S, chord, m_u, m_w, I_q, m1g, r1z,
         cf_gain, sin2_as, munk_gain) = self._k
        Vr2 = u * u + w * w
        alpha = math.atan2(w, u) if Vr2 > 1e-18 else 0.0
        qbarS = half_rho * Vr2 * S
        # lift_drag(): the seed's polar inside the stall angle, decaying lift beyond
        C_L = C_L_alpha * alpha if abs(alpha) <= a_s else math.copysign(C_L_max * math.exp(-(abs(alpha) - a_s) / 0.2), alpha)
        C_D = C_D0 + K * C_L * C_L
        C_m = C_m0 + C_m_alpha * alpha + C_m_q * q
        sa, ca = math.sin(alpha), math.cos(alpha)
        st, ct = math.sin(th), math.cos(th)
        # crossflow_force(): the hull's broadside drag beyond the stall angle
        excess = w * w - Vr2 * sin2_as
        cross = cf_gain * excess * math.copysign(1.0, w) if excess > 0 else 0.0
        du = ((C_L * sa - C_D * ca) * qbarS - mg * st - m_w * q * w) / m_u
        dw = ((-C_L * ca - C_D * sa) * qbarS + mg * ct + m_u * q * u + cross) / m_w
        moment = C_m * qbarS * chord - m1g * ((r1x + self.trim_offset) * ct + r1z * st)
        if self.munk:
            moment += munk_gain * u * w
        dq = moment / I_q
        if self._horizontal:
            u_e, v_n, w_c = self.current.at3(z, east, north)
            u_c = u_e * math.sin(psi) + v_n * math.cos(psi)  # along the heading
        else:  # the current is along the vertical plane (east) and uniform in position
            u_c, w_c = self.current.at(z)
            u_e, v_n = u_c, 0.0
        return (u * ct + w * st + u_c, -u * st + w * ct + w_c, q, du, dw, dq), (u_e, v_n)

    def step(self, dt: float) -> None:
        """RK4 over dt with the actuator states held (they move between plant steps). The
        horizontal motion rides on the vertical plane: the water-relative horizontal speed
        u cos(theta) + w sin(theta) along the heading, plus the current; the heading turns with the
        rudder (first order, turn_time r' + r = V_r rudder / turn_length) and does not change the
        vertical plane's dynamics (the seed's model has no roll or sideslip)."""
        s = self.s
        if s.floating:
            self._float(dt)
            return
        x, z, th, u, w, q = s.x, s.z, s.theta, s.u, s.w, s.q
        east, north, psi, r = s.east, s.north, s.psi, s.r
        r1x, mg = s.r1x, self.m_net(s.pump_volume) * self.v.g
        rhs, h = self._rhs, 0.5 * dt
        turning = self.v.has_rudder and (s.rudder != 0.0 or r != 0.0)
        if not turning and not self._horizontal and psi == math.pi / 2:
            # The vertical plane alone, heading east: east follows x (bit for bit), north holds.
            (a1, b1, c1, d1, e1, f1), _ = rhs(x, z, th, u, w, q, r1x, mg)
            (a2, b2, c2, d2, e2, f2), _ = rhs(x + h * a1, z + h * b1, th + h * c1, u + h * d1, w + h * e1, q + h * f1,
                                              r1x, mg)
            (a3, b3, c3, d3, e3, f3), _ = rhs(x + h * a2, z + h * b2, th + h * c2, u + h * d2, w + h * e2, q + h * f2,
                                              r1x, mg)
            (a4, b4, c4, d4, e4, f4), _ = rhs(x + dt * a3, z + dt * b3, th + dt * c3, u + dt * d3, w + dt * e3,
                                              q + dt * f3, r1x, mg)
            k = dt / 6.0
            s.east = east + k * (a1 + 2 * a2 + 2 * a3 + a4)
        else:
            (a1, b1, c1, d1, e1, f1), (ue1, vn1) = rhs(x, z, th, u, w, q, r1x, mg, east, north, psi)
            g1, p1, o1, t1 = self._horizontal_rates(u, w, th, psi, r, ue1, vn1)
            (a2, b2, c2, d2, e2, f2), (ue2, vn2) = rhs(x + h * a1, z + h * b1, th + h * c1, u + h * d1, w + h * e1,
                                                       q + h * f1, r1x, mg, east + h * g1, north + h * p1, psi + h * o1)
            g2, p2, o2, t2 = self._horizontal_rates(u + h * d1, w + h * e1, th + h * c1, psi + h * o1, r + h * t1,
                                                    ue2, vn2)
            (a3, b3, c3, d3, e3, f3), (ue3, vn3) = rhs(x + h * a2, z + h * b2, th + h * c2, u + h * d2, w + h * e2,
                                                       q + h * f2, r1x, mg, east + h * g2, north + h * p2, psi + h * o2)
            g3, p3, o3, t3 = self._horizontal_rates(u + h * d2, w + h * e2, th + h * c2, psi + h * o2, r + h * t2,
                                                    ue3, vn3)
            (a4, b4, c4, d4, e4, f4), (ue4, vn4) = rhs(x + dt * a3, z + dt * b3, th + dt * c3, u + dt * d3,
                                                       w + dt * e3, q + dt * f3, r1x, mg, east + dt * g3,
                                                       north + dt * p3, psi + dt * o3)
            g4, p4, o4, t4 = self._horizontal_rates(u + dt * d3, w + dt * e3, th + dt * c3, psi + dt * o3,
                                                    r + dt * t3, ue4, vn4)
            k = dt / 6.0
            s.east = east + k * (g1 + 2 * g2 + 2 * g3 + g4)
            s.north = north + k * (p1 + 2 * p2 + 2 * p3 + p4)
            s.psi = math.remainder(psi + k * (o1 + 2 * o2 + 2 * o3 + o4) - math.pi, 2 * math.pi) + math.pi
            s.r = r + k * (t1 + 2 * t2 + 2 * t3 + t4)
        s.x = x + k * (a1 + 2 * a2 + 2 * a3 + a4)
        s.z = z + k * (b1 + 2 * b2 + 2 * b3 + b4)
        s.theta = th + k * (c1 + 2 * c2 + 2 * c3 + c4)
        s.u = u + k * (d1 + 2 * d2 + 2 * d3 + d4)
        s.w = w + k * (e1 + 2 * e2 + 2 * e3 + e4)
        s.q = q + k * (f1 + 2 * f2 + 2 * f3 + f4)
        s.t += dt
        if s.z < 0.0 and self.m_net(s.pump_volume) <= 0.0:
            s.z, s.floating = 0.0, True  # broke the surface while buoyant: floats
            s.u = s.w = s.q = s.r = 0.0
        elif s.z < 0.0:
            s.z = 0.0

    def _horizontal_rates(self, u, w, th, psi, r, u_e, v_n):
        """(east', north', psi', r'): the water-relative horizontal speed along the heading plus the
        current, and the first-order turn."""
        v_h = u * math.cos(th) + w * math.sin(th)
        v = self.v
        dr = ((math.hypot(u, w) * self.s.rudder / v.rudder_turn_length - r) / v.rudder_turn_time) if v.has_rudder else 0.0
        return v_h * math.sin(psi) + u_e, v_h * math.cos(psi) + v_n, r, dr

    FLOAT_PITCH_TAU = 5.0  # s, how fast a floating vehicle settles to its pendulum attitude

    def _float(self, dt: float) -> None:
        """At the surface: drift with the surface current, pitch toward the attitude where the
        moving mass hangs below the centre of buoyancy (tan(theta) = -r1x / r1z), until the
        vehicle is heavy again."""
        s = self.s
        if self._horizontal:
            u_e, v_n, _ = self.current.at3(0.0, s.east, s.north)
            s.x += (u_e * math.sin(s.psi) + v_n * math.cos(s.psi)) * dt
            s.east += u_e * dt
            s.north += v_n * dt
        else:  # the surface current is east
            u_c, _ = self.current.at(0.0)
            s.x += u_c * dt
            s.east += u_c * dt
        theta_eq = math.atan2(-(s.r1x + self.trim_offset), self.v.mm_r1z)
        s.theta += (theta_eq - s.theta) * (1.0 - math.exp(-dt / self.FLOAT_PITCH_TAU))
        s.t += dt
        if self.m_net(s.pump_volume) > 0.0:
            s.floating = False  # sinks from rest
            s.u = s.w = s.q = 0.0

    def inertial_velocity(self) -> tuple[float, float]:
        """(V, gamma) over ground: gamma > 0 climbing."""
        s = self.s
        (xd, zd, *_), _ = self._rhs(s.x, s.z, s.theta, s.u, s.w, s.q, s.r1x, self.m_net(s.pump_volume) * self.v.g,
                                    s.east, s.north, s.psi)
        if s.floating:
            xd, zd = self.current.at(0.0)[0], 0.0
        return math.hypot(xd, zd), math.atan2(-zd, xd)

    def ground_velocity(self) -> tuple[float, float]:
        """(east', north') over ground, m/s."""
        s = self.s
        if s.floating:
            u_e, v_n, _ = self.current.at3(0.0, s.east, s.north)
            return u_e, v_n
        _, (u_e, v_n) = self._rhs(s.x, s.z, s.theta, s.u, s.w, s.q, s.r1x, self.m_net(s.pump_volume) * self.v.g,
                                  s.east, s.north, s.psi)
        de, dn, _, _ = self._horizontal_rates(s.u, s.w, s.theta, s.psi, s.r, u_e, v_n)
        return de, dn
