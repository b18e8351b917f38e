"""CAN logs written by python-can decode to the values that were encoded; problems are counted."""
import can
import pytest

from glider_tools.can_codec import DBC_PATH, Encoder
from glider_tools.telemetry.can_decode import CanLogError, decode


@pytest.mark.parametrize("suffix", [".log", ".asc"])
def test_decode_round_trip_and_counts(tmp_path, suffix):
    enc = Encoder()
    path = tmp_path / f"bus{suffix}"
    with can.Logger(str(path)) as w:
        for k in range(50):
            fid, data = enc.encode("ACT_FEEDBACK", {"mass_position": 0.001 * k, "pump_volume": -2e-4, "valid": 1})
            if k == 10:
                data = bytes([data[0] ^ 1]) + data[1:]     # corrupted on the wire
            if k == 20:
                continue                                  # lost: the next one shows a gap
            w.on_message_received(can.Message(timestamp=k * 0.1, arbitration_id=fid, data=data, is_extended_id=False))
        w.on_message_received(can.Message(timestamp=6.0, arbitration_id=0x7AB, data=b"\0" * 8, is_extended_id=False))
    out_csv = tmp_path / "sig.csv"
    r = decode(path, DBC_PATH, out_csv)
    assert r["frames"] == 50 and r["bad_crc"] == 1 and r["unknown_ids"] == ["0x7AB"]
    assert r["gap"] == 2  # after the corrupted frame, and after the lost one
    rows = out_csv.read_text().splitlines()
    assert len(rows) == 51
    assert "mass_position" in rows[0]
    line = next(x for x in rows if x.startswith("3.0") or x.startswith("3.00"))
    assert "0.03" in line


def test_bad_inputs(tmp_path):
    with pytest.raises(CanLogError, match="DBC file not found"):
        decode(tmp_path / "x.log", tmp_path / "missing.dbc")
    with pytest.raises(CanLogError, match="CAN log not found"):
        decode(tmp_path / "x.log", DBC_PATH)
    bad = tmp_path / "x.txt"
    bad.write_text("hello")
    with pytest.raises(CanLogError, match="candump"):
        decode(bad, DBC_PATH)
