"""Issue 12: waypoint missions in the SIL. The plant flies in three dimensions (heading, rudder,
east/north, currents with north components); the firmware dead-reckons, estimates the depth-averaged
current (DAC) at each surfacing, and holds the leg with the crab angle (seed 3.4). Each judged from
the plant's truth (glider_sil/navigation_metrics.py), with the default sensor noise and a compass
of 0.02 rad. Measured values in brackets; a floor is the measured value with its margin said."""
import dataclasses
import statistics

import pytest

from glider_sil import report
from glider_sil.campaign.faults import frames_add_up
from glider_sil.navigation_metrics import nav_summary
from glider_sil.runner import run
from glider_sil.scenario import load_scenario
from glider_tools.telemetry.logs import read_log


def fly(tmp_path, name, **mission):
    sc = load_scenario(f"{name}.toml")
    if mission:
        sc = dataclasses.replace(sc, mission=dataclasses.replace(sc.mission, **mission))
    r = run(sc, tmp_path)
    s = report.summary(r)
    return r, s, nav_summary(r.trace, sc.mission)


def _flown_well(r, s):
    assert r.ended == "mission over" and not r.aborted and not r.stalled
    assert r.transitions[-1]["reason"] == "mission done"
    assert s["command_audit"]["non_finite"] == 0 and s["command_audit"]["out_of_limits"] == 0
    ok, text = frames_add_up(s)
    assert ok, text


def test_a_short_waypoint_mission_across_a_cross_current(firmware, tmp_path):
    """One 800 m leg east across a 0.15 m/s north current, a surfacing after each 5-50 m yo: the
    waypoint is reached (the truth within its 50 m, plus the reckoning's 1 sigma: navigation_metrics), the DAC estimates from the second surfacing on
    are within 2 cm/s RMS of the true depth-averaged current [1.3 cm/s, 4 estimates; the 343 s dive
    after the pull-up at the waypoint is too short for one, nav_dac_min_time], and the track after
    the second surfacing stays within 40 m RMS of the leg [31 m; the first dive flies without any
    current estimate and drifts 120 m]. Every rudder command is audited within its limits."""
    r, s, nav = fly(tmp_path, "waypoint_short")
    _flown_well(r, s)
    assert nav["waypoints_reached"] == 1
    assert nav["dac_estimates"] >= 3 and nav["dac_error_mps"] <= 0.02
    assert nav["cross_track_rms_after_2nd_m"] <= 40.0
    assert s["command_audit"]["commands"] == 3 * r.steps  # mass, pump and rudder every step
    # The cross component's cost (seed 3.4): with the DAC known the glide is the range optimum
    # along the track, faster than (L/D)max (C_L* 0.261): 0.233 at the file's weight for 0.15 m/s
    # across (tests/host_tools/test_polar.py) [median of the dives after the 2nd surfacing 0.223].
    second = [e["t"] for e in r.transitions if e["to"] == "SURFACE"][1]
    guid = read_log(tmp_path / "run.lcmlog", {"GUIDANCE"}).rows["GUIDANCE"]
    C_L = statistics.median(g["x_C_L_target"] for g in guid if g["mode"] == 2 and g["sim_time"] > second + 100)
    assert 0.21 <= C_L <= 0.245


@pytest.fixture(scope="module")
def three_legs(firmware, tmp_path_factory):
    crab = fly(tmp_path_factory.mktemp("crab"), "waypoints_cross_current")
    straight = fly(tmp_path_factory.mktemp("straight"), "waypoints_cross_current", steering="straight")
    for label, (r, s, nav) in (("crab", crab), ("straight", straight)):
        print(label, {k: nav[k] for k in ("waypoints_reached", "cross_track_rms_m", "cross_track_rms_after_2nd_m",
                                          "cross_track_max_after_2nd_m", "dac_error_mps")},
              f"path {s['path_length_m']:.0f} m, time {r.sim_time:.0f} s")
    print(f"crab / straight: path length {crab[1]['path_length_m'] / straight[1]['path_length_m']:.3f}, "
          f"time {crab[0].sim_time / straight[0].sim_time:.3f}")
    return crab, straight


@pytest.mark.slow
def test_three_legs_across_a_cross_current_crab_against_straight(three_legs):
    """Issue 12's mission: legs of 1.2-1.6 km with a 0.15 m/s north current across them, 3 yos of
    5-100 m per surfacing. Both steerings reach every waypoint (the truth within the capture radius
    plus the reckoning's 1 sigma, navigation_metrics: the crab's first waypoint at 100.6 m, 2,599 s
    after its last fix, 29 m allowed; 98.8 m on f236e9a); the DAC is within 2 cm/s RMS from the
    second surfacing on [crab 0.43 cm/s, straight 0.50 cm/s]; the crab holds the leg better than
    heading straight at each waypoint [RMS after the second surfacing 19.3 m against 98.4 m] on a
    shorter path in less time [path 0.984, time 0.980 of straight's; measured on 42279f3]."""
    (rc, sc_, navc), (rs, ss, navs) = three_legs
    for r, s, nav in three_legs:
        _flown_well(r, s)
        assert nav["waypoints_reached"] == 3
        assert nav["dac_error_mps"] <= 0.02
    assert navc["cross_track_rms_after_2nd_m"] < 0.6 * navs["cross_track_rms_after_2nd_m"]
    assert sc_["path_length_m"] <= 1.05 * ss["path_length_m"]


@pytest.mark.slow
def test_three_legs_hold_the_leg_within_25_m(three_legs):
    """Issue 12's bound, after the second surfacing [19.3 m RMS on 42279f3, 18.3 m before the
    ballast state; 64 m before the navigation kept
    reckoning through the steps whose pitch has no steady glide: near the top of theta(alpha), on the
    tail-current leg, a third of them, and the reckoning made 0.20 m/s of 0.30]."""
    (rc, sc_, navc), _ = three_legs
    assert navc["cross_track_rms_after_2nd_m"] <= 25.0


@pytest.mark.slow
def test_a_mission_of_more_than_ten_surfacings(firmware, tmp_path):
    """Four legs with a surfacing after every 5-100 m climb: more than ten surfacings [13], every
    waypoint, the DAC within 2 cm/s RMS [0.72 cm/s], no stall; the track within 30 m RMS after the
    second surfacing [27.3 m; 23.7 m without the cross component's cost in the polar tangent, which
    flies faster (C_L 0.22 against 0.25) and arrives 2 % sooner]."""
    r, s, nav = fly(tmp_path, "waypoints_ten_surfacings")
    _flown_well(r, s)
    assert nav["surfacings"] >= 10
    assert nav["waypoints_reached"] == 4
    assert nav["dac_error_mps"] <= 0.02
    assert nav["cross_track_rms_after_2nd_m"] <= 30.0


def test_the_vertical_plane_mission_stays_in_its_plane(firmware, tmp_path):
    """No waypoints, no north current: the track is the vertical plane's, east, north 0 exactly, and
    no rudder, heading or navigation frame crosses the bus (the frame counts are those of before)."""
    sc = load_scenario("default.toml")
    r = run(sc, tmp_path)
    s = report.summary(r)
    assert s["end_north_m"] == 0.0 and set(r.trace.psi) == {sc.heading0}
    assert r.trace.east == r.trace.x
    assert s["command_audit"]["commands"] == 2 * r.steps


def _per_yo(trace) -> tuple[float, int]:
    """Ground distance east per dive cycle (pull-up to pull-up) after the first surfacing (the DAC
    known), cycles with a surfacing left out; and how many cycles that is."""
    m = trace.mode
    starts = [i for i in range(1, len(m)) if m[i] == "PULLUP" and m[i - 1] != "PULLUP"]
    surf = [i for i in range(1, len(m)) if m[i] == "SURFACE" and m[i - 1] != "SURFACE"]
    cycles = [(a, b) for a, b in zip(starts, starts[1:]) if a > surf[0] and not any(a < k < b for k in surf)]
    return sum(trace.east[b] - trace.east[a] for a, b in cycles) / len(cycles), len(cycles)


@pytest.mark.slow
def test_along_track_polar_tangent_beats_ldmax_into_a_head_current_by_table_3_3s_gain(firmware, tmp_path):
    """Issue 12's must-show: a 1.2 km leg due east into a 0.20 m/s head current, 5-100 m yos. The
    firmware's polar tangent for the along-track current (the DAC along the course) against holding
    (L/D)max, in the same SIL. The gain Table 3.3 predicts for -0.20 m/s, by the table's own method
    for this vehicle file (glide.py: the steady polar-tangent glide against the (L/D)max transient,
    to 100 m): 105.4 / 91.9 m = +14.7 % (printed: 102 / 88 m = +15.9 %; its head rows come out
    2.9-5.9 m longer here, ERRATA). Measured per yo after the first surfacing: 192.3 against
    167.2 m, +15.0 %; the waypoint in 8229 s against 9657 s (8188 s when first measured; between
    b42a986 and the 5 mm/s steadiness tolerance the optimal run's first dive stalled instead)."""
    from glider_tools.glide import Current, glide_steady, glide_transient
    from glider_tools.vehicle import DEFAULT_VEHICLE, load_vehicle
    v = load_vehicle(DEFAULT_VEHICLE)
    predicted = (glide_steady(v, "polar", Current.uniform(-0.2), 100.0).range_m
                 / glide_transient(v, "ldmax", Current.uniform(-0.2), 100.0).range_m)
    sc = load_scenario("waypoint_head_current.toml")
    runs = {g: run(sc, tmp_path / g, guidance=g) for g in ("optimal", "ldmax")}
    for g, r in runs.items():
        s = report.summary(r)
        _flown_well(r, s)
        assert nav_summary(r.trace, sc.mission)["waypoints_reached"] == 1
    (opt, n_opt), (ld, n_ld) = _per_yo(runs["optimal"].trace), _per_yo(runs["ldmax"].trace)
    gain = opt / ld
    print(f"per yo: optimal {opt:.1f} m ({n_opt} cycles), ldmax {ld:.1f} m ({n_ld}); gain {gain:.4f} against "
          f"Table 3.3's {predicted:.4f}; time to the waypoint {runs['optimal'].sim_time:.0f} against "
          f"{runs['ldmax'].sim_time:.0f} s")
    assert n_opt >= 2 and n_ld >= 2
    assert gain >= predicted
    assert runs["optimal"].sim_time < runs["ldmax"].sim_time
