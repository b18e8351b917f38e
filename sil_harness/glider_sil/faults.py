"""Fault injection, from the scenario's [[faults]] list:
  kind = "drop"    frame = NAME (a plant frame), at_step = K or probability = P: the frame is not sent
  kind = "corrupt" frame = NAME, at_step / probability: one bit flipped after the CRC
  kind = "delay"   frame = NAME, at_step / probability: sent one step late
  kind = "corrupt_rx" frame = NAME (a firmware frame), at_step / probability: corrupted on its way to the plant
  kind = "nan"     sensor = depth|pitch|pitch_rate, from_step, to_step: the reading is NaN
  kind = "stuck"   sensor = ..., from_step, to_step: the reading freezes
  kind = "spike"   sensor = ..., at_step, value: a one-step offset
  kind = "drift"   sensor = ..., from_step, to_step, value: the reading drifts by `value` per
                   second from from_step on (and keeps what it drifted after to_step)
  kind = "jam"     actuator = mass|pump|rudder, from_step, to_step: the actuator freezes
  kind = "restart" at_step: the firmware is killed (a reset: no state survives) and started
                   again before step K (host target)
Frame faults with a probability act inside [from_step, to_step]. Every field is checked
(Fault.from_toml): a fault that names no real frame, sensor or actuator, or could never fire, is
refused with its key.
"""
from __future__ import annotations

import random
from dataclasses import dataclass, field

KINDS = {"drop", "corrupt", "delay", "corrupt_rx", "nan", "stuck", "spike", "drift", "jam", "restart"}
SENSORS = {"depth", "pitch", "pitch_rate", "heading"}
ACTUATORS = {"mass", "pump", "rudder"}
TX_KINDS, RX_KINDS, SENSOR_KINDS = {"drop", "corrupt", "delay"}, {"corrupt_rx"}, {"nan", "stuck", "spike", "drift"}
_FIELDS = {"kind", "frame", "sensor", "actuator", "at_step", "from_step", "to_step", "probability", "value"}


class FaultError(ValueError):
    """A [[faults]] entry that cannot be injected; the message names the key."""


@dataclass
class Fault:
    kind: str
    frame: str | None = None
    sensor: str | None = None
    actuator: str | None = None
    at_step: int | None = None
    from_step: int = 0
    to_step: int = 1 << 30
    probability: float = 0.0
    value: float = 0.0

    @classmethod
    def from_toml(cls, d, where: str) -> "Fault":
        """A checked fault from one TOML table; FaultError names `where`.key on any problem."""
        import math

        from glider_tools.can_codec import load_db
        if not isinstance(d, dict):
            raise FaultError(f"{where}: must be a table ([[faults]]), got {d!r}")
        for k in d:
            if k not in _FIELDS:
                raise FaultError(f"{where}.{k}: unknown key")
        for k in ("kind", "frame", "sensor", "actuator"):
            if k in d and not isinstance(d[k], str):
                raise FaultError(f"{where}.{k}: must be a name, got {d[k]!r}")
        kind = d.get("kind")
        if kind not in KINDS:
            raise FaultError(f"{where}.kind: must be one of {sorted(KINDS)}, got {kind!r}")
        for k in ("at_step", "from_step", "to_step"):
            if k in d and (isinstance(d[k], bool) or not isinstance(d[k], int) or d[k] < 0):
                raise FaultError(f"{where}.{k}: must be a step number >= 0, got {d[k]!r}")
        for k in ("probability", "value"):
            if k in d and (isinstance(d[k], bool) or not isinstance(d[k], (int, float)) or not math.isfinite(d[k])):
                raise FaultError(f"{where}.{k}: must be a finite number, got {d[k]!r}")
        f = cls(**{k: (float(v) if k in ("probability", "value") else v) for k, v in d.items()})
        if not 0.0 <= f.probability <= 1.0:
            raise FaultError(f"{where}.probability: must be in [0, 1], got {f.probability}")
        if f.from_step > f.to_step:
            raise FaultError(f"{where}: from_step {f.from_step} is after to_step {f.to_step}")
        if kind in TX_KINDS | RX_KINDS:
            sender = "PLANT" if kind in TX_KINDS else "FIRMWARE"
            names = sorted(m.name for m in load_db().messages if m.senders == [sender])
            if f.frame not in names:
                raise FaultError(f"{where}.frame: a {kind} fault needs a frame the {sender.lower()} sends, "
                                 f"one of {names}; got {f.frame!r}")
            if f.at_step is None and f.probability == 0.0:
                raise FaultError(f"{where}: a {kind} fault needs at_step or a probability > 0 (it would never fire)")
        if kind in SENSOR_KINDS and f.sensor not in SENSORS:
            raise FaultError(f"{where}.sensor: must be one of {sorted(SENSORS)}, got {f.sensor!r}")
        if kind == "spike" and f.at_step is None:
            raise FaultError(f"{where}.at_step: a spike needs the step it happens at")
        if kind == "restart" and f.at_step is None:
            raise FaultError(f"{where}.at_step: a restart needs the step it happens before")
        if kind == "drift" and f.value == 0.0:
            raise FaultError(f"{where}.value: a drift needs its rate per second (it would never drift)")
        if kind == "jam" and f.actuator not in ACTUATORS:
            raise FaultError(f"{where}.actuator: must be one of {sorted(ACTUATORS)}, got {f.actuator!r}")
        return f


@dataclass
class FaultInjector:
    faults: list[Fault] = field(default_factory=list)
    seed: int = 0
    dt: float = 0.1  # s per step (a drift's value is per second)
    injected: dict = field(default_factory=dict)
    _stuck: dict = field(default_factory=dict)
    _fired: set = field(default_factory=set)

    def __post_init__(self):
        self.rng = random.Random(self.seed + 7919)

    def _count(self, what: str) -> None:
        self.injected[what] = self.injected.get(what, 0) + 1

    def _hits(self, f: Fault, step: int) -> bool:
        if f.at_step is not None:  # one frame at that step (a retransmission of it is not hit again)
            if step != f.at_step or id(f) in self._fired:
                return False
            self._fired.add(id(f))
            return True
        return f.from_step <= step <= f.to_step and f.probability > 0 and self.rng.random() < f.probability

    def frame_action(self, name: str, step: int) -> str:
        """'send', 'drop', 'corrupt' or 'delay' for this frame at this step."""
        for f in self.faults:
            if f.frame == name and f.kind in ("drop", "corrupt", "delay") and self._hits(f, step):
                self._count(f"{f.kind}:{name}")
                return f.kind
        return "send"

    def outgoing(self, name: str, data: bytes, step: int) -> tuple[str, bytes]:
        """A plant frame on its way out: ('send' | 'drop' | 'delay', the bytes to send); a
        corrupted frame is sent with one bit flipped after its CRC was computed."""
        action = self.frame_action(name, step)
        if action == "corrupt":
            return "send", bytes((data[0] ^ 0x04,)) + data[1:]
        return action, data

    def incoming(self, name: str, data: bytearray, step: int) -> bytearray:
        """A firmware frame on its way to the plant: one bit flipped by a corrupt_rx fault."""
        for f in self.faults:
            if f.frame == name and f.kind == "corrupt_rx" and self._hits(f, step):
                self._count(f"corrupt_rx:{name}")
                data = bytearray(data)
                data[1] ^= 0x10
                break
        return data

    def sensor(self, name: str, value: float, step: int) -> float:
        for f in self.faults:
            if f.sensor != name:
                continue
            if f.kind == "nan" and f.from_step <= step <= f.to_step:
                self._count(f"nan:{name}")
                return float("nan")
            if f.kind == "stuck" and f.from_step <= step <= f.to_step:
                self._count(f"stuck:{name}")
                return self._stuck.setdefault(name, value)
            if f.kind == "spike" and step == f.at_step:
                self._count(f"spike:{name}")
                return value + f.value
            if f.kind == "drift" and step >= f.from_step:
                if step <= f.to_step:
                    self._count(f"drift:{name}")
                return value + f.value * (min(step, f.to_step) - f.from_step) * self.dt
        return value

    def restart_due(self, step: int) -> bool:
        """True once, before the step a restart fault names."""
        for f in self.faults:
            if f.kind == "restart" and self._hits(f, step):
                self._count("restart:firmware")
                return True
        return False

    def jammed(self, actuator: str, step: int) -> bool:
        jam = any(f.kind == "jam" and f.actuator == actuator and f.from_step <= step <= f.to_step for f in self.faults)
        if jam:
            self._count(f"jam:{actuator}")  # steps jammed
        return jam
