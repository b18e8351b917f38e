"""Missions uploaded over the bus (issue 12), with the real binaries: the host build on LCM and
the Cortex-M flight image under QEMU on SLCAN get the block glider_tools.mission_block encodes,
answer MISSION_ACK, refuse a corrupt or inconsistent block with its reason and then fly nothing,
and fly a good one. The runner stops a run whose upload is refused before its first step."""
import time

import can
import pytest

from glider_sil import lockstep as plant_lockstep
from glider_sil.netns import private_lcm_url
from glider_sil.result import SilError
from glider_sil.runner import run
from glider_sil.scenario import load_scenario
from glider_sil.targets import PLANT_NODE, start_host, start_qemu, stop
from glider_tools.can_codec import Checker, Encoder, frame_crc
from glider_tools.lcm_open import open_lcm
from glider_tools.mission_block import MissionBlock, decode_ack, encode_block
from glider_tools.mission_spec import spec

MISSION = MissionBlock(waypoints=[(1500.0, 0.0), (1500.0, 1500.0), (0.0, 1500.0)], depth_min=5.0,
                       yos_per_surfacing=3, dives=12)


class Firmware:
    """One firmware (host or qemu) and a python-can bus to it."""

    def __init__(self, target, tmp_path, firmware, flight_image):
        self.enc, self.checker = Encoder(), Checker()
        if target == "host":
            self.held, url = private_lcm_url()
            self.lc = open_lcm(url)
            self.proc = start_host(firmware, url, tmp_path / "fw.log")
            self.bus = can.Bus(interface="lcm", channel="CAN0", lcm_instance=self.lc, node_id=PLANT_NODE)
        else:
            self.held = None
            self.proc, self.bus = start_qemu(flight_image, tmp_path / "fw.log")
        self.step = 0
        time.sleep(0.5)  # let it subscribe (host) or boot (QEMU): these frames are sent once

    def send(self, frames):
        for fid, data in frames:
            self.bus.send(can.Message(arbitration_id=fid, data=data, is_extended_id=False))

    def answers(self, until: str, timeout_s: float = 5.0) -> list:
        """The firmware's checked frames until one named `until` (its name last)."""
        out = []
        for _ in range(400):
            msg = self.bus.recv(timeout=timeout_s)
            assert msg is not None, f"no {until} from the firmware; got {[d.name for d in out]}"
            if msg.arbitration_id == 0 and msg.dlc == 0:
                continue  # slcan's acknowledgement
            d = self.checker.check(msg.arbitration_id, bytes(msg.data))
            assert d.status == "ok", d
            out.append(d)
            if d.name == until:
                return out
        raise AssertionError(f"no {until}")

    def upload(self, frames) -> tuple[bool, str]:
        self.send(frames)
        return decode_ack(self.answers("MISSION_ACK")[-1].values)

    def tick(self) -> list:
        self.send([self.enc.encode("SIM_TICK", {"sim_time_ms": self.step * 100, "step": self.step})])
        self.step += 1
        return [d.name for d in self.answers("STEP_DONE")]

    def close(self):
        self.bus.shutdown()  # before QEMU goes: slcan writes its close command
        stop(self.proc)
        if self.held is not None:
            self.held.close()


@pytest.fixture(params=["host", "qemu"])
def fw(request, firmware, flight_image, tmp_path):
    f = Firmware(request.param, tmp_path, firmware, flight_image)
    yield f
    f.close()


def corrupted(frames, i: int, byte: int, bit: int):
    """Frame i with one bit flipped and its CRC-8 made good: only the block's CRC can see it."""
    fid, data = frames[i]
    d = bytearray(data)
    d[byte] ^= 1 << bit
    d[7] = frame_crc(fid, bytes(d))
    return frames[:i] + [(fid, bytes(d))] + frames[i + 1:]


def test_a_corrupt_then_an_inconsistent_upload_are_refused_then_a_good_one_flies(fw):
    refusals = spec().refusal_texts
    accepted, why = fw.upload(corrupted(encode_block(MISSION, fw.enc), 3, 2, 4))
    assert not accepted and why == refusals[spec().refusals.index("BLOCK_CRC")]
    names = fw.tick()  # a tick while the mission is refused: the refusal again, and nothing flown
    assert names == ["MISSION_ACK", "STEP_DONE"]
    # Consistent frames (the block CRC is right), a mission the rules refuse: the yo band's top
    # below the target depth.
    bad = MissionBlock(**{**MISSION.__dict__, "depth_min": 150.0})
    accepted, why = fw.upload(encode_block(bad, fw.enc))
    assert not accepted and why == refusals[spec().refusals.index("DEPTH_BAND")]
    accepted, why = fw.upload(encode_block(MISSION, fw.enc))
    assert accepted, why
    names = fw.tick()  # the uploaded waypoint mission flies: the rudder and navigation frames too
    for frame in ("CMD_MASS", "CMD_PUMP", "CMD_RUDDER", "GUIDANCE_NAV", "GUIDANCE_DAC", "STEP_DONE"):
        assert frame in names
    # once the mission runs, a new upload is refused
    accepted, why = fw.upload(encode_block(MISSION, fw.enc))
    assert not accepted and why == refusals[spec().refusals.index("STARTED")]


def test_the_runner_stops_a_refused_mission_before_it_flies(firmware, tmp_path, monkeypatch):
    sc = load_scenario("waypoint_short.toml")
    monkeypatch.setattr(plant_lockstep, "mission_block",
                        lambda sc, guidance: MissionBlock(waypoints=[(900.0, 0.0)], depth_min=80.0, target_depth=50.0))
    with pytest.raises(SilError, match="refused the mission upload: depth band empty"):
        run(sc, tmp_path)
    assert not (tmp_path / "summary.json").exists()
