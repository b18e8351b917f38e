"""A mission as the frames that upload it (interfaces/glider.dbc: MISSION_HEADER, MISSION_BAND,
MISSION_PRIORS, MISSION_POLAR, MISSION_WAYPOINT; the firmware answers MISSION_ACK). The layout,
scaling and value tables are the DBC's, encoded by cantools; the block CRC is the DBC's
CRC-16/CCITT-FALSE over bytes 0..3 of the header and bytes 0..5 of the band, of the priors, of the
polar and of each waypoint in index order.
The firmware's decoder is firmware/bus/mission_upload.cpp; its unit tests decode blocks this module
wrote (generated/can_vectors.hpp)."""
from __future__ import annotations

import binascii
from dataclasses import dataclass, field

from .can_codec import Encoder, load_db
from .mission_spec import spec

HEADER, BAND, PRIORS, POLAR, WAYPOINT, ACK = ("MISSION_HEADER", "MISSION_BAND", "MISSION_PRIORS", "MISSION_POLAR",
                                             "MISSION_WAYPOINT", "MISSION_ACK")
# MissionBlock's prior fields (the mission spec's prior_* keys) and the signals that carry them, the
# key less its prefix: in MISSION_PRIORS (drag, ballast) or MISSION_POLAR (K, lift), whichever has it
_PRIOR_KEYS = [k for k in spec().mission if k.startswith("prior_")]


def _prior_signals(frame: str) -> dict[str, str]:
    names = {s.name for s in load_db().get_message_by_name(frame).signals}
    return {k: k.removeprefix("prior_") for k in _PRIOR_KEYS if k.removeprefix("prior_") in names}


PRIOR_SIGNALS, POLAR_SIGNALS = _prior_signals(PRIORS), _prior_signals(POLAR)
if sorted(PRIOR_SIGNALS | POLAR_SIGNALS) != sorted(_PRIOR_KEYS):
    raise RuntimeError(f"interfaces/mission.toml's prior_* keys {_PRIOR_KEYS} are not all MISSION_PRIORS or MISSION_POLAR "
                       f"signals of interfaces/glider.dbc")
PAYLOAD = 6  # data bytes 0..5 carry the signals (6: counter, 7: CRC-8)


def crc16_ccitt(data: bytes, crc: int = 0xFFFF) -> int:
    """CRC-16/CCITT-FALSE (binascii's crc_hqx is this CRC with the register given)."""
    return binascii.crc_hqx(data, crc)


@dataclass
class MissionBlock:
    """What a mission upload carries; the defaults are the mission spec's default mission."""
    target_depth: float = field(default_factory=lambda: spec().mission["target_depth"].value)
    dives: int = field(default_factory=lambda: spec().mission["dives"].value)
    guidance: str = field(default_factory=lambda: spec().mission["guidance"].value)
    waypoints: list = field(default_factory=list)  # [(east_m, north_m), ...]
    depth_min: float = field(default_factory=lambda: spec().mission["depth_min"].value)
    yos_per_surfacing: int = field(default_factory=lambda: spec().mission["yos_per_surfacing"].value)
    capture_radius: float = field(default_factory=lambda: spec().mission["capture_radius"].value)
    steering: str = field(default_factory=lambda: spec().mission["steering"].value)
    identify_polar: bool = field(default_factory=lambda: spec().mission["identify_polar"].value)
    # What the vehicle is believed to be at the start: the identification's priors (mission spec prior_*)
    prior_drag: float = field(default_factory=lambda: spec().mission["prior_drag"].value)
    prior_drag_sigma: float = field(default_factory=lambda: spec().mission["prior_drag_sigma"].value)
    prior_ballast: float = field(default_factory=lambda: spec().mission["prior_ballast"].value)
    prior_ballast_sigma: float = field(default_factory=lambda: spec().mission["prior_ballast_sigma"].value)
    prior_K: float = field(default_factory=lambda: spec().mission["prior_K"].value)
    prior_K_sigma: float = field(default_factory=lambda: spec().mission["prior_K_sigma"].value)
    prior_lift: float = field(default_factory=lambda: spec().mission["prior_lift"].value)
    prior_lift_sigma: float = field(default_factory=lambda: spec().mission["prior_lift_sigma"].value)
    version: int = field(default_factory=lambda: spec().params["mission_format_version"].value)


def _choice(key: str, value: str) -> int:
    choices = spec().mission[key].choices
    if value not in choices:
        raise ValueError(f"mission {key} {value!r} is not one of {choices}")
    return choices.index(value)


def block_values(m: MissionBlock) -> list[tuple[str, dict]]:
    """The block's messages as (name, signal values) in sending order, without the block CRC."""
    header = {"version": m.version, "waypoints": len(m.waypoints), "guidance": _choice("guidance", m.guidance),
              "steering": _choice("steering", m.steering), "dives": m.dives, "yos": m.yos_per_surfacing,
              "identify_polar": int(m.identify_polar)}
    out = [(HEADER, header), (BAND, {"depth_min": m.depth_min, "depth_max": m.target_depth,
                                     "capture_radius": m.capture_radius}),
           (PRIORS, {sig: getattr(m, key) for key, sig in PRIOR_SIGNALS.items()}),
           (POLAR, {sig: getattr(m, key) for key, sig in POLAR_SIGNALS.items()})]
    out += [(WAYPOINT, {"index": i, "east": e, "north": n}) for i, (e, n) in enumerate(m.waypoints)]
    return out


def block_crc(header_bytes: bytes, payloads: list[bytes]) -> int:
    crc = crc16_ccitt(header_bytes[:4])
    for p in payloads:
        crc = crc16_ccitt(p[:PAYLOAD], crc)
    return crc


def encode_block(m: MissionBlock, enc: Encoder | None = None) -> list[tuple[int, bytes]]:
    """The block as (frame id, data) in sending order, header first; `enc` numbers the frames (its
    rolling counters go on: an upload sent again is new frames, not repeats)."""
    enc = enc or Encoder()
    db = enc.db
    msgs = block_values(m)
    for name, values in msgs:  # cantools refuses what does not fit its signal (range, choice)
        msg = db.get_message_by_name(name)
        for s in msg.signals:
            if s.name in values and not s.minimum <= values[s.name] <= s.maximum:
                raise ValueError(f"{name}.{s.name} = {values[s.name]!r} is outside the DBC's [{s.minimum}, {s.maximum}]")
    header_msg = db.get_message_by_name(HEADER)
    header_bytes = header_msg.encode({s.name: 0 for s in header_msg.signals} | msgs[0][1])
    rest = [enc.encode(name, values) for name, values in msgs[1:]]
    crc = block_crc(header_bytes, [d for _, d in rest])
    return [enc.encode(HEADER, msgs[0][1] | {"block_crc": crc})] + rest


def decode_ack(values: dict) -> tuple[bool, str]:
    """(accepted, the reason's text) of a MISSION_ACK's decoded signals."""
    r = int(values["reason"])
    return r == 0, spec().refusal_text(r)


def accepted_mission(frames) -> MissionBlock | None:
    """The mission a recorded bus says was flown: the block of the last MISSION_ACK that accepted
    one (matched by its block CRC), from decoded frames [(message name, signal values), ...] in
    bus order (a log's CAN0 rows, can_decode's output). None if no upload was accepted."""
    frames = list(frames)
    acks = [i for i, (name, v) in enumerate(frames) if name == ACK and int(v.get("reason", -1)) == 0]
    if not acks:
        return None
    crc = int(frames[acks[-1]][1]["block_crc"])
    heads = [i for i in range(acks[-1]) if frames[i][0] == HEADER and int(frames[i][1]["block_crc"]) == crc]
    if not heads:
        return None
    h = frames[heads[-1]][1]
    s = spec().mission
    m = MissionBlock(dives=int(h["dives"]), yos_per_surfacing=int(h["yos"]), version=int(h["version"]),
                     identify_polar=bool(_raw(h["identify_polar"])),
                     guidance=s["guidance"].choices[int(_raw(h["guidance"]))],
                     steering=s["steering"].choices[int(_raw(h["steering"]))])
    wps: dict[int, tuple[float, float]] = {}
    for name, v in frames[heads[-1] + 1:acks[-1]]:
        if name == HEADER:
            break
        if name == BAND:
            m.depth_min, m.target_depth, m.capture_radius = v["depth_min"], v["depth_max"], v["capture_radius"]
        elif name in (PRIORS, POLAR):
            for key, sig in (PRIOR_SIGNALS if name == PRIORS else POLAR_SIGNALS).items():
                setattr(m, key, float(v[sig]))
        elif name == WAYPOINT:
            wps[int(v["index"])] = (float(v["east"]), float(v["north"]))
    m.waypoints = [wps[i] for i in range(int(h["waypoints"])) if i in wps]
    return m


def _raw(value) -> int:
    """A signal with a value table decodes to its name (cantools' NamedSignalValue): its number."""
    return int(getattr(value, "value", value))
