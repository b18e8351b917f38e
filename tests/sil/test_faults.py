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


def test_a_jammed_moving_mass_is_detected_within_seconds(firmware, tmp_path):
    """Was: never detected; the glider flew stalled and tail-first for about 420 s (|alpha| to
    3.0 rad) and then reported COMPLETE. A mass jammed at 200 s sits where the glide wants it; the
    jam shows when the pull-up first moves the command away (measured: 3.2 s after), and the abort
    rises on buoyancy to the surface (still tail-first: the mass is stuck forward)."""
    r = fly(tmp_path, [Fault("jam", actuator="mass", from_step=2000)])
    assert abort_reason(r) == ["moving mass jammed"]
    t_abort = next(e["t"] for e in r.transitions if e["to"] == "ABORT")
    assert pullup_t(r) < t_abort < pullup_t(r) + 5.0
    assert r.faults.get("jam:mass", 0) > 0 and r.surfaced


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


def test_a_normal_mission_keeps_its_drop_weight(firmware, tmp_path):
    r = fly(tmp_path)
    assert r.weight_dropped_at is None and r.surfaced and not r.aborted
