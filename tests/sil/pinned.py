"""Regression pins for refactors that must not change behaviour (issue 15).

`record()` flies scenarios (the firmware and its (L/D)max baseline in the same SIL, no offline
optima) and keeps what a summary says of them: range and time to the target depth, the modes
with their times, the firmware's transitions with their reasons, and every frame count on both
sides. `compare()` says where a fresh run departs from a record.

These are regression pins, not independent checks: the numbers are the code's own output on
commit dc2e6a5 (before the mission layer was split into handlers), kept in
tests/sil/pinned_summaries.json. Re-record them only for a change that is meant to alter
behaviour, and say so in the commit.

    scripts/netns.sh .venv/bin/python tests/sil/pinned.py record [--pil] [NAME ...]

NAME: only these scenarios (of FAST and SWEEP), the other records kept as they are.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

PIN_FILE = Path(__file__).with_name("pinned_summaries.json")
RANGE_TOL_M = 1e-3   # the bound: range within 1 mm
TIME_TOL_S = 1e-2    # s: the glide covers 1 mm of range in about 3 ms, so 10 ms matches the range bound
FAST = ["default"]
SWEEP = ["table33_um005", "table33_um010", "table33_um015", "table33_um020", "table33_um025", "table33_up000",
         "table33_up005", "table33_up010", "table33_up015", "table33_up020", "table35_down005", "table35_down010",
         "table35_down015", "table35_down020", "table35_up005", "table35_up010", "down020_steady_start",
         "hint_withheld"]


def digest(r) -> dict:
    """What must stay the same for a run (a RunResult)."""
    return {"range_m": r.range_m, "time_s": r.time_s, "steps": r.steps, "stalled": r.stalled, "aborted": r.aborted,
            "surfaced": r.surfaced, "mode_changes": r.mode_changes,
            "transitions": [{k: e[k] for k in ("from", "to", "reason")} | {"t": round(e["t"], 1)}
                            for e in r.transitions],
            "plant_rx": r.plant_rx, "firmware_rx": r.firmware_rx}


def fly(name: str, out: Path, target: str = "host") -> dict:
    from glider_sil.runner import run
    from glider_sil.scenario import load_scenario
    sc = load_scenario(f"{name}.toml")
    main = run(sc, out / name / "main", target=target)
    entry = {"main": digest(main)}
    if target == "host":
        entry["baseline"] = digest(run(sc, out / name / "base", guidance="ldmax"))
    return entry


def compare(recorded: dict, fresh: dict, where: str = "") -> list[str]:
    """Differences, one line each (empty: the same behaviour)."""
    diffs = []
    for k, want in recorded.items():
        got = fresh.get(k)
        if isinstance(want, dict) and isinstance(got, dict) and k not in ("plant_rx", "firmware_rx"):
            diffs += compare(want, got, f"{where}{k}.")
        elif k in ("plant_rx", "firmware_rx") and isinstance(got, dict):
            # counters added since the record must be zero; the recorded ones must match
            if {c: got.get(c) for c in want} != want or any(got[c] for c in got.keys() - want.keys()):
                diffs.append(f"{where}{k}: {got!r} against {want!r}")
        elif k == "range_m" and want is not None and got is not None:
            if abs(got - want) > RANGE_TOL_M:
                diffs.append(f"{where}{k}: {got!r} against {want!r} (tolerance {RANGE_TOL_M} m)")
        elif k == "time_s" and want is not None and got is not None:
            if abs(got - want) > TIME_TOL_S:
                diffs.append(f"{where}{k}: {got!r} against {want!r} (tolerance {TIME_TOL_S} s)")
        elif got != want:
            diffs.append(f"{where}{k}: {got!r} against {want!r}")
    return diffs


def main(argv: list[str]) -> int:
    import tempfile
    if not argv or argv[0] != "record":
        print(__doc__)
        return 2
    pins = json.loads(PIN_FILE.read_text()) if PIN_FILE.exists() else {}
    with tempfile.TemporaryDirectory() as tmp:
        if "--pil" in argv:
            pins["pil:default"] = fly("default", Path(tmp), target="qemu")
        else:
            names = [a for a in argv[1:] if not a.startswith("--")] or FAST + SWEEP
            unknown = sorted(set(names) - set(FAST + SWEEP))
            if unknown:
                print(f"not a pinned scenario: {', '.join(unknown)} (pinned: {', '.join(FAST + SWEEP)})", file=sys.stderr)
                return 2
            for name in names:
                pins[name] = fly(name, Path(tmp))
                print(name, pins[name]["main"]["range_m"], file=sys.stderr)
    PIN_FILE.write_text(json.dumps(pins, indent=1, sort_keys=True) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
