"""The CAN message set of interfaces/glider.dbc, decoded and encoded with cantools, plus the
safety layer the DBC describes: a 4-bit rolling counter and CRC-8 (SAE J1850: poly 0x1D,
init 0xFF, xor-out 0xFF) over the 11-bit ID as two little-endian bytes and data bytes 0..6.
Used by the SIL plant, the CAN log decoder and the firmware's test vectors.

The per-frame path of the lockstep runner is hot (about ten frames per 0.1 s step), so messages
whose signals are all little-endian integers are packed by FastMessage: the bit layout, the
range and cantools' own scaling (Conversion.numeric_scaled_to_raw / raw_to_scaled) come from the
loaded DBC, only the bit packing is done here, 5x faster than Message.encode/decode. Anything
else (big-endian, float, multiplexed) goes through cantools. Tests compare both on every message.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field

import cantools

from .vehicle import REPO_ROOT

DBC_PATH = REPO_ROOT / "interfaces" / "glider.dbc"


def crc8_j1850_bitwise(data: bytes) -> int:
    """The definition, a bit at a time (the reference the table is tested against)."""
    crc = 0xFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def _crc8_table() -> tuple:
    table = []
    for i in range(256):
        crc = i
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
        table.append(crc)
    return tuple(table)


_CRC8_TABLE = _crc8_table()


def crc8_j1850(data: bytes) -> int:
    crc = 0xFF
    for b in data:
        crc = _CRC8_TABLE[crc ^ b]
    return crc ^ 0xFF


_ID_CRC: dict[int, int] = {}  # frame id -> the CRC register after its two ID bytes (the same for every frame)


def frame_crc(frame_id: int, data: bytes) -> int:
    """crc8_j1850(frame_id as two little-endian bytes + data[:7]), the ID bytes' part computed once per id."""
    crc = _ID_CRC.get(frame_id)
    if crc is None:
        crc = 0xFF
        for b in frame_id.to_bytes(2, "little"):
            crc = _CRC8_TABLE[crc ^ b]
        _ID_CRC[frame_id] = crc
    for b in data[:7]:
        crc = _CRC8_TABLE[crc ^ b]
    return crc ^ 0xFF


@functools.lru_cache(maxsize=4)
def load_db(path: str = str(DBC_PATH)) -> cantools.database.can.Database:
    try:
        return cantools.database.load_file(path)
    except FileNotFoundError:
        raise FileNotFoundError(f"DBC file not found: {path}") from None


def max_counter_jump(db) -> int:
    """The DBC's GGMaxCounterJump: the largest counter jump a receiver accepts (frames lost)."""
    return int(db.dbc.attributes["GGMaxCounterJump"].value)


def is_safety(msg) -> bool:
    names = {s.name for s in msg.signals}
    return "counter" in names and "crc" in names


class FastMessage:
    """encode/decode of one DBC message with the semantics of cantools' Message.encode(strict=True,
    scaling=True) and Message.decode(decode_choices=False), for little-endian integer signals."""

    def __init__(self, msg):
        self.msg = msg
        self.name, self.frame_id, self.length = msg.name, msg.frame_id, msg.length
        self.safety = is_safety(msg)
        self._sigs = []
        # value-table names a caller may give instead of the number (as cantools accepts)
        self._choice = {sg.name: {str(n): k for k, n in sg.choices.items()} for sg in msg.signals if sg.choices}
        for sg in msg.signals:
            tol = abs(sg.conversion.scale) * 1e-6  # cantools' range tolerance
            lo = -float("inf") if sg.minimum is None else sg.minimum - tol
            hi = float("inf") if sg.maximum is None else sg.maximum + tol
            self._sigs.append((sg.name, sg.start, (1 << sg.length) - 1, sg.is_signed, 1 << (sg.length - 1),
                               sg.conversion.numeric_scaled_to_raw, sg.conversion.raw_to_scaled, lo, hi))

    @staticmethod
    def supports(msg) -> bool:
        return (not msg.is_multiplexed() and msg.length <= 8
                and all(sg.byte_order == "little_endian" and not sg.conversion.is_float for sg in msg.signals))

    def encode(self, values: dict) -> bytes:
        word = 0
        for name, start, mask, _signed, _sign, to_raw, _to_scaled, lo, hi in self._sigs:
            v = values[name]
            if isinstance(v, str):
                try:
                    v = self._choice[name][v]
                except KeyError:
                    raise cantools.database.EncodeError(f'signal "{name}" of "{self.name}" has no value "{v}"') from None
            if not lo <= v <= hi:
                if v != v:
                    raise ValueError(f'signal "{name}" of "{self.name}" is NaN')
                raise cantools.database.EncodeError(
                    f'signal "{name}" value {v} outside [{lo:g}, {hi:g}] in message "{self.name}"')
            word |= (to_raw(v) & mask) << start
        return word.to_bytes(self.length, "little")

    def decode(self, data: bytes) -> dict:
        word = int.from_bytes(data, "little")
        out = {}
        for name, start, mask, signed, sign, _to_raw, to_scaled, _lo, _hi in self._sigs:
            raw = (word >> start) & mask
            if signed and raw & sign:
                raw -= mask + 1
            out[name] = to_scaled(raw, False)
        return out


class _CantoolsMessage(FastMessage):
    """The same interface through cantools itself (for messages FastMessage does not pack)."""

    def __init__(self, msg):
        self.msg = msg
        self.name, self.frame_id, self.length = msg.name, msg.frame_id, msg.length
        self.safety = is_safety(msg)

    def encode(self, values: dict) -> bytes:
        return self.msg.encode(values, strict=True, scaling=True)

    def decode(self, data: bytes) -> dict:
        return self.msg.decode(bytes(data), decode_choices=False)


@functools.lru_cache(maxsize=8)
def _codecs(db) -> tuple[dict, dict]:
    by_name, by_id = {}, {}
    for m in db.messages:
        c = FastMessage(m) if FastMessage.supports(m) else _CantoolsMessage(m)
        by_name[m.name], by_id[m.frame_id] = c, c
    return by_name, by_id


def codec_by_name(db, name: str) -> FastMessage:
    try:
        return _codecs(db)[0][name]
    except KeyError:
        raise KeyError(f"no message {name!r} in the DBC") from None


class Encoder:
    """Encodes messages by name; safety frames get the next counter and their CRC."""

    def __init__(self, db=None):
        self.db = db or load_db()
        self.counters: dict[int, int] = {}
        self._by_name: dict[str, tuple] = {}  # name -> (codec, every signal at 0): looked up once

    def encode(self, name: str, values: dict, counter: int | None = None) -> tuple[int, bytes]:
        known = self._by_name.get(name)
        if known is None:
            codec = codec_by_name(self.db, name)
            known = self._by_name[name] = (codec, dict.fromkeys(codec.msg.signal_tree, 0))
        msg, zeros = known
        vals = zeros.copy()
        vals.update(values)
        if msg.safety:
            if counter is None:
                counter = self.counters.get(msg.frame_id, 15)
                counter = (counter + 1) & 0xF
            self.counters[msg.frame_id] = counter
            vals["counter"], vals["crc"] = counter, 0
        data = msg.encode(vals)
        if msg.safety:
            data = data[:7] + bytes((frame_crc(msg.frame_id, data),))
        return msg.frame_id, data


@dataclass
class RxStats:
    ok: int = 0
    bad_crc: int = 0
    repeat: int = 0
    gap: int = 0
    out_of_sequence: int = 0
    unknown_id: int = 0
    bad_length: int = 0

    def as_dict(self) -> dict:
        return dict(self.__dict__)


@dataclass
class Decoded:
    name: str | None
    values: dict
    status: str  # "ok", "bad_crc", "repeat", "out_of_sequence", "unknown_id", "bad_length"


@dataclass
class Checker:
    """Decodes received frames, rejecting bad CRCs, repeated and out-of-sequence counters. A counter
    that jumps by 2..MAX_COUNTER_JUMP (frames lost) is counted as a gap and the frame accepted."""
    db: cantools.database.can.Database = field(default_factory=load_db)
    stats: RxStats = field(default_factory=RxStats)
    last: dict = field(default_factory=dict)

    def __post_init__(self):
        self.max_jump = max_counter_jump(self.db)

    def check(self, frame_id: int, data: bytes) -> Decoded:
        msg = _codecs(self.db)[1].get(frame_id)
        if msg is None:
            self.stats.unknown_id += 1
            return Decoded(None, {}, "unknown_id")
        if len(data) != msg.length:
            self.stats.bad_length += 1
            return Decoded(msg.name, {}, "bad_length")
        values = msg.decode(data)
        if msg.safety:
            if frame_crc(frame_id, data) != data[7]:
                self.stats.bad_crc += 1
                return Decoded(msg.name, values, "bad_crc")
            c, prev = int(values["counter"]), self.last.get(frame_id)
            self.last[frame_id] = c
            jump = None if prev is None else (c - prev) & 0xF
            if jump == 0:
                self.stats.repeat += 1
                return Decoded(msg.name, values, "repeat")
            if jump is not None and jump > 1:  # frames lost: this one is good (AUTOSAR E2E "some lost")
                self.stats.gap += 1
                if jump > self.max_jump:  # too far: maybe an old frame; rejected, resynchronised
                    self.stats.out_of_sequence += 1
                    return Decoded(msg.name, values, "out_of_sequence")
        self.stats.ok += 1
        return Decoded(msg.name, values, "ok")
