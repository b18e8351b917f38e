"""Processor in the loop: the Cortex-M flight image (gg_fw.elf) under QEMU flies the SIL plant
over SLCAN on its UART (python-can `slcan` on a loopback socket), and agrees with the host build.

Measured here: the whole default mission in PIL gives 106.88076 m / 538.179 s against the host
SIL's 106.88088 m / 538.179 s (0.12 mm apart: the same source in single precision on two
compilers), at about 25-40x real time.
"""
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


def _same_flight(pil, host, tol_m: float):
    """The same modes at the same times, and positions within tol_m all along."""
    assert [m["mode"] for m in pil.mode_changes] == [m["mode"] for m in host.mode_changes]
    assert [{k: e[k] for k in ("from", "to", "reason", "t")} for e in pil.transitions] == \
        [{k: e[k] for k in ("from", "to", "reason", "t")} for e in host.transitions]
    assert len(pil.trace.z) == len(host.trace.z)
    for k in ("z", "east", "north"):
        gap = max(abs(a - b) for a, b in zip(getattr(pil.trace, k), getattr(host.trace, k)))
        assert gap < tol_m, f"{k} departs by {gap:.3g} m"
    return max(abs(a - b) for a, b in zip(pil.trace.east, host.trace.east))


def test_pil_flies_an_uploaded_waypoint_mission_as_the_host_build_does(firmware, flight_image, tmp_path):
    """The flight image is given waypoint_short's mission over the bus (it has no waypoints of its
    own): 300 s with the rudder, the leg and the yo band. Measured: positions 0.2 mm apart."""
    sc = load_scenario("waypoint_short.toml")
    host = run(sc, tmp_path / "host", max_steps=3000)
    pil = run(sc, tmp_path / "pil", target="qemu", max_steps=3000)
    _same_flight(pil, host, 0.01)
    rudder = f" {load_db().get_message_by_name('CMD_RUDDER').frame_id:03X}#"  # candump: the image steers
    assert rudder in (tmp_path / "pil" / "can.log").read_text()


@pytest.mark.slow
def test_pil_flies_the_three_waypoint_mission_as_the_host_build_does(firmware, flight_image, tmp_path):
    """Issue 12's must-show: the 3-waypoint mission across the cross-current, flown whole by the
    Cortex-M image from its uploaded frames, matches the host build within 1 m (same modes,
    same waypoints)."""
    sc = load_scenario("waypoints_cross_current.toml")
    host = run(sc, tmp_path / "host")
    pil = run(sc, tmp_path / "pil", target="qemu")
    gap = _same_flight(pil, host, 1.0)
    print(f"PIL against host: {len(pil.trace.z)} steps, east {gap:.3g} m apart at most")
    hs, ps = (nav_summary(r.trace, sc.mission) for r in (host, pil))
    assert ps["waypoints_reached"] == hs["waypoints_reached"] == 3
