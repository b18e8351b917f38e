"""The next mission's priors from the last deployment's log: what the firmware learnt of itself.

The firmware sends GUIDANCE_ID every GGCycleSteps steps (interfaces/glider.dbc): its identified
drag and ballast with their sigmas, in MISSION_PRIORS' layout, and whether they may be carried over;
and half a cycle later GUIDANCE_POLAR, the polar's shape it flies (K and the lift slope: a polar
fit's, or its own priors'), in MISSION_POLAR's. A log from before GUIDANCE_POLAR gives the first four
keys only (the next mission flies the file's shape).
This reads them from a CAN log (candump .log, Vector .asc, .blf: what a glider's logger records, the
Cortex-M image's only record) or a SIL run's LCM log (its CAN0 channel), takes the last valid frame
(or the last at or before a time), widens the sigmas for what changed since (fouling, a payload: in
quadrature, as fractions of the file's C_D0 and in m^3), and writes a scenario's [priors] table,
each value within the mission spec's prior_* range. Frames that fail their CRC or counter are
counted and never used. The values are fractions of the vehicle file the firmware was built with:
priors for another vehicle are the file's business (`glider-tools tables` stamps it), not the log's.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from pathlib import Path

from ..mission_spec import spec

FRAME, POLAR_FRAME = "GUIDANCE_ID", "GUIDANCE_POLAR"
KEYS = ("drag", "drag_sigma", "ballast", "ballast_sigma")  # the [priors] keys: the spec's prior_<key>
POLAR_KEYS = ("K", "K_sigma", "lift", "lift_sigma")        # and GUIDANCE_POLAR's (MISSION_POLAR's)
_UPLOADED_IN = {FRAME: "MISSION_PRIORS", POLAR_FRAME: "MISSION_POLAR"}
CAN_SUFFIXES = (".log", ".asc", ".blf")


class PriorsError(ValueError):
    """A log that yields no priors: missing, unreadable, without a valid GUIDANCE_ID, out of range."""


@dataclass
class Frames:
    rows: list          # (time_s, values) of each GUIDANCE_ID that passed its CRC and counter, in order
    rejected: int = 0   # GUIDANCE_ID and GUIDANCE_POLAR frames that did not
    polar: list = field(default_factory=list)  # (time_s, values) of each GUIDANCE_POLAR that passed


def read_frames(path: str | Path) -> Frames:
    path = Path(path)
    if not path.exists():
        raise PriorsError(f"{path}: log not found")
    if path.suffix == ".lcmlog":
        from .logs import LogError, read_log
        try:
            t = read_log(path, {"CAN0"})
        except LogError as e:
            raise PriorsError(str(e)) from None
        rows = t.rows.get("CAN0", [])
        mine = [r for r in rows if r["message"] == FRAME]
        polar = [r for r in rows if r["message"] == POLAR_FRAME]
        return Frames([(r["log_time_s"], {k: r[k] for k in (*KEYS, "valid")}) for r in mine if r["status"] == "ok"],
                      sum(r["status"] != "ok" for r in mine + polar),
                      [(r["log_time_s"], {k: r[k] for k in (*POLAR_KEYS, "valid")}) for r in polar if r["status"] == "ok"])
    if path.suffix not in CAN_SUFFIXES:
        raise PriorsError(f"{path}: expected a CAN log ({', '.join(CAN_SUFFIXES)}) or a SIL run's .lcmlog")
    import can

    from ..can_codec import Checker
    checker, fid, pid = Checker(_db()), _frame_id(FRAME), _frame_id(POLAR_FRAME)
    out = Frames([])
    try:
        for msg in can.LogReader(str(path)):
            if msg.is_error_frame or msg.arbitration_id not in (fid, pid):
                continue
            d = checker.check(msg.arbitration_id, bytes(msg.data))
            if d.status == "ok":
                (out.rows if msg.arbitration_id == fid else out.polar).append((msg.timestamp, d.values))
            else:
                out.rejected += 1
    except (ValueError, IndexError) as e:
        raise PriorsError(f"{path}: unreadable after {len(out.rows)} {FRAME} frames: {e}") from None
    return out


@functools.cache
def _db():
    from ..can_codec import load_db
    return load_db()


def _frame_id(name: str) -> int:
    return _db().get_message_by_name(name).frame_id


def _lsb(key: str) -> float:
    frame = _UPLOADED_IN[POLAR_FRAME if key in POLAR_KEYS else FRAME]
    return _db().get_message_by_name(frame).get_signal_by_name(key).scale


def priors_from(frames: Frames, at: float | None = None, widen_drag: float = 0.0,
                widen_ballast: float = 0.0, source: str = "the log") -> dict:
    """The [priors] of the last frame (at or before `at` s), its sigmas widened in quadrature and
    rounded up to MISSION_PRIORS' LSB (so the upload carries what is written), and what was done."""
    if not (widen_drag >= 0.0 and widen_ballast >= 0.0):
        raise PriorsError("--widen-drag and --widen-ballast must be zero or more")
    rows = [r for r in frames.rows if at is None or r[0] <= at]
    if not rows:
        raise PriorsError(f"{source}: no {FRAME} frame" + (f" at or before t = {at} s" if at is not None else "")
                          + f" ({frames.rejected} rejected): not a gliderguide firmware's bus, or one from before "
                            f"{FRAME}")
    t, last = rows[-1]
    if not last["valid"]:
        valid = [r[0] for r in rows if r[1]["valid"]]
        raise PriorsError(f"{source}: the last {FRAME} ({when(t)}) is not valid (the estimator had diverged): "
                          "nothing to carry over" + (f"; the last valid one is at {when(valid[-1])} (--at {valid[-1]})"
                                                     if valid else ""))
    out, notes = {}, []
    values = {k: (float(last[k]), widen_drag if k == "drag_sigma" else widen_ballast) for k in KEYS}
    polar = [r for r in frames.polar if at is None or r[0] <= at]
    if polar and polar[-1][1]["valid"]:  # its shape too (not widened: fouling is drag)
        values |= {k: (float(polar[-1][1][k]), 0.0) for k in POLAR_KEYS}
    elif polar:
        notes.append(f"the last {POLAR_FRAME} is not valid: the polar's shape is left to the file's")
    for key, (v, widen) in values.items():
        if key.endswith("_sigma"):
            lsb = _lsb(key)
            v = math.ceil(round(math.hypot(v, widen) / lsb, 6)) * lsb
        p = spec().mission[f"prior_{key}"]
        if key.endswith("_sigma") and v < p.min:
            notes.append(f"{key} {v:g} raised to the mission spec's least, {p.min:g}")
            v = p.min
        elif key.endswith("_sigma") and v > p.max:
            notes.append(f"{key} {v:g} (saturated in the frame) lowered to the mission spec's most, {p.max:g}")
            v = p.max
        elif not p.min <= v <= p.max:
            raise PriorsError(f"{source}: learnt {key} {v:g} is outside the mission spec's prior_{key} range "
                              f"[{p.min:g}, {p.max:g}]: not a vehicle this firmware's file describes")
        out[key] = float(f"{v:.6g}")  # the LSB's grid, without the float noise of raw * scale
    return {"priors": out, "time_s": t, "frames": len(frames.rows), "rejected": frames.rejected, "notes": notes}


def when(t: float) -> str:
    """A log time as a reader wants it: a CAN logger's (UTC epoch seconds) as UTC, a SIL run's as s."""
    if t > 1e9:
        import datetime
        return datetime.datetime.fromtimestamp(t, datetime.timezone.utc).isoformat(timespec="seconds")
    return f"t = {t:.1f} s"


def priors_toml(result: dict, source: str, widen_drag: float, widen_ballast: float) -> str:
    p = result["priors"]
    head = [f"# Priors for the next mission: what the firmware had learnt at {when(result['time_s'])} of "
            f"{source} ({FRAME}{' and ' + POLAR_FRAME if 'K' in p else ''}, {result['frames']} frames, {result['rejected']} rejected),",
            f"# sigmas widened by {widen_drag:g} (drag, a fraction of the file's C_D0) and {widen_ballast:g} m^3 "
            "(ballast) in quadrature."] + [f"# {n}" for n in result["notes"]]
    return "\n".join(head + ["[priors]"] + [f"{k} = {v:.6g}" for k, v in p.items()]) + "\n"
