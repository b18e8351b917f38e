"""The flight image under QEMU talks SLCAN on its UART: python-can's `slcan` bus (over a TCP
socket to QEMU's serial port, loopback only) runs lockstep steps against it."""
import subprocess
import time

import can

from glider_sil.targets import qemu_command, reserve_port
from glider_tools.can_codec import Checker, Encoder


def test_flight_image_runs_lockstep_over_slcan(arm_elves):
    held = reserve_port()  # the port stays ours until QEMU has bound it too (no bind/close race)
    port = held.getsockname()[1]
    qemu = subprocess.Popen(qemu_command(arm_elves["fw"], port), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    bus = None
    try:
        for _ in range(50):  # wait for QEMU's socket
            try:
                bus = can.Bus(interface="slcan", channel=f"socket://127.0.0.1:{port}", sleep_after_open=0)
                break
            except (can.CanError, OSError):
                time.sleep(0.1)
        held.close()
        assert bus is not None, "QEMU serial socket did not open"
        enc, chk = Encoder(), Checker()
        done_steps = []
        for step in range(20):
            t = 0.1 * step
            frames = [enc.encode("NAV_DEPTH", {"depth": 5.0 + 0.014 * step, "valid": 1}),
                      enc.encode("NAV_ATTITUDE", {"pitch": -0.3245, "pitch_rate": 0.0, "valid": 1}),
                      enc.encode("ACT_FEEDBACK", {"mass_position": 0.0266, "pump_volume": -2.434e-4, "valid": 1}),
                      enc.encode("SIM_TICK", {"sim_time_ms": int(t * 1000), "step": step})]
            for fid, data in frames:
                bus.send(can.Message(arbitration_id=fid, data=data, is_extended_id=False))
            deadline = time.monotonic() + 5.0
            seen = set()
            while time.monotonic() < deadline:
                m = bus.recv(timeout=0.5)
                if m is None or m.arbitration_id == 0 or len(m.data) != 8:
                    continue  # python-can's slcan also returns acknowledgements (see notes)
                d = chk.check(m.arbitration_id, bytes(m.data))
                assert d.status == "ok", d
                seen.add(d.name)
                if d.name == "STEP_DONE" and int(d.values["step"]) == step:
                    done_steps.append(step)
                    break
            assert {"CMD_MASS", "CMD_PUMP", "GUIDANCE_STATUS", "GUIDANCE_EST", "STEP_DONE"} <= seen, (step, seen)
        assert done_steps == list(range(20))
        assert chk.stats.bad_crc == 0 and chk.stats.gap == 0
    finally:
        if bus is not None:
            bus.shutdown()
        qemu.terminate()
        qemu.wait(timeout=5)
