"""Fault injection, from the scenario's [[faults]] list:
  kind = "drop"    frame = NAME, at_step = K (or probability = P): the frame is not sent
  kind = "corrupt" frame = NAME, at_step / probability: one bit flipped after the CRC
  kind = "delay"   frame = NAME, at_step: sent one step late
  kind = "corrupt_rx" frame = NAME (a firmware frame), at_step: corrupted on its way to the plant
  kind = "nan"     sensor = depth|pitch|pitch_rate, from_step, to_step: the reading is NaN
  kind = "stuck"   sensor = ..., from_step, to_step: the reading freezes
  kind = "spike"   sensor = ..., at_step, value: a one-step offset
  kind = "jam"     actuator = mass|pump, from_step: the actuator freezes
"""
from __future__ import annotations

import random
from dataclasses import dataclass, field

KINDS = {"drop", "corrupt", "delay", "corrupt_rx", "nan", "stuck", "spike", "jam"}
SENSORS = {"depth", "pitch", "pitch_rate"}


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


@dataclass
class FaultInjector:
    faults: list[Fault] = field(default_factory=list)
    seed: int = 0
    injected: dict = field(default_factory=dict)
    _stuck: dict = field(default_factory=dict)

    def __post_init__(self):
        self.rng = random.Random(self.seed + 7919)

    def _count(self, what: str) -> None:
        self.injected[what] = self.injected.get(what, 0) + 1

    def _hits(self, f: Fault, step: int) -> bool:
        if f.at_step is not None:
            return step == f.at_step
        return f.probability > 0 and self.rng.random() < f.probability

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
        return value

    def jammed(self, actuator: str, step: int) -> bool:
        return any(f.kind == "jam" and f.actuator == actuator and step >= f.from_step for f in self.faults)
