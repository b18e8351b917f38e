"""Scenario files: the shipped ones load, bad ones give one clear message."""
from pathlib import Path

import pytest

from glider_sil.plant.currents import ScenarioError
from glider_sil.scenario import SCENARIO_DIR, load_scenario


@pytest.mark.parametrize("path", sorted(SCENARIO_DIR.glob("*.toml")), ids=lambda p: p.stem)
def test_shipped_scenarios_load(path):
    sc = load_scenario(path)
    assert sc.target_depth > 0


def test_sweeps_cover_tables_3_3_and_3_5():
    names = {p.stem for p in SCENARIO_DIR.glob("*.toml")}
    assert sum(n.startswith("table33_") for n in names) == 10
    assert sum(n.startswith("table35_") for n in names) == 6


@pytest.mark.parametrize("text, key", [
    ("target_depth = -5\n", "target_depth"),
    ("guidance = 'fastest'\n", "guidance"),
    ("wobble = 1\n", "wobble"),
    ("[current]\nu_k = 1\n", "current.u_k"),
    ("[[faults]]\nkind = 'gremlin'\n", "faults[0].kind"),
    ("dives = 0\n", "dives"),
    ('[vehicle_scale]\n"\\n" = 1.0\n', "vehicle_scale.\\n"),  # hypothesis found it: the message stays one line
])
def test_bad_scenarios(tmp_path, text, key):
    p = tmp_path / "s.toml"
    p.write_text(text)
    with pytest.raises(ScenarioError) as e:
        load_scenario(p)
    assert str(p) in str(e.value) and key in str(e.value) and "\n" not in str(e.value)


def test_missing_scenario():
    with pytest.raises(ScenarioError, match="not found"):
        load_scenario(Path("/nonexistent.toml"))


def test_a_path_with_a_newline_is_named_on_one_line():
    """A campaign's base of "\\n" (found by hypothesis in test_properties) split the message in two;
    the path the user typed is shown quoted with its escapes (test_vehicle: a vehicle's path too)."""
    with pytest.raises(ScenarioError, match="not found") as e:
        load_scenario(Path("no\nsuch.toml"))
    assert str(e.value) == "'no\\nsuch.toml': scenario file not found"


# Issue 11's hostile scenario inputs: each one message naming the file and the key (the CLI: exit 2).
@pytest.mark.parametrize("text, key", [
    ("[current]\nu_c = nan\n", "current.u_c"),
    ("[current]\nu_c = inf\n", "current.u_c"),
    ("[current]\nu_c = 'fast'\n", "current.u_c"),
    ("[current]\nz_bottom = 0\n", "current.z_bottom"),
    ("[sensors]\ndepth_sigma = 'abc'\n", "sensors.depth_sigma"),
    ("[sensors]\ndepth_sigma = nan\n", "sensors.depth_sigma"),
    ("[sensors]\nflow = 1\n", "sensors.flow"),
    ("hint_sigma = -1\n", "hint_sigma"),
    ("V0 = -1\n", "V0"),
    ("max_sim_time = -10\n", "max_sim_time"),
    ("name = '../../../tmp/evil'\n", "name"),
    ("name = '.hidden'\n", "name"),
    ("faults = 3\n", "faults"),
    ("current = 5\n", "current"),
    ("[[faults]]\nkind = 'drop'\nframe = 'NAV_DEPTH'\nprobability = 'high'\n", "faults[0].probability"),
    ("[[faults]]\nkind = 'drop'\nframe = 'NAV_DEPTH'\nprobability = 1.5\n", "faults[0].probability"),
    ("[[faults]]\nkind = 'nan'\nsensor = 'depth'\nfrom_step = 'a'\n", "faults[0].from_step"),
    ("[[faults]]\nkind = 'drop'\nframe = 'NAV_DEPTHH'\nat_step = 5\n", "faults[0].frame"),
    ("[[faults]]\nkind = 'drop'\nframe = 'CMD_MASS'\nat_step = 5\n", "faults[0].frame"),  # a firmware frame
    ("[[faults]]\nkind = 'corrupt_rx'\nframe = 'NAV_DEPTH'\nat_step = 5\n", "faults[0].frame"),
    ("[[faults]]\nkind = 'jam'\nactuator = 'elevator'\n", "faults[0].actuator"),
    ("[[faults]]\nkind = 'drop'\nframe = 'NAV_DEPTH'\n", "never fire"),
    ("[[faults]]\nkind = 'spike'\nsensor = 'depth'\nvalue = 50.0\n", "faults[0].at_step"),
    ("[[faults]]\nkind = 'nan'\nsensor = 'depth'\nfrom_step = 9\nto_step = 3\n", "faults[0]"),
    ("[[faults]]\nkind = 'nan'\nsensor = 'depth'\nwhen = 3\n", "faults[0].when"),
    ("[[faults]]\nkind = 'restart'\n", "faults[0].at_step"),
    ("[[faults]]\nkind = 'drift'\nsensor = 'depth'\nfrom_step = 3\n", "faults[0].value"),
    ("[[faults]]\nkind = 'drift'\nsensor = 'speed'\nvalue = 0.1\n", "faults[0].sensor"),
    ("", "empty scenario"),
    ("[current]\nv_c = 'north'\n", "current.v_c"),
    ("[current]\ngradient = [0, 0, 0]\n", "current.gradient"),
    ("[current]\ngradient = [0, 0, 0, 0.1]\n", "current.gradient[3]"),
    ("[current]\nprofile_csv = 'p.csv'\nv_c = 0.1\n", "current.v_c"),
    ("heading0 = 7\n", "heading0"),
    ("[mission]\nwaypoints = 3\n", "mission.waypoints"),
    ("[mission]\nwaypoints = [[1, 2, 3]]\n", "mission.waypoints[0]"),
    ("[mission]\nwaypoints = [[1, nan]]\n", "mission.waypoints[0][1]"),
    ("[mission]\nwaypoints = [[1, 2]]\ndepth_min = 60\ndepth_max = 50\n", "mission.depth_min"),
    ("[mission]\nwaypoints = [[1, 2]]\nsteering = 'zigzag'\n", "mission.steering"),
    ("[mission]\nwaypoints = [" + ", ".join(["[1, 2]"] * 17) + "]\n", "mission.waypoints"),
    ("[mission]\nspeed = 3\n", "mission.speed"),
    ("[priors]\ndrag = 3.0\n", "priors.drag"),            # beyond the mission spec's prior_drag range
    ("[priors]\ndrag_sigma = 0\n", "priors.drag_sigma"),
    ("[priors]\nballast = nan\n", "priors.ballast"),
    ("[priors]\nfouling = 1\n", "priors.fouling"),
    ("priors = 1\n", "priors"),
])
def test_hostile_scenarios_are_refused_naming_the_key(tmp_path, text, key):
    p = tmp_path / "s.toml"
    p.write_text(text)
    with pytest.raises(ScenarioError) as e:
        load_scenario(p)
    assert str(p) in str(e.value) and key in str(e.value) and "\n" not in str(e.value)


def test_non_utf8_and_directories_are_refused(tmp_path):
    p = tmp_path / "s.toml"
    p.write_bytes(b"name = '\xff\xfe'\n")
    with pytest.raises(ScenarioError, match="not UTF-8"):
        load_scenario(p)
    with pytest.raises(ScenarioError, match="is a directory"):
        load_scenario(tmp_path)


def test_a_frame_fault_window_is_honoured():
    from glider_sil.faults import Fault, FaultInjector
    f = Fault.from_toml({"kind": "drop", "frame": "NAV_DEPTH", "probability": 1.0, "from_step": 10, "to_step": 12},
                        "faults[0]")
    inj = FaultInjector([f], seed=1)
    assert [inj.frame_action("NAV_DEPTH", k) for k in range(8, 15)] == ["send"] * 2 + ["drop"] * 3 + ["send"] * 2


def test_a_drift_grows_at_its_rate_in_its_window_and_a_restart_fires_once():
    from glider_sil.faults import Fault, FaultInjector
    d = Fault.from_toml({"kind": "drift", "sensor": "depth", "from_step": 10, "to_step": 20, "value": 0.5}, "faults[0]")
    r = Fault.from_toml({"kind": "restart", "at_step": 12}, "faults[1]")
    inj = FaultInjector([d, r], seed=1, dt=0.1)
    got = [inj.sensor("depth", 5.0, k) for k in (9, 10, 14, 20, 30)]
    assert got == pytest.approx([5.0, 5.0, 5.2, 5.5, 5.5])  # 0.5 per s at 10 steps per s; kept after to_step
    assert inj.sensor("pitch", 0.1, 14) == 0.1
    assert [inj.restart_due(k) for k in range(10, 15)] == [False, False, True, False, False]
    assert not inj.restart_due(12)  # a retransmitted step is not restarted again
    assert inj.injected["restart:firmware"] == 1 and inj.injected["drift:depth"] == 3  # steps 10, 14 and 20 drifted


def test_the_cli_says_it_once_with_exit_2(tmp_path):
    import subprocess
    import sys
    p = tmp_path / "s.toml"
    p.write_text("[current]\nu_c = nan\n")
    r = subprocess.run([sys.executable, "-m", "glider_sil.cli", "run", str(p), "--no-compare"], capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "current.u_c" in r.stderr and "Traceback" not in r.stderr


def test_a_waypoint_mission_needs_a_vehicle_with_a_rudder(tmp_path):
    """Issue 12: a vehicle file without [rudder] flies its vertical plane only; waypoints for it are
    refused naming the key, and a waypoint mission fits the compass itself."""
    import re
    from glider_tools.vehicle import DEFAULT_VEHICLE
    text = DEFAULT_VEHICLE.read_text()
    no_rudder = tmp_path / "no_rudder.toml"
    no_rudder.write_text(re.sub(r"\[rudder\].*?(?=\n\[)", "", text, flags=re.S))
    sc = tmp_path / "s.toml"
    sc.write_text(f"vehicle = '{no_rudder}'\n[mission]\nwaypoints = [[100, 0]]\n")
    with pytest.raises(ScenarioError, match="mission.waypoints.*no \\[rudder\\]"):
        load_scenario(sc)
    sc.write_text("[mission]\nwaypoints = [[100, 0]]\n")
    assert load_scenario(sc).sensors.compass
