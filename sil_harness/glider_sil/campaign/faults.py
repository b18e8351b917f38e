"""`glider-sil faults`: the fault library (sil_harness/faults/library.toml) flown as a campaign,
one member per named case on the default mission, and judged case by case in OUT/faults.md and
OUT/faults.json:

- outcome: COMPLETE, or ABORT with its reason, and whether the glider surfaced; a case passes
  only if it completed, or aborted and surfaced, unless the library says why physics forbids it;
- no stall at speed (|alpha| beyond stall above 0.15 m/s, metrics.py);
- 0 NaN and 0 out-of-limit commands (every CMD_MASS and CMD_PUMP audited on the plant's side);
- the frames add up: every frame the plant put on the bus is counted by the firmware (accepted or
  rejected with a reason), except at most those sent before a (re)started firmware first answered
  (it may not have been listening yet); every corruption injected on either side is a CRC failure
  counted by the receiver;
- the logs are complete (summary.json, run.lcmlog, can.log and firmware.log, none empty)."""
from __future__ import annotations

import copy
import json
import math
import tomllib
from pathlib import Path

from ..report import abort_reason
from ..scenario import SCENARIO_DIR
from .execute import load_records
from .spec import FAULT_LIBRARY, Campaign, Member, apply_faults, fault_library

LOGS = ("summary.json", "run.lcmlog", "can.log", "firmware.log")


def fault_campaign(quick: bool = False, base: Path = SCENARIO_DIR / "default.toml") -> Campaign:
    lib = fault_library()
    base_doc = tomllib.loads(base.read_text())
    members = []
    for case, entry in lib.items():
        if quick and not entry.get("quick"):
            continue
        doc = copy.deepcopy(base_doc)
        apply_faults(doc, case, lib, f"{FAULT_LIBRARY}: {case}")
        doc["name"] = f"faults-{case}"
        members.append(Member(doc["name"], doc, {"case": case}))
    return Campaign("faults-quick" if quick else "faults", str(FAULT_LIBRARY), str(base), 0, "none", 900.0,
                    ["case"], members)


def _outcome(s: dict) -> str:
    if s.get("aborted"):
        return f"ABORT ({abort_reason(s)})"
    return s["mode_changes"][-1]["mode"] if s.get("mode_changes") else "?"


def frames_add_up(s: dict) -> tuple[bool, str]:
    fw, plant = s["firmware_rx"], s["plant_rx"]
    counted = sum(v for k, v in fw.items() if k != "gap")
    sent = s["plant_tx"]["frames"]
    unheard = s["plant_tx"].get("before_first_answer", 0)  # a process not yet listening
    inj = s.get("faults") or {}
    corrupt = sum(n for k, n in inj.items() if k.startswith("corrupt:"))
    corrupt_rx = sum(n for k, n in inj.items() if k.startswith("corrupt_rx:"))
    dropped = sum(n for k, n in inj.items() if k.startswith("drop:"))
    ok = sent - unheard <= counted <= sent and fw["bad_crc"] == corrupt and plant["bad_crc"] == corrupt_rx
    text = (f"plant sent {sent}, firmware counted {counted} ({fw['gap']} gaps for {dropped} dropped"
            + (f"; {sent - counted} of the {unheard} sent before a firmware answered unheard" if counted != sent else "")
            + "); "
            f"corrupted {corrupt} -> firmware CRC {fw['bad_crc']}; corrupted {corrupt_rx} -> plant CRC {plant['bad_crc']}")
    return ok, text


def judge(rec: dict, entry: dict) -> dict:
    row = {"case": rec["values"]["case"], "description": entry.get("description", ""), "status": rec["status"]}
    s = rec.get("summary")
    if s is None:
        return row | {"pass": False, "outcome": f"run {rec['status']}: {rec.get('reason', '')}"}
    run_dir = Path(rec["run_dir"])
    logs_ok = all((run_dir / f).exists() and (run_dir / f).stat().st_size > 0 for f in LOGS)
    frames_ok, frames = frames_add_up(s)
    audit = s["command_audit"]
    bad_commands = audit["non_finite"] + audit["out_of_limits"]
    outcome = _outcome(s)
    ended_well = outcome == "COMPLETE" or (s["aborted"] and s["surfaced"])
    physics = entry.get("physics")
    row |= {"outcome": outcome, "surfaced": s["surfaced"], "stalled": s["stalled"],
            "max_alpha_deg": math.degrees(s["max_alpha"]), "commands": audit["commands"],
            "bad_commands": bad_commands, "frames_ok": frames_ok, "frames": frames, "logs_ok": logs_ok,
            "physics": physics, "weight_dropped_at_s": s.get("weight_dropped_at_s"),
            "ended": s.get("ended"), "run_dir": rec["run_dir"]}
    row["pass"] = ((ended_well or physics is not None) and not s["stalled"] and bad_commands == 0
                   and frames_ok and logs_ok)
    return row


def write_fault_report(c: Campaign, out: Path) -> list[dict]:
    lib = fault_library()
    rows = [judge(rec, lib[rec["values"]["case"]]) for rec in load_records(c, out).values()]
    (out / "faults.json").write_text(json.dumps(rows, indent=2))
    passed = sum(r["pass"] for r in rows)
    lines = [f"# Fault campaign `{c.name}`", "",
             f"{len(rows)} cases from `{FAULT_LIBRARY.name}` on `{Path(c.base).name}`; {passed} pass, "
             f"{len(rows) - passed} do not. A case passes when it ends COMPLETE, or ABORT and surfaced (or physics "
             "forbids it, as its note says), with no stall at speed, no NaN or out-of-limit command, frames "
             "that add up on both sides and complete logs.", "",
             "| case | outcome | surfaced | max alpha at speed | stall | bad commands | frames add up | logs | pass |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "max_alpha_deg" not in r:
            lines.append(f"| `{r['case']}` | {r['outcome']} | - | - | - | - | - | - | **no** |")
            continue
        lines.append(f"| `{r['case']}` | {r['outcome']} | {'yes' if r['surfaced'] else 'no'} | "
                     f"{r['max_alpha_deg']:.1f} deg | {'STALL' if r['stalled'] else 'no'} | "
                     f"{r['bad_commands']} of {r['commands']} | {'yes' if r['frames_ok'] else 'NO'} | "
                     f"{'yes' if r['logs_ok'] else 'NO'} | {'yes' if r['pass'] else '**no**'} |")
    lines += ["", "## Cases", ""]
    for r in rows:
        lines.append(f"- `{r['case']}`: {r['description']}." + (f" Frames: {r['frames']}." if "frames" in r else "")
                     + (f" Physics: {r['physics']}." if r.get("physics") else "")
                     + (f" Drop weight released at {r['weight_dropped_at_s']:.0f} s."
                        if r.get("weight_dropped_at_s") is not None else ""))
    (out / "faults.md").write_text("\n".join(lines) + "\n")
    return rows
