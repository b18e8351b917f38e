"""Issue 11's sensor and actuator faults, flown in the SIL: each reproduction failed on the main
of 2026-12-16 (measured there, quoted per test) and must not now."""
import dataclasses

import pytest

from glider_sil.faults import Fault
from glider_sil.runner import run
from glider_sil.scenario import load_scenario


def fly(tmp_path, faults=(), **kw):
    sc = dataclasses.replace(load_scenario("default.toml"), faults=list(faults), **kw)
    return run(sc, tmp_path)


def depth_at(r, mode):
    i = r.trace.mode.index(mode)
    return r.trace.z[i]


def abort_reason(r):
    return [e["reason"] for e in r.transitions if e["to"] == "ABORT"]


def test_a_depth_spike_does_not_fire_the_pull_up(firmware, tmp_path):
    """Was: a +50 m spike at step 3000 (about 55 m deep) fired the pull-up at 55.8 m."""
    r = fly(tmp_path, [Fault("spike", sensor="depth", at_step=3000, value=50.0)])
    assert r.faults == {"spike:depth": 1}
    assert depth_at(r, "PULLUP") == pytest.approx(100.0, abs=0.5) and not r.aborted and r.surfaced


def test_depth_noise_of_a_metre_does_not_fire_the_pull_up_early(firmware, tmp_path):
    """Was: depth_sigma = 1 m alone fired it at 98 m (one noisy sample is trusted)."""
    sc = load_scenario("default.toml")
    r = fly(tmp_path, sensors=dataclasses.replace(sc.sensors, depth_sigma=1.0))
    assert depth_at(r, "PULLUP") == pytest.approx(100.0, abs=0.6) and not r.aborted and r.surfaced


def test_a_frozen_depth_is_detected_and_the_mission_aborts_to_the_surface(firmware, tmp_path):
    """Was: a depth stuck for 100 s went undetected and the 14 m jump was accepted on its return."""
    r = fly(tmp_path, [Fault("stuck", sensor="depth", from_step=2000, to_step=3000)])
    assert abort_reason(r) == ["depth implausible"]
    t_abort = next(e["t"] for e in r.transitions if e["to"] == "ABORT")
    assert 200.0 + 20.0 < t_abort < 200.0 + 40.0   # frozen_time 20 s, then hold_time 10 s
    assert r.surfaced


def pullup_t(r):
    return next(e["t"] for e in r.transitions if e["to"] == "PULLUP")


def test_a_jammed_moving_mass_is_detected_within_seconds_and_rises_slowly_without_a_stall(firmware, tmp_path):
    """Was: never detected; the glider flew stalled and tail-first for about 420 s (|alpha| to
    3.0 rad) and then reported COMPLETE. Then: detected, but the abort rose on full buoyancy,
    tail-first at 0.43 m/s (|alpha| 158 deg at speed: the mass is stuck forward and the pump does
    not pitch this vehicle). A mass jammed at 200 s sits where the glide wants it; the jam shows
    when the pull-up first moves the command away (measured: 3.2 s after). Now the abort's pump
    servo rises at jam_rise_rate (0.05 m/s): no 60 s stretch of the rise goes faster than 0.1 m/s
    (twice that, for the servo's overshoot), nothing at speed stalls, and it surfaces, the drop
    weight kept."""
    r = fly(tmp_path, [Fault("jam", actuator="mass", from_step=2000)])
    assert abort_reason(r) == ["moving mass jammed"]
    t_abort = next(e["t"] for e in r.transitions if e["to"] == "ABORT")
    assert pullup_t(r) < t_abort < pullup_t(r) + 5.0
    assert r.faults.get("jam:mass", 0) > 0 and r.surfaced and not r.stalled
    assert r.weight_dropped_at is None
    k0, k60 = r.trace.t.index(next(t for t in r.trace.t if t >= t_abort)), int(60.0 / (r.trace.t[1] - r.trace.t[0]))
    z = r.trace.z[k0:]
    fastest = max((z[i] - z[i + k60]) / 60.0 for i in range(len(z) - k60) if z[i + k60] > 1.0)
    assert fastest < 0.10, f"rose at {fastest:.3f} m/s over 60 s"


def test_a_jammed_pump_is_detected_and_the_drop_weight_brings_it_up(firmware, tmp_path):
    """Was: the pump jam aborted only as a climb that makes no way (60 s later), sinking (to
    177 m). Then: the jam named within seconds of the first pump command it cannot follow (the
    pull-up's), and the drop weight released after one climb_check_period without 1 m of rise,
    sinking nose up and tail first meanwhile (|alpha| to 180 deg at speed, the fault campaign's
    pump_jam_glide). Now a pump jammed heavy releases the drop weight in the step it is named
    (0.5 kg, vehicles/slocum.toml, against the pump's 0.31 kg of heavy authority): the vehicle
    turns nose up into a climb without a stall and surfaces."""
    r = fly(tmp_path, [Fault("jam", actuator="pump", from_step=5000)])   # heavy, at 500 s: before the pull-up
    assert abort_reason(r) == ["pump jammed"]
    t_abort = next(e["t"] for e in r.transitions if e["to"] == "ABORT")
    assert pullup_t(r) < t_abort < pullup_t(r) + 5.0
    assert r.weight_dropped_at is not None and t_abort <= r.weight_dropped_at < t_abort + 0.25  # within 2 steps
    assert r.surfaced and r.ended == "mission over" and not r.stalled
    assert max(r.trace.z) < 102.0   # it turns within 2 m of the target (measured 100.8 m; was 117.9 m)


@pytest.fixture(scope="module")
def clean(firmware, tmp_path_factory):
    """The default mission without a fault (flown once for the tests that compare with it)."""
    return fly(tmp_path_factory.mktemp("clean"))


def test_a_normal_mission_keeps_its_drop_weight(clean):
    assert clean.weight_dropped_at is None and clean.surfaced and not clean.aborted


@pytest.mark.parametrize("bias_cc", [30.0, -30.0])
def test_a_pump_reading_off_zero_is_learned_not_taken_for_a_jam(clean, tmp_path, bias_cc):
    """Was (main of 2026-12-16): a pump feedback 30 cc above the true volume (sensors.pump_bias,
    the servo following the command) was named a jam 2 s in and aborted; with the jam check off,
    the DIVE handler held the pump at its reading each step and ran it to full buoyancy in 8 s.
    Now the steady offset is learned once feedback and command hold still (JamMonitor), the
    volume the guidance uses is the feedback less it, and the mission flies as without the bias.
    Measured: 106.9 m (99.8 % of the achievable optimum) with +30 cc, against 106.9 m without.
    Tolerance: 1 % of the unbiased range (the offset is learned with one sample's noise, 0.1 cc)."""
    sc = load_scenario("default.toml")
    r = fly(tmp_path, sensors=dataclasses.replace(sc.sensors, pump_bias=bias_cc * 1e-6))
    assert not r.aborted and r.surfaced and not r.stalled and r.ended == "mission over"
    assert r.range_m == pytest.approx(clean.range_m, rel=0.01)
    # No runaway: the first command is the biased reading (nothing can tell it from the truth at
    # t = 0), so the pump is off by the bias until the offset is learned; after 30 s it stays
    # within 1 cc of where it is without the bias, up to the pull-up.
    k30, k_pullup = int(30.0 / sc.dt), clean.trace.mode.index("PULLUP")
    off = [abs(a - b) for a, b in zip(r.trace.pump[:k_pullup], clean.trace.pump[:k_pullup])]
    assert max(off) <= abs(bias_cc) * 1e-6 + 1e-6 and max(off[k30:]) <= 1e-6


def test_a_pump_reading_beyond_the_learnable_offset_is_still_a_jam(firmware, tmp_path):
    """60 cc off, beyond pump_offset_max (40 cc): the pump is not where it is told and the
    mission aborts as jammed 2.5 s in, at the surface, and floats there (it never dives on a
    pump it cannot trust). Measured: the abort, seen as jammed heavy, also drops the weight, and
    the vehicle rising light nose-down reaches |alpha| 33 deg within 0.6 m of the surface (open:
    issue 11's note)."""
    sc = load_scenario("default.toml")
    r = fly(tmp_path, sensors=dataclasses.replace(sc.sensors, pump_bias=60e-6))
    assert abort_reason(r) == ["pump jammed"] and r.ended == "mission over"
    assert max(r.trace.z) < 1.0 and r.command_audit["non_finite"] == r.command_audit["out_of_limits"] == 0


def test_a_firmware_restarted_under_water_surfaces_and_never_resumes_blind(firmware, tmp_path):
    """A reset at 300 s, 55 m deep (the firmware process killed and started again): it comes back
    with nothing of the mission and, deeper than restart_depth without a GPS fix, surfaces at
    once (before: INIT went to DIVE on the first step whatever the depth). Every frame the plant
    sent is counted by one of the two processes (measured 17231 of 17231)."""
    from glider_sil import report
    from glider_sil.campaign.faults import frames_add_up
    r = fly(tmp_path, [Fault("restart", at_step=3000)])
    assert r.firmware_restarts == 1 and r.faults == {"restart:firmware": 1}
    after = [e for e in r.transitions if e["t"] >= 300.0]
    assert [(e["from"], e["to"], e["reason"]) for e in after] == [("INIT", "ABORT", "restarted under water")]
    assert after[0]["t"] == pytest.approx(300.0, abs=0.05)
    assert r.surfaced and not r.stalled and r.ended == "mission over"
    ok, text = frames_add_up(report.summary(r))
    assert ok, text
    log = (tmp_path / "firmware.log").read_text()
    assert log.count("glider_fw: on lcm:CAN0") == 2  # both processes' logs kept


def test_a_depth_sensor_drifting_deep_is_zeroed_at_the_surface(firmware, tmp_path):
    """Depth drifting +5 mm/s from 300 s on (4 m by the surface): before, the climb never saw the
    surface and aborted there (climb makes no way, 1191 s). Now the GPS fixes at the surface
    give the sensor's zero (SurfaceDepthZero) and the mission completes (measured: 1087.9 s)."""
    r = fly(tmp_path, [Fault("drift", sensor="depth", from_step=3000, value=0.005)])
    assert not r.aborted and r.surfaced and not r.stalled
    assert [e["to"] for e in r.transitions][-2:] == ["SURFACE", "COMPLETE"]
