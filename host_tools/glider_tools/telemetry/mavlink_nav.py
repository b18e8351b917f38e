"""The waypoint mission on MAVLink (issue 12), for the bridge (mavlink_bridge.py): what a ground
station needs to draw the track and the active waypoint.

- MISSION_CURRENT: seq = the firmware's active waypoint (GUIDANCE x_waypoint), total = the
  uploaded mission's waypoint count, mission_state ACTIVE while under way, COMPLETE at the end.
- NAV_CONTROLLER_OUTPUT: nav_pitch = the pitch target, nav_bearing = the heading flown (the
  crab included), target_bearing = the bearing from the firmware's estimated position to the
  active waypoint, wp_dist, xtrack_error (right of the leg > 0, as the firmware reports it),
  aspd_error = target speed through the water less the estimated one; nav_roll and alt_error 0.
- The mission itself as MISSION_COUNT / MISSION_ITEM_INT (MAV_CMD_NAV_WAYPOINT in
  MAV_FRAME_GLOBAL_INT, param2 the capture radius), answering MISSION_REQUEST_LIST and
  MISSION_REQUEST_INT / MISSION_REQUEST. The waypoints are those the firmware acknowledged: the
  accepted MISSION_* block on the recorded (or live) bus (mission_block.accepted_mission), so
  the ground station shows what the vehicle flies, not what a file says it should.
Both messages go out only while the firmware navigates (GUIDANCE navigating)."""
from __future__ import annotations

import math

from pymavlink.dialects.v20 import development as mav

from .geo import en_to_latlon

UINT16_MAX = 0xFFFF


def waypoint_latlon(mission, seq: int, lat0: float, lon0: float) -> tuple[int, int]:
    """(lat, lon) of waypoint seq in 1e-7 degrees (MISSION_ITEM_INT x, y)."""
    e, n = mission.waypoints[seq]
    lat, lon = en_to_latlon(e, n, lat0, lon0)
    return int(round(float(lat) * 1e7)), int(round(float(lon) * 1e7))


def mission_current(b) -> None:
    """MISSION_CURRENT from the bridge's state (b: the Bridge)."""
    g = b.guidance
    total = len(b.mission.waypoints) if b.mission else UINT16_MAX
    complete = b.mode_name() == "COMPLETE"
    state = mav.MISSION_STATE_COMPLETE if complete else mav.MISSION_STATE_ACTIVE
    b.send(b.m.mission_current_send, int(g["x_waypoint"]), total, state, 1)


def bearing_deg(from_e: float, from_n: float, to_e: float, to_n: float) -> float:
    """Bearing from north, clockwise, in [0, 360)."""
    return math.degrees(math.atan2(to_e - from_e, to_n - from_n)) % 360.0


def nav_controller_output(b) -> None:
    g = b.guidance
    nav_bearing = math.degrees(g["x_heading_target"]) % 360.0
    target = nav_bearing
    if b.mission and 0 <= g["x_waypoint"] < len(b.mission.waypoints):
        e, n = b.mission.waypoints[g["x_waypoint"]]
        target = bearing_deg(g["x_east"], g["x_north"], e, n)
    wrap = lambda d: int(round(d if d <= 180.0 else d - 360.0))  # noqa: E731  (int16 degrees, -180..180)
    b.send(b.m.nav_controller_output_send, 0.0, math.degrees(g["x_theta_target"]), wrap(nav_bearing), wrap(target),
           min(UINT16_MAX, int(round(max(0.0, g["x_wp_distance"])))), 0.0, g["x_V_target"] - g["x_V_r"],
           g["x_cross_track"])


def mission_count(b, msg) -> None:
    n = len(b.mission.waypoints) if b.mission else 0
    b.send(b.m.mission_count_send, msg.get_srcSystem(), msg.get_srcComponent(), n, getattr(msg, "mission_type", 0))


def mission_item(b, msg) -> None:
    """MISSION_ITEM_INT seq, answering MISSION_REQUEST_INT (or the older MISSION_REQUEST)."""
    seq = int(msg.seq)
    if not b.mission or not 0 <= seq < len(b.mission.waypoints):
        b.send(b.m.mission_ack_send, msg.get_srcSystem(), msg.get_srcComponent(), mav.MAV_MISSION_INVALID_SEQUENCE,
               getattr(msg, "mission_type", 0))
        return
    x, y = waypoint_latlon(b.mission, seq, b.lat0, b.lon0)
    current = int(b.guidance["x_waypoint"]) == seq if b.guidance else seq == 0
    b.send(b.m.mission_item_int_send, msg.get_srcSystem(), msg.get_srcComponent(), seq, mav.MAV_FRAME_GLOBAL_INT,
           mav.MAV_CMD_NAV_WAYPOINT, int(current), 1, 0.0, float(b.mission.capture_radius), 0.0, math.nan, x, y, 0.0,
           getattr(msg, "mission_type", 0))
