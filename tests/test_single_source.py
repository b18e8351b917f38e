"""Each shared fact is written once (issue 15): these guards fail when a copy comes back.

The mode list, reasons, flags, step and default mission live in interfaces/mission.toml (the
firmware compiles the header generated from it, `make check-generated` compares it); signal
ranges in interfaces/glider.dbc; the trim law (5.37) in glider_tools.rigidbody.trim_uq (the
firmware's copy is generated from it); model (4.1) as the point-mass rows of glider_tools.rigidbody (flight_rates).
"""
import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SOURCES = [p for d in ("firmware/core", "firmware/bus", "firmware/platform", "sil_harness", "host_tools/glider_tools",
                       "benchmarks") for p in (REPO / d).rglob("*") if p.suffix in (".py", ".cpp", ".hpp", ".c", ".h")]


def hits(pattern: str, skip=()):
    rx = re.compile(pattern)
    return [f"{p.relative_to(REPO)}:{i}" for p in SOURCES if p.name not in skip
            for i, line in enumerate(p.read_text().splitlines(), 1) if rx.search(line)]


def test_sources_were_found():
    assert len(SOURCES) > 40


def test_the_mode_list_is_written_once():
    # a run of mode names in order, as a list literal or an enum, anywhere in the sources
    assert hits(r'"?INIT"?\s*(=\s*0\s*)?,\s*"?DIVE"?') == []
    assert hits(r'case Mode::\w+: return "') == []


def test_reason_texts_are_written_once():
    texts = ["dive volume reached", "climb makes no way", "actuator feedback stale", "no fix in time"]
    assert hits("|".join(re.escape(t) for t in texts)) == []


def test_the_trim_law_is_written_once():
    assert hits(r"C_m0\s*\+\s*\w*\.?C_m_alpha\s*\*\s*\w*alpha\w*\)\s*\*", skip=("rigidbody.py",)) == []


def test_model_4_1_is_written_once():
    # gamma' = C_L R_m V - W_m cos(gamma) / V: rigidbody.flight_rates only (pullup.rates calls it)
    found = hits(r"W_?m?\w*\s*/\s*(V|x\[0\])\s*\*\s*\w+\.cos")
    assert [h.split(":")[0] for h in found] == ["host_tools/glider_tools/rigidbody.py"]


@pytest.mark.parametrize("literal", [r"645\.0", r"-10\.0\), 645", r"0\.65\)", r"6\.5\)"])
def test_the_plant_takes_signal_ranges_from_the_dbc(literal):
    assert hits(literal) == []


def test_the_firmware_takes_input_ranges_from_the_dbc():
    assert hits(r"finite_in\([^)]*value,\s*-?[0-9]") == []


def test_tunables_are_not_bare_literals_in_the_guidance_loop():
    text = (REPO / "firmware/core/guidance_loop.cpp").read_text()
    assert re.findall(r"constexpr float \w+ = [0-9]", text) == []
    # no magic thresholds: a float literal other than 0, 1 and a half in the loop is a tunable in disguise
    literals = set(re.findall(r"(?<![\w.])(\d+\.\d+)f", text)) - {"0.0", "1.0", "0.5"}
    assert literals == set(), literals
