"""MAVProxy, a real ground station, against the bridge (issue 16): it sees our mode names, fetches
every parameter, and its stream requests are answered; and without our MAVProxy module it still
never names our modes as ArduSub's, nor reports a fence breach we do not have."""
import re
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from glider_tools.mission_spec import spec
from glider_tools.telemetry.mavlink_params import parameters
from glider_tools.vehicle import DEFAULT_VEHICLE

MAVPROXY = Path(sys.executable).with_name("mavproxy.py")
ARDUSUB_NAMES = ("STABILIZE", "ACRO", "ALT_HOLD", "AUTO", "GUIDED", "CIRCLE", "POSHOLD", "MANUAL")
pytestmark = pytest.mark.skipif(not MAVPROXY.exists(), reason="MAVProxy is installed by make setup")


def _free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def session(log, state: Path, with_module: bool, linger_s: float = 3.0) -> tuple[str, dict]:
    """MAVProxy listening, the bridge streaming the log to it; returns MAVProxy's output and the
    bridge's JSON (what it answered)."""
    import json
    port = _free_udp_port()
    state.mkdir()
    cmd = [sys.executable, str(MAVPROXY), f"--master=udpin:127.0.0.1:{port}", "--non-interactive",
           "--dialect=development", f"--state-basedir={state}"]
    if with_module:
        cmd.append("--load-module=glider_tools.telemetry.mavproxy_modes")
    mp = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, text=True)
    try:
        time.sleep(2.0)  # MAVProxy is listening (its import takes about a second)
        bridge = subprocess.run([sys.executable, "-m", "glider_tools.cli", "telemetry", "mavlink", "--log", str(log),
                                 "--to", f"udpout:127.0.0.1:{port}", "--speed", "40", "--linger", str(linger_s), "--json"],
                                capture_output=True, text=True, timeout=120)
        assert bridge.returncode == 0, bridge.stderr
    finally:
        mp.terminate()
        out, _ = mp.communicate(timeout=30)
    return out, json.loads(bridge.stdout)


def test_mavproxy_shows_our_modes_and_gets_its_parameters_and_streams(netns, dive_log, tmp_path):
    # MAVProxy asks for its streams every 15 s of wall time once it knows the vehicle: the session
    # lingers past the first request
    out, answered = session(dive_log, tmp_path / "state", with_module=True, linger_s=14.0)
    assert "mavproxy_modes: system 1 has 9 modes: " + ", ".join(spec().modes) in out, out
    for name in ("GLIDE_DOWN", "PULLUP", "GLIDE_UP"):
        assert f"{name}> " in out, out                     # MAVProxy's prompt names the mode
    # and its spoken announcement (at most one per 2 s of wall time: the log flies by at 40x)
    assert re.search(r"\bMode (DIVE|GLIDE_DOWN|PULLUP|GLIDE_UP)\n", out), out
    assert "AP: mode GLIDE_DOWN" in out                    # and the STATUSTEXT of the change
    want = parameters(DEFAULT_VEHICLE, spec())
    assert f"Received {len(want)} parameters" in out, out
    saved = dict(line.split()[:2] for line in (tmp_path / "state" / "mav.parm").read_text().splitlines() if line)
    assert len(saved) == len(want)
    # pymavlink's mavparm.save writes a float as "%f", six decimals: 5e-7 is the file's own
    # resolution (PRM_BALLAST_WALK, 2e-8 m^3/sqrt(s), is saved as 0.000000)
    assert all(float(saved[n]) == pytest.approx(v, rel=1e-6, abs=5e-7) for n, v in want)
    a = answered["answered"]
    assert a["PARAM_REQUEST_LIST"] >= 1 and a["REQUEST_DATA_STREAM"] >= 1 and a["COMMAND_LONG"] >= 1
    assert not any(re.search(rf"\bMode {n}\b", out) for n in ARDUSUB_NAMES), out
    assert "fence breach" not in out


def test_mavproxy_without_our_module_names_no_ardusub_mode(netns, dive_log, tmp_path):
    out, _ = session(dive_log, tmp_path / "state", with_module=False)
    assert "Mode Mode(10" in out, out          # unnamed, but not mistaken for ArduSub's
    assert "AP: mode GLIDE_DOWN" in out        # our names come in the mode-change text
    assert not any(re.search(rf"\bMode {n}\b", out) for n in ARDUSUB_NAMES), out
    assert "fence breach" not in out
