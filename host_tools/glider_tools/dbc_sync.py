"""The parts of interfaces/glider.dbc that are mission facts, written from interfaces/mission.toml.

The DBC is the source of the wire format (IDs, bit layouts, scaling, send types). What a mode or
reason number means, which flag a bit is and how long a step lasts belong to the mission spec, so
`glider-tools tables` writes them into the DBC and `make check-generated` fails if they drift:
- GUIDANCE_STATUS's flag signals, one 1-bit signal per flag (bit b of the flag set at bit 8+b),
  each with its doc as the signal comment, so a CAN tool plots each flag on its own;
- the value tables (VAL_) of GUIDANCE_STATUS.mode, GUIDANCE_EVENT.from_mode/to_mode/reason,
  the flag signals, MISSION_HEADER.guidance/steering (the mission's choices) and MISSION_ACK.reason;
- GenMsgCycleTime of every cyclic message: GGCycleSteps x the step.
Everything else in the file is kept byte for byte."""
from __future__ import annotations

import re

from .mission_spec import Spec

STATUS_ID, EVENT_ID = 768, 770
MISSION_HEADER_ID, MISSION_ACK_ID = 1024, 1040
FLAG_BIT0 = 8  # GUIDANCE_STATUS: mode 0..3, dive_index 4..7, the flags 8..23


def flag_signal(name: str) -> str:
    return f"flag_{name.lower()}"


def _owned(line: str) -> bool:
    return (line.startswith(("VAL_ ", 'BA_ "GenMsgCycleTime"'))
            or line.startswith(" SG_ flag_")
            or line.startswith(f"CM_ SG_ {STATUS_ID} flag_"))


def _value_table(frame_id: int, signal: str, names) -> str:
    return f"VAL_ {frame_id} {signal} " + " ".join(f'{i} "{n}"' for i, n in names) + " ;"


def _attr_int(lines: list[str], attr: str, default: int) -> dict[int, int]:
    """{frame_id: value} of a message attribute, the default for every BO_ without one."""
    ids = [int(m.group(1)) for m in (re.match(r"BO_ (\d+) ", ln) for ln in lines) if m]
    out = dict.fromkeys(ids, default)
    for ln in lines:
        m = re.match(rf'BA_ "{attr}" BO_ (\d+) (\d+);', ln)
        if m:
            out[int(m.group(1))] = int(m.group(2))
    return out


def synced(text: str, s: Spec) -> str:
    lines = [ln for ln in text.splitlines() if not _owned(ln)]
    flags = sorted(s.flags.items(), key=lambda kv: kv[1][0])
    # 1. the flag signals at the end of GUIDANCE_STATUS's block
    start = next(i for i, ln in enumerate(lines) if ln.startswith(f"BO_ {STATUS_ID} "))
    end = next(i for i in range(start + 1, len(lines)) if not lines[i].startswith(" SG_ "))
    lines[end:end] = [f' SG_ {flag_signal(n)} : {FLAG_BIT0 + b}|1@1+ (1,0) [0|1] "" PLANT' for n, (b, _) in flags]
    # 2. the flag comments after the last comment
    last_cm = max(i for i, ln in enumerate(lines) if ln.startswith("CM_ "))
    esc = lambda d: d.replace("\\", "/").replace('"', "'")  # noqa: E731  (a DBC string has no escapes)
    lines[last_cm + 1:last_cm + 1] = [f'CM_ SG_ {STATUS_ID} {flag_signal(n)} "{esc(d)}";' for n, (_, d) in flags]
    # 3. cycle times after the last attribute value
    dt_ms = round(s.dt.value * 1000)
    sends = _attr_int(lines, "GenMsgSendType", 0)
    steps = _attr_int(lines, "GGCycleSteps", 1)
    cyclic = [f'BA_ "GenMsgCycleTime" BO_ {i} {steps[i] * dt_ms};' for i in sorted(sends)
              if sends[i] == 0 and steps[i] > 0]
    last_ba = max(i for i, ln in enumerate(lines) if ln.startswith("BA_ "))
    lines[last_ba + 1:last_ba + 1] = cyclic
    # 4. value tables at the end
    while lines and not lines[-1].strip():
        lines.pop()
    modes = list(enumerate(s.modes))
    reasons = list(enumerate(s.reasons))
    lines += ["", _value_table(STATUS_ID, "mode", modes), _value_table(EVENT_ID, "from_mode", modes),
              _value_table(EVENT_ID, "to_mode", modes), _value_table(EVENT_ID, "reason", reasons)]
    lines += [_value_table(STATUS_ID, flag_signal(n), [(0, "clear"), (1, n)]) for n, _ in flags]
    lines += [_value_table(MISSION_HEADER_ID, k, list(enumerate(c.upper() for c in s.mission[k].choices)))
              for k in ("guidance", "steering")]
    lines += [_value_table(MISSION_ACK_ID, "reason", list(enumerate(s.refusals)))]
    return "\n".join(lines) + "\n"
