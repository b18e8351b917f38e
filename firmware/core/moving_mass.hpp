// Moving-mass pitch control of section 5.3: U_q <-> mass position, limits (5.41), and the
// servo command with travel and rate limits.
#pragma once

namespace gg {

float uq_from_mass(float r1x, float theta);   // U_q = -m_1 g (r1x cos + r1z sin) / I_q
float mass_from_uq(float U_q, float theta);   // its inverse at pitch theta
// The steady glide's aerodynamic moment arm, m: eq. 2.41's C_m qbar S c over the mass's weight
// m_1 g (q = 0), which the mass balances: r1x cos(theta) + r1z sin(theta) = moment_arm (seed 5.3).
float moment_arm(float alpha, float V_r);
// Reachable U_q at theta (5.41); trim (m): the mass commands are moved by it (GuidanceLoop::
// mass_trim), so the travel the model sees is [r1x_min + trim, r1x_max + trim].
void uq_limits(float theta, float& lo, float& hi, float trim = 0.0f);

// Moves the commanded position toward a target at no more than the servo speed, inside travel.
class MassCommand {
public:
    explicit MassCommand(float initial = 0.0f) : cmd_(initial) {}
    float step(float target, float dt);
    float value() const { return cmd_; }
    void reset(float value) { cmd_ = value; }
private:
    float cmd_;
};

}  // namespace gg
