"""Processor in the loop: the Cortex-M flight image (gg_fw.elf) under QEMU flies the SIL plant
over SLCAN on its UART (python-can `slcan` on a loopback socket), and agrees with the host build.

Measured here: the whole default mission in PIL gives 106.88076 m / 538.179 s against the host
SIL's 106.88088 m / 538.179 s (0.12 mm apart: the same source in single precision on two
compilers), at about 25-40x real time.
"""
import dataclasses

import pytest

from glider_sil.navigation_metrics import nav_summary
from glider_sil.runner import run
from glider_sil.scenario import load_scenario
from glider_tools.can_codec import load_db


def test_pil_flies_the_same_glide_as_the_host_build(firmware, flight_image, tmp_path):
    sc = load_scenario("default.toml")
    host = run(sc, tmp_path / "host", max_steps=1500)
    pil = run(sc, tmp_path / "pil", target="qemu", max_steps=1500)
    assert [m["mode"] for m in pil.mode_changes] == [m["mode"] for m in host.mode_changes]
    # The same frames reach the plant. Under load a step's answer can come late and the plant asks
    # again: the firmware repeats its answer, and the repeated GUIDANCE_STATUS and GUIDANCE_EST
    # (frames without a counter) count as ok twice (7502 against 7500 in a run beside a CI job).
    extra = 2 * (pil.plant_rx["retransmits"] + host.plant_rx["retransmits"])
    assert abs(pil.plant_rx["ok"] - host.plant_rx["ok"]) <= extra and pil.plant_rx["bad_crc"] == 0
    # Under QEMU the transitions come from GUIDANCE_EVENT frames, on the host from GUIDANCE telemetry
    assert [{k: e[k] for k in ("from", "to", "reason")} for e in pil.transitions] == \
        [{k: e[k] for k in ("from", "to", "reason")} for e in host.transitions]
    assert [e["t"] for e in pil.transitions] == [e["t"] for e in host.transitions]
    # 150 s of closed loop: float32 on two compilers, through a stable loop
    assert len(pil.trace.z) == len(host.trace.z) == 1500
    assert max(abs(a - b) for a, b in zip(pil.trace.z, host.trace.z)) < 1e-3          # m
    assert max(abs(a - b) for a, b in zip(pil.trace.theta, host.trace.theta)) < 1e-4  # rad
    assert (tmp_path / "pil" / "run.lcmlog").stat().st_size > 0 and (tmp_path / "pil" / "can.log").exists()


@pytest.mark.slow
def test_pil_whole_default_mission(firmware, flight_image, tmp_path):
    sc = load_scenario("default.toml")
    pil = run(sc, tmp_path / "pil", target="qemu")
    host = run(sc, tmp_path / "host")
    assert [m["mode"] for m in pil.mode_changes] == ["DIVE", "GLIDE_DOWN", "PULLUP", "GLIDE_UP", "SURFACE", "COMPLETE"]
    assert pil.range_m == pytest.approx(host.range_m, abs=0.01)   # measured 0.12 mm apart
    assert pil.time_s == pytest.approx(host.time_s, abs=0.1)
    assert pil.surfaced and not pil.stalled and not pil.aborted


def _same_flight(pil, host, tol_m: float, tol_s: float = 0.0):
    """The same modes with the same reasons, at times within tol_s (the same source in single
    precision on two compilers: a surfacing's depth crossing came one step apart, 4119.0 against
    4119.1 s, in the 3-waypoint mission), and positions within tol_m all along."""
    assert [m["mode"] for m in pil.mode_changes] == [m["mode"] for m in host.mode_changes]
    assert [{k: e[k] for k in ("from", "to", "reason")} for e in pil.transitions] == \
        [{k: e[k] for k in ("from", "to", "reason")} for e in host.transitions]
    late = max(abs(a["t"] - b["t"]) for a, b in zip(pil.transitions, host.transitions))
    assert late <= tol_s + 1e-6, f"a transition {late:.1f} s apart"
    assert abs(len(pil.trace.z) - len(host.trace.z)) <= round(tol_s / 0.1)
    gaps = {}
    for k in ("z", "east", "north"):
        gaps[k] = max(abs(a - b) for a, b in zip(getattr(pil.trace, k), getattr(host.trace, k)))
        assert gaps[k] < tol_m, f"{k} departs by {gaps[k]:.3g} m"
    return gaps


def test_pil_flies_an_uploaded_waypoint_mission_as_the_host_build_does(firmware, flight_image, tmp_path):
    """The flight image is given waypoint_short's mission over the bus (it has no waypoints of its
    own): 300 s with the rudder, the leg and the yo band. Measured: positions 0.2 mm apart."""
    sc = load_scenario("waypoint_short.toml")
    host = run(sc, tmp_path / "host", max_steps=3000)
    pil = run(sc, tmp_path / "pil", target="qemu", max_steps=3000)
    _same_flight(pil, host, 0.01)
    rudder = f" {load_db().get_message_by_name('CMD_RUDDER').frame_id:03X}#"  # candump: the image steers
    assert rudder in (tmp_path / "pil" / "can.log").read_text()


def _noise_off(sc):
    """The scenario with every sensor's noise off (biases, rates and the mission kept)."""
    sc.sensors = dataclasses.replace(sc.sensors, depth_sigma=0.0, pitch_sigma=0.0, pitch_rate_sigma=0.0, flow_sigma=0.0,
                                     gps_sigma=0.0, actuator_sigma=0.0, heading_sigma=0.0)
    return sc


@pytest.mark.slow
def test_pil_flies_the_three_waypoint_mission_as_the_host_build_does(firmware, flight_image, tmp_path):
    """Issue 12's must-show: the 3-waypoint mission across the cross-current, flown whole (13,100 s)
    by the Cortex-M image from its uploaded frames, matches the host build: the same 45 transitions
    with the same reasons, the same waypoints, positions within 1 m. Measured: 0.66 m in depth,
    0.38 m east, 0.45 m north, transitions 0.1 s apart after the first surfacing and 2.8 s by the
    end (the same source in float32 on two compilers: a depth crossing one step apart moves the
    surfacing, and the DAC with it). It was 0.38/0.21/0.21 m and 2.0 s before the stall guard read
    the held alpha only in a steady glide (bab3b9e): a yes/no gate, which a float32 step apart can
    open one step apart.

    With the sensors' noise off. With it on, that one step draws one more GPS fix in one run, and
    every later draw of the plant's noise shifts by one: from there the two are two noise
    realisations of one mission (measured: the same modes, reasons and 3 waypoints, transitions up
    to 12 s apart, the last capture 41 s apart). The test below holds the noisy flights to the same
    bounds up to that surfacing."""
    sc = _noise_off(load_scenario("waypoints_cross_current.toml"))
    host = run(sc, tmp_path / "host")
    pil = run(sc, tmp_path / "pil", target="qemu")
    gaps = _same_flight(pil, host, 1.0, tol_s=3.0)
    print(f"PIL against host: {len(pil.trace.z)} steps, apart at most " + ", ".join(f"{k} {v:.3g} m" for k, v in gaps.items()))
    hs, ps = (nav_summary(r.trace, sc.mission) for r in (host, pil))
    assert ps["waypoints_reached"] == hs["waypoints_reached"] == 3


@pytest.mark.slow
def test_pil_with_sensor_noise_flies_as_the_host_build_until_the_first_surfacing(firmware, flight_image, tmp_path):
    """The same mission with the default noise, for its first 4100 s (three yos, up to the first
    surfacing at 4119 s): the same transitions at the same times, positions within 1 m."""
    sc = load_scenario("waypoints_cross_current.toml")
    host = run(sc, tmp_path / "host", max_steps=41000)
    pil = run(sc, tmp_path / "pil", target="qemu", max_steps=41000)
    gaps = _same_flight(pil, host, 1.0)
    print("noisy PIL against host, 4100 s: apart at most " + ", ".join(f"{k} {v:.3g} m" for k, v in gaps.items()))
