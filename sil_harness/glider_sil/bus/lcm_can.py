"""A python-can bus interface that carries raw CAN frames on an LCM channel: how the firmware
process and the plant meet on machines without SocketCAN. Registered under the `can.interface`
entry point as `lcm`, so `can.Bus(interface="lcm", channel="CAN0")` works like any other bus.

Every LCM message on the channel is a batch of frames (interfaces/lcm/can_batch_t.lcm):
`send(msg)` sends a batch of one, `send_batch(msgs)` puts several frames on the bus at one
instant in one datagram (the lockstep runner sends a step's frames so), and received batches
come out of `recv()` frame by frame, in order.

LCM delivers a process's own messages back to it; every batch carries the sender's node id and
a bus drops its own. `lcm_instance` lets a bus share an open `lcm.LCM` with other subscriptions
(one socket, and messages of all channels dispatched in the order they were sent).
"""
from __future__ import annotations

import collections
import random
import struct

import can
import lcm

from gg_lcm import can_batch_t, can_frame_t

MAX_BATCH = 64
_SENDER = struct.Struct(">q")  # can_batch_t: 8-byte fingerprint, int64 utime, int64 sender, ...
_SENDER_OFFSET = 16


def _frame_t(msg: can.Message, sender: int) -> can_frame_t:
    """The can_frame_t of one python-can message."""
    if msg.is_extended_id or msg.dlc > 8:
        raise can.CanOperationError("the gliderguide bus is classic CAN with 11-bit IDs")
    m = can_frame_t()
    m.utime = int(round((msg.timestamp or 0.0) * 1e6))
    m.sender = sender
    m.id = msg.arbitration_id
    m.dlc = msg.dlc
    m.data = bytes(msg.data).ljust(8, b"\0")
    m.is_error = msg.is_error_frame
    return m


def encode_batch(msgs, sender: int) -> bytes:
    """The can_batch_t datagram of frames put on the bus at one instant (also what a log records)."""
    if len(msgs) > MAX_BATCH:
        raise can.CanOperationError(f"a batch holds at most {MAX_BATCH} frames, not {len(msgs)}")
    b = can_batch_t()
    b.frames = [_frame_t(m, sender) for m in msgs]
    b.n_frames = len(b.frames)
    b.sender = sender
    b.utime = b.frames[-1].utime if b.frames else 0
    return b.encode()


class LcmBus(can.BusABC):
    def __init__(self, channel: str = "CAN0", lcm_url: str | None = None, node_id: int | None = None,
                 lcm_instance: lcm.LCM | None = None, **kwargs):
        super().__init__(channel=channel, **kwargs)
        self.channel = channel
        self.channel_info = f"LCM channel {channel}"
        self.node_id = random.getrandbits(62) if node_id is None else int(node_id)
        if lcm_instance is not None:
            self._lc = lcm_instance
        else:
            try:
                self._lc = lcm.LCM(lcm_url) if lcm_url else lcm.LCM()
            except RuntimeError as e:
                raise can.CanInitializationError(
                    f"cannot open LCM ({e}); is multicast routed on loopback? "
                    "(ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo)") from None
        self._queue: collections.deque = collections.deque()
        self.undecodable = 0  # LCM messages on the channel that are not a can_batch_t
        self._sub = self._lc.subscribe(channel, self._on_batch)

    def _on_batch(self, _channel, data):
        if len(data) >= _SENDER_OFFSET + 8 and _SENDER.unpack_from(data, _SENDER_OFFSET)[0] == self.node_id:
            return  # our own batch, looped back: not worth decoding
        try:  # a wrong fingerprint raises ValueError, a short body struct.error
            b = can_batch_t.decode(data)
        except (ValueError, struct.error):
            self.undecodable += 1
            return
        if b.sender == self.node_id:
            return
        if any(not 0 <= m.dlc <= 8 for m in b.frames):
            self.undecodable += 1
            return
        for m in b.frames:
            n = max(0, min(m.dlc, 8))
            self._queue.append(can.Message(timestamp=m.utime / 1e6, arbitration_id=m.id, is_extended_id=False,
                                           dlc=n, data=bytes(m.data[:n]), is_error_frame=m.is_error,
                                           channel=self.channel, is_rx=True))

    def _recv_internal(self, timeout):
        if not self._queue:
            try:
                if timeout is None:
                    while not self._queue:
                        self._lc.handle()
                else:
                    self._lc.handle_timeout(max(0, int(timeout * 1000)))
            except OSError:  # select() interrupted by a signal (EINTR): nothing received this time
                pass
        return (self._queue.popleft() if self._queue else None), False

    def send_batch(self, msgs) -> bytes:
        """Puts the frames on the bus at one instant, in order, as one LCM message. Returns it."""
        data = encode_batch(msgs, self.node_id)
        self._lc.publish(self.channel, data)
        return data

    def send(self, msg: can.Message, timeout=None) -> None:
        self.send_batch([msg])

    def shutdown(self) -> None:
        try:
            self._lc.unsubscribe(self._sub)
        finally:
            super().shutdown()
