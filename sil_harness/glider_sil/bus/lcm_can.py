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
# The wire layout of can_batch_t and can_frame_t (interfaces/lcm/*.lcm) for the lockstep's hot path:
# a step's batch packed and unpacked in one struct call each, instead of lcm-gen's object and BytesIO
# per frame. The generated code stays the definition: the fingerprint is its own, and
# _check_fast_layout() compares both codings at import (a changed .lcm fails loudly here).
_HEAD = struct.Struct(">8sqqh")    # fingerprint, utime, sender, n_frames
_FRAME = struct.Struct(">qqib8s?")  # utime, sender, id, dlc, data[8], is_error
_FINGERPRINT = can_batch_t._get_packed_fingerprint()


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


def encode_batch_lcm_gen(msgs, sender: int) -> bytes:
    """encode_batch through the generated can_batch_t (the definition the fast path is checked against)."""
    b = can_batch_t()
    b.frames = [_frame_t(m, sender) for m in msgs]
    b.n_frames = len(b.frames)
    b.sender = sender
    b.utime = b.frames[-1].utime if b.frames else 0
    return b.encode()


def encode_batch(msgs, sender: int) -> bytes:
    """The can_batch_t datagram of frames put on the bus at one instant (also what a log records)."""
    if len(msgs) > MAX_BATCH:
        raise can.CanOperationError(f"a batch holds at most {MAX_BATCH} frames, not {len(msgs)}")
    parts, utime = [], 0
    for m in msgs:
        if m.is_extended_id or m.dlc > 8:
            raise can.CanOperationError("the gliderguide bus is classic CAN with 11-bit IDs")
        utime = int(round((m.timestamp or 0.0) * 1e6))
        parts.append(_FRAME.pack(utime, sender, m.arbitration_id, m.dlc, bytes(m.data), bool(m.is_error_frame)))
    return _HEAD.pack(_FINGERPRINT, utime, sender, len(parts)) + b"".join(parts)


def decode_batch(data: bytes) -> tuple[int, list]:
    """(sender, [(utime, sender, id, dlc, data8, is_error), ...]) of a can_batch_t datagram, as the
    generated decode reads it: ValueError for another type's fingerprint, struct.error for a body
    shorter than its n_frames (a negative n_frames is no frames, trailing bytes are ignored)."""
    if data[:8] != _FINGERPRINT:
        raise ValueError("Decode error")
    _fingerprint, _utime, sender, n = _HEAD.unpack_from(data, 0)
    n = max(n, 0)
    end = _HEAD.size + n * _FRAME.size
    if len(data) < end:
        raise struct.error(f"can_batch_t: {n} frames need {end} bytes, the datagram has {len(data)}")
    return sender, list(_FRAME.iter_unpack(data[_HEAD.size:end]))


def _check_fast_layout() -> None:
    msgs = [can.Message(timestamp=12.3456789, arbitration_id=0x7A5, data=b"\x01\x02\x03", is_extended_id=False),
            can.Message(timestamp=0.1, arbitration_id=0x100, data=bytes(range(8)), is_extended_id=False,
                        is_error_frame=True)]
    data = encode_batch(msgs, -42)
    ref = can_batch_t.decode(data)
    sender, frames = decode_batch(data)
    if data != encode_batch_lcm_gen(msgs, -42) or sender != ref.sender or frames != [
            (f.utime, f.sender, f.id, f.dlc, bytes(f.data), f.is_error) for f in ref.frames]:
        raise RuntimeError("lcm_can: the fast can_batch_t layout no longer matches interfaces/lcm (regenerate and "
                           "update _HEAD/_FRAME)")


_check_fast_layout()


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
            sender, frames = decode_batch(data)
        except (ValueError, struct.error):
            self.undecodable += 1
            return
        if sender == self.node_id:
            return
        if any(not 0 <= f[3] <= 8 for f in frames):
            self.undecodable += 1
            return
        for utime, _sender, fid, dlc, payload, is_error in frames:
            self._queue.append(can.Message(timestamp=utime / 1e6, arbitration_id=fid, is_extended_id=False,
                                           dlc=dlc, data=payload[:dlc], is_error_frame=is_error,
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
