"""Behaviour pinned across refactors (issue 15): fresh runs give the summaries recorded before the
mission layer was split into handlers (tests/sil/pinned.py says what is compared and why; the
numbers are regression pins, the code's own output on dc2e6a5, not independent checks).

Range within 1 mm, times within 1 ms, the same modes at the same times, the same transitions
and reasons, the same frame counts on both sides, for the firmware and its (L/D)max baseline.
"""
import json

import pytest

import pinned  # tests/sil/pinned.py (pytest puts this folder on sys.path)

PINS = json.loads(pinned.PIN_FILE.read_text())


def check(name, tmp_path, target="host"):
    fresh = pinned.fly(name, tmp_path, target=target)
    key = name if target == "host" else f"pil:{name}"
    diffs = pinned.compare(PINS[key], fresh)
    assert not diffs, "\n".join(diffs)


@pytest.mark.parametrize("name", pinned.FAST)
def test_default_mission_unchanged(firmware, tmp_path, name):
    check(name, tmp_path)


@pytest.mark.slow
@pytest.mark.parametrize("name", pinned.SWEEP)
def test_sweep_row_unchanged(firmware, tmp_path, name):
    check(name, tmp_path)


@pytest.mark.slow
def test_pil_mission_unchanged(firmware, flight_image, tmp_path):
    check("default", tmp_path, target="qemu")


def test_compare_sees_a_change():
    rec = PINS["default"]["main"]
    moved = dict(rec, range_m=rec["range_m"] + 2e-3, mode_changes=rec["mode_changes"][:-1])
    diffs = pinned.compare({"main": rec}, {"main": moved})
    assert sorted(d.split(":")[0] for d in diffs) == ["main.mode_changes", "main.range_m"]
    assert pinned.compare({"main": rec}, {"main": dict(rec, range_m=rec["range_m"] + 5e-4)}) == []
