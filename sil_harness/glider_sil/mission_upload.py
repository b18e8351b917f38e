"""The scenario's mission, uploaded to the firmware over the bus before the first step (issue 12):
the host build and the Cortex-M flight image fly the same scenario file from the same frames
(glider_tools.mission_block encodes them from the DBC). The firmware answers MISSION_ACK; a
refusal stops the run with its reason, before anything is flown."""
from __future__ import annotations

import dataclasses
import time

import can

from glider_tools.mission_block import ACK, MissionBlock, decode_ack, encode_block

from .result import SilError

RESEND_S = 0.5  # s of wall time without MISSION_ACK before the block is sent again (fresh counters)


def mission_block(sc, guidance: str) -> MissionBlock:
    """What the scenario asks the firmware to fly."""
    m, p = sc.mission, sc.priors
    return MissionBlock(target_depth=sc.target_depth, dives=sc.dives, guidance=guidance,
                        waypoints=list(m.waypoints), depth_min=m.depth_min, yos_per_surfacing=m.yos_per_surfacing,
                        capture_radius=m.capture_radius_m, steering=m.steering, identify_polar=m.identify_polar,
                        **{f"prior_{k}": v for k, v in dataclasses.asdict(p).items()})


def upload(ls, block: MissionBlock, timeout_s: float, t: float = 0.0) -> dict:
    """Sends the block on ls's bus until the firmware answers (ls: the PlantLockstep); returns the
    MISSION_ACK's values if accepted (t: the sim time to stamp the frames with), raises SilError with the firmware's reason if refused or
    unanswered. The frames go into the run's recordings like every frame of the run."""
    deadline = time.perf_counter() + timeout_s
    while True:
        frames = [can.Message(timestamp=t, arbitration_id=fid, data=data, is_extended_id=False)
                  for fid, data in encode_block(block, ls.enc)]
        ls.put_on_bus(frames)
        resend_at = time.perf_counter() + RESEND_S
        while time.perf_counter() < min(resend_at, deadline):
            msg = ls.bus.recv(timeout=0.05)
            if msg is None:
                if ls.fw.poll() is not None:
                    raise SilError(f"firmware {ls.exited_how()} during the mission upload, before step 0")
                continue
            if msg.arbitration_id == 0 and msg.dlc == 0:
                continue  # slcan's acknowledgements
            msg.timestamp = t
            ls.rec.frame(msg, from_firmware=True)
            d = ls.checker.check(msg.arbitration_id, bytes(msg.data))
            if d.status != "ok" or d.name != ACK:
                continue
            accepted, why = decode_ack(d.values)
            if accepted:
                return d.values
            raise SilError(f"the firmware refused the mission upload: {why}")
        if time.perf_counter() >= deadline:
            raise SilError(f"firmware did not acknowledge the mission upload within {timeout_s:g} s: it never "
                           "answered, and no step 0 was sent")
