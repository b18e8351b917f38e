"""A waypoint mission on MAVLink (issue 12): a real SIL run (the firmware, its mission uploaded over
the bus, the 3D plant) replayed by `glider-tools telemetry mavlink` to a pymavlink ground station.
It must draw the track (GLOBAL_POSITION_INT where the plant was, with its heading), the active
waypoint (MISSION_CURRENT, NAV_CONTROLLER_OUTPUT) and the waypoints the firmware accepted
(MISSION_REQUEST_LIST -> MISSION_COUNT, MISSION_REQUEST_INT -> MISSION_ITEM_INT)."""
import dataclasses
import math

import pytest

from glider_sil.runner import run
from glider_sil.scenario import load_scenario
from glider_tools.telemetry.geo import en_to_latlon
from glider_tools.telemetry.logs import read_log
from pymavlink.dialects.v20 import development as mav

from test_mavlink import GroundStation

WAYPOINTS = [(150.0, 0.0), (800.0, 0.0)]  # the first is reached within the first 300 s


@pytest.fixture(scope="module")
def waypoint_run(firmware, tmp_path_factory):
    sc = load_scenario("waypoint_short.toml")
    sc = dataclasses.replace(sc, mission=dataclasses.replace(sc.mission, waypoints=WAYPOINTS))
    out = tmp_path_factory.mktemp("wp")
    run(sc, out, max_steps=3000)
    return out


def test_the_ground_station_sees_the_track_the_active_waypoint_and_the_mission(netns, waypoint_run):
    log = waypoint_run / "run.lcmlog"
    gs = GroundStation()
    gs.start(log, "--speed", "inf", "--max-rate", "4000", "--linger", "3")
    gs.wait_for("HEARTBEAT")
    gs.conn.mav.mission_request_list_send(1, 1)
    count = gs.wait_for("MISSION_COUNT")
    assert count.count == len(WAYPOINTS)
    for seq in range(count.count):
        gs.conn.mav.mission_request_int_send(1, 1, seq)
    items = {}
    for seq in range(count.count):
        items[seq] = gs.wait_for("MISSION_ITEM_INT", where=lambda m, s=seq: m.seq == s)
    gs.conn.mav.mission_request_int_send(1, 1, 7)  # beyond the mission
    nak = gs.wait_for("MISSION_ACK")
    gs.finish()
    assert nak.type == mav.MAV_MISSION_INVALID_SEQUENCE
    for seq, (e, n) in enumerate(WAYPOINTS):
        lat, lon = en_to_latlon(e, n)
        it = items[seq]
        assert (it.frame, it.command) == (mav.MAV_FRAME_GLOBAL_INT, mav.MAV_CMD_NAV_WAYPOINT)
        assert abs(it.x - lat * 1e7) <= 1 and abs(it.y - lon * 1e7) <= 1  # 1e-7 deg: about 1 cm
        assert it.param2 == pytest.approx(50.0)  # the scenario's capture radius, as uploaded
    # The track: every GLOBAL_POSITION_INT is where the plant was at that time (1e-7 deg, 1 cm).
    truth = {round(r["sim_time"] * 1000): r for r in read_log(log, {"TRUTH"}).rows["TRUTH"]}
    gp = gs.got["GLOBAL_POSITION_INT"]
    assert len(gp) > 1000
    for m in gp[::50]:
        tr = truth[m.time_boot_ms]
        lat, lon = en_to_latlon(tr["s_east"], tr["s_north"])
        assert abs(m.lat - lat * 1e7) <= 1 and abs(m.lon - lon * 1e7) <= 1
        assert abs(m.hdg - math.degrees(tr["s_psi"]) % 360 * 100) <= 1
    # The north current (0.15 m/s) carries the glider north: the track leaves the origin's latitude
    assert gp[-1].lat > gp[0].lat
    # The active waypoint: 0 first, then 1 once the first is captured; the controller's output
    seqs = [m.seq for m in gs.got["MISSION_CURRENT"]]
    assert seqs[0] == 0 and seqs[-1] == 1 and sorted(seqs) == seqs
    assert all(m.total == len(WAYPOINTS) for m in gs.got["MISSION_CURRENT"])
    nco = gs.got["NAV_CONTROLLER_OUTPUT"]
    assert len(nco) > 100
    assert all(-180 <= m.nav_bearing <= 180 and -180 <= m.target_bearing <= 180 for m in nco)
    # Heading east-ish to waypoints due east, crabbing left into the north current: bearing under 90
    late = nco[len(nco) // 2:]
    assert all(60 <= m.target_bearing <= 120 for m in late)
    assert max(m.wp_dist for m in nco) <= 800 and min(m.wp_dist for m in late) < 700
    assert all(abs(m.xtrack_error) < 200 for m in nco)
