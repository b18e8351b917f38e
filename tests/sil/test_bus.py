"""The python-can `lcm` interface over real LCM, and candump logs decoded with cantools."""
import can
import pytest

from glider_tools.can_codec import Checker, Encoder


def test_two_lcm_buses_exchange_frames_and_drop_their_own(netns):
    a = can.Bus(interface="lcm", channel="TESTBUS", node_id=11)
    b = can.Bus(interface="lcm", channel="TESTBUS", node_id=12)
    try:
        fid, data = Encoder().encode("NAV_DEPTH", {"depth": 12.5, "valid": 1})
        a.send(can.Message(arbitration_id=fid, data=data, is_extended_id=False, timestamp=1.5))
        got = b.recv(timeout=2.0)
        assert got is not None and got.arbitration_id == fid and bytes(got.data) == data
        assert got.timestamp == pytest.approx(1.5)
        assert a.recv(timeout=0.2) is None  # its own frame is not delivered back
        d = Checker().check(got.arbitration_id, bytes(got.data))
        assert d.status == "ok" and d.values["depth"] == pytest.approx(12.5)
        with pytest.raises(can.CanOperationError):
            a.send(can.Message(arbitration_id=0x1234, data=b"", is_extended_id=True))
    finally:
        a.shutdown()
        b.shutdown()


def test_candump_log_round_trip(tmp_path):
    enc = Encoder()
    path = tmp_path / "x.log"
    with can.Logger(str(path)) as log:
        for i in range(20):
            fid, data = enc.encode("NAV_ATTITUDE", {"pitch": -0.3 + 0.01 * i, "pitch_rate": 0.001, "valid": 1})
            log.on_message_received(can.Message(timestamp=i * 0.1, arbitration_id=fid, data=data, is_extended_id=False))
    chk = Checker()
    vals = [chk.check(m.arbitration_id, bytes(m.data)) for m in can.LogReader(str(path))]
    assert [v.status for v in vals] == ["ok"] * 20
    assert vals[7].values["pitch"] == pytest.approx(-0.23, abs=1e-4)


def test_the_recorders_candump_fast_path_writes_what_python_can_writes(tmp_path):
    """Recorder's CandumpWriter.write_frame skips building a Message per frame (10 a step); its
    lines must be python-can's own (on_message_received) for every frame the bus carries: both
    directions, every length, ids up to 0x7FF, a timestamp that goes back (held, as python-can
    does), and the epoch's large absolute times."""
    import random
    from glider_sil.recording import CAN_CHANNEL, CandumpWriter
    rng = random.Random(3)
    frames = []
    t = 1.8e9
    for i in range(300):
        t += rng.choice([0.0, 0.1, 1e-6, -0.05])
        frames.append((t, rng.randrange(0x800), bytes(rng.randrange(256) for _ in range(rng.randrange(9))), rng.random() < 0.5))
    fast, ref = tmp_path / "fast.log", tmp_path / "ref.log"
    with CandumpWriter(str(fast), channel=CAN_CHANNEL) as w:
        for f in frames:
            w.write_frame(*f)
    with can.CanutilsLogWriter(str(ref), channel="vcan0") as w:
        for ts, fid, data, rx in frames:
            w.on_message_received(can.Message(timestamp=ts, arbitration_id=fid, data=data, is_extended_id=False,
                                              channel=CAN_CHANNEL, is_rx=rx, check=False))
    assert fast.read_text() == ref.read_text()
    assert len(fast.read_text().splitlines()) == 300


def test_a_batch_arrives_as_its_frames_in_order_and_a_shared_lcm_keeps_other_channels(netns):
    import lcm
    from glider_sil.bus.lcm_can import MAX_BATCH
    lc = lcm.LCM()
    other = []
    lc.subscribe("OTHER", lambda ch, data: other.append(data))
    a = can.Bus(interface="lcm", channel="TESTBATCH", node_id=21)
    b = can.Bus(interface="lcm", channel="TESTBATCH", node_id=22, lcm_instance=lc)
    try:
        enc = Encoder()
        msgs = [can.Message(arbitration_id=fid, data=data, is_extended_id=False, timestamp=2.0)
                for fid, data in (enc.encode("NAV_DEPTH", {"depth": 1.0 * k, "valid": 1}) for k in range(7))]
        lc.publish("OTHER", b"x")
        a.send_batch(msgs)
        got = [b.recv(timeout=2.0) for _ in msgs]
        assert [bytes(m.data) for m in got] == [bytes(m.data) for m in msgs]  # every frame, in bus order
        assert b.recv(timeout=0.1) is None
        assert other == [b"x"]  # the shared LCM still dispatched the other channel
        with pytest.raises(can.CanOperationError, match="at most"):
            a.send_batch(msgs * (MAX_BATCH // len(msgs) + 1))
        lc.publish("TESTBATCH", b"not a batch")  # garbage on the channel: counted, never a frame
        assert b.recv(timeout=0.3) is None and b.undecodable == 1
    finally:
        a.shutdown()
        b.shutdown()


def test_the_own_batch_filter_reads_the_sender_where_can_batch_t_puts_it():
    from glider_sil.bus.lcm_can import _SENDER, _SENDER_OFFSET
    from gg_lcm import can_batch_t
    m = can_batch_t()
    m.utime, m.sender, m.n_frames, m.frames = 123, -987654321, 0, []
    assert _SENDER.unpack_from(m.encode(), _SENDER_OFFSET)[0] == -987654321
