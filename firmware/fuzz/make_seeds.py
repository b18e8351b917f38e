"""Writes the committed seed corpora of the fuzz targets from the real codecs (cantools through
glider_tools.can_codec, the python-can lcm interface): a few lockstep steps as the plant sends
them, their SLCAN lines, their can_batch_t datagrams.  .venv/bin/python firmware/fuzz/make_seeds.py"""
from pathlib import Path

import can

from glider_sil.bus.lcm_can import encode_batch
from glider_tools.can_codec import Encoder

HERE = Path(__file__).parent / "corpus"


def step_frames(enc: Encoder, k: int, depth: float) -> list[tuple[int, bytes]]:
    return [enc.encode("NAV_DEPTH", {"depth": depth, "valid": 1}, counter=k & 0xF),
            enc.encode("NAV_ATTITUDE", {"pitch": -0.3245, "pitch_rate": 0.001, "valid": 1}, counter=k & 0xF),
            enc.encode("ACT_FEEDBACK", {"mass_position": 0.0266, "pump_volume": -2.434e-4, "valid": 1}, counter=k & 0xF),
            enc.encode("SIM_TICK", {"sim_time_ms": 100 * k, "step": k}, counter=k & 0xF)]


def main() -> None:
    enc = Encoder()
    steps = [f for k in range(6) for f in step_frames(enc, k, 5.0 + 0.015 * k)]
    records = b"".join(bytes((fid & 0xFF, fid >> 8, 8)) + data for fid, data in steps)
    (HERE / "fuzz_lockstep" / "six_steps").write_bytes(records)
    (HERE / "fuzz_lockstep" / "one_step_twice").write_bytes(records[:44] * 2)  # a retransmitted step
    slcan = "".join(f"t{fid:03X}8{data.hex().upper()}\r" for fid, data in steps)
    (HERE / "fuzz_slcan" / "six_steps").write_text("O\rS6\r" + slcan)
    msgs = [can.Message(arbitration_id=fid, data=data, is_extended_id=False) for fid, data in steps[:4]]
    (HERE / "fuzz_batch" / "one_step").write_bytes(encode_batch(msgs, 1))
    (HERE / "fuzz_batch" / "empty_batch").write_bytes(encode_batch([], 2))


if __name__ == "__main__":
    main()
