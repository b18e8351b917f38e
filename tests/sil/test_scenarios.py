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
])
def test_bad_scenarios(tmp_path, text, key):
    p = tmp_path / "s.toml"
    p.write_text(text)
    with pytest.raises(ScenarioError) as e:
        load_scenario(p)
    assert str(p) in str(e.value) and key in str(e.value)


def test_missing_scenario():
    with pytest.raises(ScenarioError, match="not found"):
        load_scenario(Path("/nonexistent.toml"))
