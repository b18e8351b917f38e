"""A python-can bus interface that carries raw CAN frames on an LCM channel: how the firmware
process and the plant meet on machines without SocketCAN. Registered under the `can.interface`
entry point as `lcm`, so `can.Bus(interface="lcm", channel="CAN0")` works like any other bus.

LCM delivers a process's own messages back to it; every frame carries the sender's node id and
a bus drops its own. Type: interfaces/lcm/can_frame_t.lcm.
"""
from __future__ import annotations

import collections
import random

import can
import lcm

from gg_lcm import can_frame_t


class LcmBus(can.BusABC):
    def __init__(self, channel: str = "CAN0", lcm_url: str | None = None, node_id: int | None = None, **kwargs):
        super().__init__(channel=channel, **kwargs)
        self.channel = channel
        self.channel_info = f"LCM channel {channel}"
        self.node_id = random.getrandbits(62) if node_id is None else int(node_id)
        try:
            self._lc = lcm.LCM(lcm_url) if lcm_url else lcm.LCM()
        except RuntimeError as e:
            raise can.CanInitializationError(
                f"cannot open LCM ({e}); is multicast routed on loopback? "
                "(ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo)") from None
        self._queue: collections.deque = collections.deque()
        self._sub = self._lc.subscribe(channel, self._on_frame)

    def _on_frame(self, _channel, data):
        m = can_frame_t.decode(data)
        if m.sender == self.node_id:
            return
        self._queue.append(can.Message(timestamp=m.utime / 1e6, arbitration_id=m.id, is_extended_id=False,
                                       dlc=m.dlc, data=bytes(m.data[:max(0, min(m.dlc, 8))]),
                                       is_error_frame=m.is_error, channel=self.channel, is_rx=True))

    def _recv_internal(self, timeout):
        if not self._queue:
            if timeout is None:
                while not self._queue:
                    self._lc.handle()
            else:
                self._lc.handle_timeout(max(0, int(timeout * 1000)))
        return (self._queue.popleft() if self._queue else None), False

    def send(self, msg: can.Message, timeout=None) -> None:
        if msg.is_extended_id or msg.dlc > 8:
            raise can.CanOperationError("the gliderguide bus is classic CAN with 11-bit IDs")
        m = can_frame_t()
        m.utime = int(round((msg.timestamp or 0.0) * 1e6))
        m.sender = self.node_id
        m.id = msg.arbitration_id
        m.dlc = msg.dlc
        m.data = bytes(msg.data).ljust(8, b"\0")
        m.is_error = msg.is_error_frame
        self._lc.publish(self.channel, m.encode())

    def shutdown(self) -> None:
        try:
            self._lc.unsubscribe(self._sub)
        finally:
            super().shutdown()
