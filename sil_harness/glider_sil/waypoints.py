"""The scenario's [mission]: the waypoint mission (issue 12: waypoints, the yo band, yos per
surfacing, the capture radius and the steering) and whether the first dive flies an identification
leg (identify_polar, issue 10), typed and ranged like every scenario key (scenario.py)."""
from __future__ import annotations

from dataclasses import dataclass, field

from glider_tools.mission_spec import spec

_DEFAULT = spec().default_mission()  # interfaces/mission.toml: what a key left out means


@dataclass
class Mission:
    """A waypoint mission (issue 12): [mission] waypoints = [[east_m, north_m], ...], the yo band
    depth_min..depth_max (depth_max is the scenario's target_depth), yos_per_surfacing and the
    capture radius. Without waypoints the vehicle flies its vertical plane (east)."""
    waypoints: list[tuple[float, float]] = field(default_factory=list)
    depth_min: float = _DEFAULT["depth_min"]
    yos_per_surfacing: int = _DEFAULT["yos_per_surfacing"]
    capture_radius_m: float = _DEFAULT["capture_radius"]
    steering: str = _DEFAULT["steering"]  # "straight": the baseline, heading straight at each waypoint (no leg, no crab)
    identify_polar: bool = _DEFAULT["identify_polar"]  # a steeper leg in the first dive, for a polar fit (GuidanceLoop)

    @property
    def active(self) -> bool:
        return bool(self.waypoints)


MAX_WAYPOINTS = spec().params["max_waypoints"].value  # the firmware's fixed list (gg::NavConfig)
WAYPOINT_RANGE_M = 1e6  # m from the origin: a glider's mission area, not the planet


def read_mission(r, m: dict, sc) -> Mission:
    """The scenario's [mission] table (r: its typed reader); depth_max sets sc.target_depth."""
    known = {"waypoints", "depth_min", "depth_max", "yos_per_surfacing", "capture_radius_m", "steering", "identify_polar"}
    for k in m:
        if k not in known:
            raise r.fail(f"mission.{k}", "unknown key")
    out = Mission()
    wps = m.get("waypoints", [])
    if not isinstance(wps, list) or len(wps) > MAX_WAYPOINTS:
        raise r.fail("mission.waypoints", f"must be a list of at most {MAX_WAYPOINTS} [east_m, north_m] pairs, got {wps!r}")
    for i, w in enumerate(wps):
        if not isinstance(w, list) or len(w) != 2:
            raise r.fail(f"mission.waypoints[{i}]", f"must be [east_m, north_m], got {w!r}")
        out.waypoints.append(tuple(r.number(f"mission.waypoints[{i}][{j}]", x, -WAYPOINT_RANGE_M, WAYPOINT_RANGE_M)
                                   for j, x in enumerate(w)))
    if "depth_max" in m:
        sc.target_depth = r.number("mission.depth_max", m["depth_max"], 0.0, 600.0, False)
    if "depth_min" in m:
        out.depth_min = r.number("mission.depth_min", m["depth_min"], 1.0, 500.0)
    if out.depth_min >= sc.target_depth and out.waypoints:
        raise r.fail("mission.depth_min", f"must be above depth_max ({sc.target_depth:g} m), got {out.depth_min:g}")
    if "yos_per_surfacing" in m:
        out.yos_per_surfacing = r.integer("mission.yos_per_surfacing", m["yos_per_surfacing"], 1, 100)
    if "steering" in m:
        if m["steering"] not in ("crab", "straight"):
            raise r.fail("mission.steering", f"must be 'crab' or 'straight', got {m['steering']!r}")
        out.steering = m["steering"]
    if "identify_polar" in m:
        if not isinstance(m["identify_polar"], bool):
            raise r.fail("mission.identify_polar", f"must be true or false, got {m['identify_polar']!r}")
        out.identify_polar = m["identify_polar"]
    if "capture_radius_m" in m:
        out.capture_radius_m = r.number("mission.capture_radius_m", m["capture_radius_m"], 5.0, 5000.0)
    return out
