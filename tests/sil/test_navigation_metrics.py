"""The waypoint judge (glider_sil/navigation_metrics.py) on hand-made tracks: a waypoint counts when
the true track comes within the capture radius plus the 1-sigma error of the reckoning the firmware
captures on, which grows with the time since the last fix (GPS_SIGMA + DAC_MODEL_SIGMA t)."""
from glider_sil.navigation_metrics import DAC_MODEL_SIGMA, GPS_SIGMA, nav_summary, reckoning_allowance_m
from glider_sil.result import Trace
from glider_sil.waypoints import Mission

RADIUS = 100.0


def _pass_by(miss_m: float, time_under_water_s: float) -> Trace:
    """At the surface until t = 10 s, then under water; the closest pass to the waypoint (1000, 0) is
    at time_under_water_s after the dive's start, miss_m beyond the radius, north of it."""
    t_pass = 10.0 + time_under_water_s
    tr = Trace()
    for i in range(0, int(t_pass) + 50, 1):
        t = float(i)
        tr.t.append(t)
        tr.z.append(0.0 if t <= 10.0 else 50.0)
        tr.east.append(1000.0 + (t - t_pass))  # 1 m/s east, abeam the waypoint at t_pass
        tr.north.append(RADIUS + miss_m)
        tr.waypoint.append(0)
        tr.mode.append("SURFACE" if t <= 10.0 else "GLIDE_DOWN")
        tr.dac_count.append(0)
    return tr


def test_the_allowance_is_the_fix_plus_the_dacs_error_over_the_time_since_it():
    assert reckoning_allowance_m(0.0) == GPS_SIGMA
    assert reckoning_allowance_m(1000.0) == GPS_SIGMA + 1000.0 * DAC_MODEL_SIGMA


def test_a_pass_within_the_reckonings_error_reaches_and_one_beyond_it_does_not():
    mission = Mission(waypoints=[(1000.0, 0.0)], capture_radius_m=RADIUS)
    allowed = reckoning_allowance_m(2000.0)  # 23 m with the spec's 1 cm/s and 3 m
    assert nav_summary(_pass_by(allowed - 1.0, 2000.0), mission)["waypoints_reached"] == 1
    assert nav_summary(_pass_by(allowed + 1.0, 2000.0), mission)["waypoints_reached"] == 0
    # the same miss soon after a fix is beyond what the reckoning may be off by
    assert nav_summary(_pass_by(allowed - 1.0, 100.0), mission)["waypoints_reached"] == 0
    s = nav_summary(_pass_by(7.0, 2000.0), mission)
    assert abs(s["closest_approach_m"][0] - (RADIUS + 7.0)) < 1e-9
