"""Writes the committed seed corpora of the fuzz targets from the real codecs (cantools through
glider_tools.can_codec, the python-can lcm interface): a few lockstep steps as the plant sends
them, their SLCAN lines, their can_batch_t datagrams.  .venv/bin/python firmware/fuzz/make_seeds.py"""
from pathlib import Path

import can

from glider_sil.bus.lcm_can import encode_batch
from glider_tools.can_codec import Encoder
from glider_tools.mission_block import MissionBlock, encode_block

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
    # Mission uploads (fuzz_mission's records: kind, bytes 0..5, option; fuzz_lockstep's frames)
    kinds = {0x400: 0, 0x401: 1, 0x403: 2, 0x402: 3, 0x404: 5}  # fuzz_mission's kind of each frame ID; 4 is a tick
    missions = {"three_waypoints": MissionBlock(waypoints=[(1500.0, 0.0), (1500.0, 1500.0), (0.0, 1500.0)],
                                                yos_per_surfacing=3, dives=12),
                "vertical_plane": MissionBlock(target_depth=60.0, dives=2, guidance="ldmax")}
    (HERE / "fuzz_mission").mkdir(exist_ok=True)
    for name, m in missions.items():
        block = encode_block(m, Encoder())
        recs = b"".join(bytes((kinds[fid],)) + data[:6] + bytes((1 if fid == 0x400 else 0,)) for fid, data in block)
        (HERE / "fuzz_mission" / name).write_bytes(recs + bytes((4,)) + bytes(7) + bytes((4,)) + bytes(7))
    upload = encode_block(missions["three_waypoints"], enc)
    frames = b"".join(bytes((fid & 0xFF, fid >> 8, 8)) + data for fid, data in upload)
    (HERE / "fuzz_lockstep" / "upload_then_steps").write_bytes(frames + records)


if __name__ == "__main__":
    main()
