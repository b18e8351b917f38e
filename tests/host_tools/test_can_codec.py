"""The runner's fast CAN codec against cantools itself, on every message of the DBC."""
import random

import cantools
import pytest

from glider_tools.can_codec import (Checker, Encoder, FastMessage, codec_by_name, crc8_j1850, crc8_j1850_bitwise,
                                    frame_crc, load_db)


def _random_values(msg, rng):
    import math
    vals = {}
    for sg in msg.signals:
        lo, hi = (-(1 << (sg.length - 1)), (1 << (sg.length - 1)) - 1) if sg.is_signed else (0, (1 << sg.length) - 1)
        c = sg.conversion  # any raw value the field holds inside the signal's [min|max] (the DBC may narrow it)
        if sg.minimum is not None:
            lo = max(lo, math.ceil((sg.minimum - c.offset) / c.scale - 1e-9))
        if sg.maximum is not None:
            hi = min(hi, math.floor((sg.maximum - c.offset) / c.scale + 1e-9))
        k = rng.randint(lo, hi)
        vals[sg.name] = sg.conversion.raw_to_scaled(k, False)
        if rng.random() < 0.5 and not isinstance(vals[sg.name], int):  # and off the LSB grid
            vals[sg.name] = min(max(vals[sg.name] + rng.uniform(-0.49, 0.49) * sg.conversion.scale, sg.minimum),
                                sg.maximum)
    return vals


def test_every_message_of_the_dbc_is_packed_by_the_fast_path():
    db = load_db()
    assert all(FastMessage.supports(m) for m in db.messages)


@pytest.mark.parametrize("name", [m.name for m in load_db().messages])
def test_fast_codec_bytes_and_values_equal_cantools(name):
    db, rng = load_db(), random.Random(hash(name) & 0xFFFF)
    msg, fast = db.get_message_by_name(name), codec_by_name(load_db(), name)
    for _ in range(500):
        vals = _random_values(msg, rng)
        data = msg.encode(vals, strict=True, scaling=True)
        assert fast.encode(vals) == data, vals
        want, got = msg.decode(data, decode_choices=False), fast.decode(data)
        assert got == pytest.approx(want, rel=0, abs=1e-12)
        assert [type(v) for v in got.values()] == [type(v) for v in want.values()]


def test_fast_codec_rejects_what_cantools_rejects():
    db = load_db()
    msg, fast = db.get_message_by_name("NAV_DEPTH"), codec_by_name(db, "NAV_DEPTH")
    for bad in (645.5, -10.2):
        with pytest.raises(cantools.database.EncodeError):
            msg.encode({"depth": bad, "valid": 1, "counter": 0, "crc": 0}, strict=True)
        with pytest.raises(cantools.database.EncodeError, match="depth"):
            fast.encode({"depth": bad, "valid": 1, "counter": 0, "crc": 0})
    with pytest.raises(ValueError, match="NaN"):
        fast.encode({"depth": float("nan"), "valid": 1, "counter": 0, "crc": 0})
    with pytest.raises(KeyError, match="NO_SUCH"):
        codec_by_name(db, "NO_SUCH")


def test_crc_table_equals_the_bitwise_definition():
    rng = random.Random(7)
    assert crc8_j1850(b"123456789") == crc8_j1850_bitwise(b"123456789") == 0x4B  # SAE J1850 check value
    for _ in range(2000):
        data = bytes(rng.randrange(256) for _ in range(rng.randrange(0, 12)))
        assert crc8_j1850(data) == crc8_j1850_bitwise(data)
        fid = rng.randrange(0x800)  # the frame CRC (its ID part cached per id) is the definition's too
        assert frame_crc(fid, data) == crc8_j1850_bitwise(fid.to_bytes(2, "little") + data[:7])


def test_encoder_and_checker_round_trip_with_counter_and_crc():
    enc, chk = Encoder(), Checker()
    for k in range(20):
        fid, data = enc.encode("CMD_MASS", {"mass_position": 0.001 * k, "step": k})
        assert data[7] == frame_crc(fid, data)
        d = chk.check(fid, data)
        assert d.status == "ok" and d.values["counter"] == (k & 0xF)
        assert d.values["mass_position"] == pytest.approx(0.001 * k, abs=5e-6)
    assert chk.stats.ok == 20
