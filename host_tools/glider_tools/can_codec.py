"""The CAN message set of interfaces/glider.dbc, decoded and encoded with cantools, plus the
safety layer the DBC describes: a 4-bit rolling counter and CRC-8 (SAE J1850: poly 0x1D,
init 0xFF, xor-out 0xFF) over the 11-bit ID as two little-endian bytes and data bytes 0..6.
Used by the SIL plant, the CAN log decoder and the firmware's test vectors.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field

import cantools

from .vehicle import REPO_ROOT

DBC_PATH = REPO_ROOT / "interfaces" / "glider.dbc"


def crc8_j1850(data: bytes) -> int:
    crc = 0xFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def frame_crc(frame_id: int, data: bytes) -> int:
    return crc8_j1850(frame_id.to_bytes(2, "little") + bytes(data[:7]))


@functools.lru_cache(maxsize=4)
def load_db(path: str = str(DBC_PATH)) -> cantools.database.can.Database:
    try:
        return cantools.database.load_file(path)
    except FileNotFoundError:
        raise FileNotFoundError(f"DBC file not found: {path}") from None


def is_safety(msg) -> bool:
    names = {s.name for s in msg.signals}
    return "counter" in names and "crc" in names


class Encoder:
    """Encodes messages by name; safety frames get the next counter and their CRC."""

    def __init__(self, db=None):
        self.db = db or load_db()
        self.counters: dict[int, int] = {}

    def encode(self, name: str, values: dict, counter: int | None = None) -> tuple[int, bytes]:
        msg = self.db.get_message_by_name(name)
        vals = {s.name: 0 for s in msg.signals}
        vals.update(values)
        if is_safety(msg):
            if counter is None:
                counter = self.counters.get(msg.frame_id, 15)
                counter = (counter + 1) & 0xF
            self.counters[msg.frame_id] = counter
            vals["counter"], vals["crc"] = counter, 0
        data = bytearray(msg.encode(vals, strict=True, scaling=True))
        if is_safety(msg):
            data[7] = frame_crc(msg.frame_id, data)
        return msg.frame_id, bytes(data)


@dataclass
class RxStats:
    ok: int = 0
    bad_crc: int = 0
    repeat: int = 0
    gap: int = 0
    unknown_id: int = 0
    bad_length: int = 0

    def as_dict(self) -> dict:
        return dict(self.__dict__)


@dataclass
class Decoded:
    name: str | None
    values: dict
    status: str  # "ok", "bad_crc", "repeat", "gap", "unknown_id", "bad_length"


@dataclass
class Checker:
    """Decodes received frames, rejecting bad CRCs, repeated and out-of-sequence counters."""
    db: cantools.database.can.Database = field(default_factory=load_db)
    stats: RxStats = field(default_factory=RxStats)
    last: dict = field(default_factory=dict)

    def check(self, frame_id: int, data: bytes) -> Decoded:
        try:
            msg = self.db.get_message_by_frame_id(frame_id)
        except KeyError:
            self.stats.unknown_id += 1
            return Decoded(None, {}, "unknown_id")
        if len(data) != msg.length:
            self.stats.bad_length += 1
            return Decoded(msg.name, {}, "bad_length")
        values = msg.decode(bytes(data), decode_choices=False)
        if is_safety(msg):
            if frame_crc(frame_id, data) != data[7]:
                self.stats.bad_crc += 1
                return Decoded(msg.name, values, "bad_crc")
            c, prev = int(values["counter"]), self.last.get(frame_id)
            self.last[frame_id] = c
            if prev is not None and c == prev:
                self.stats.repeat += 1
                return Decoded(msg.name, values, "repeat")
            if prev is not None and c != (prev + 1) & 0xF:
                self.stats.gap += 1  # resynchronised on this frame, which is still rejected
                return Decoded(msg.name, values, "gap")
        self.stats.ok += 1
        return Decoded(msg.name, values, "ok")
