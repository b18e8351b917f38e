"""`glider-tools telemetry priors`: the next mission's [priors] from the GUIDANCE_ID frames of a CAN log.

The logs here are written by python-can from frames cantools encodes through the DBC; the SIL
round trip (a flight's log, then the next flight started there) is tests/sil/test_priors_carry_over.py.
"""
import math
import subprocess
import sys
import tomllib

import can
import pytest

from glider_sil.scenario import load_scenario
from glider_tools.can_codec import Encoder
from glider_tools.mission_spec import spec
from glider_tools.telemetry.priors import PriorsError, priors_from, read_frames

LEARNT = {"drag": 0.246, "drag_sigma": 0.03, "ballast": 2.85e-5, "ballast_sigma": 3.6e-6, "valid": 1}


def write_log(path, frames, corrupt=()):
    """A CAN log of GUIDANCE_ID frames (values dicts), 1 s apart, amid the firmware's other frames;
    the frames at the indices in `corrupt` have a bit flipped on the wire."""
    enc = Encoder()
    with can.Logger(str(path)) as w:
        for k, values in enumerate(frames):
            for name, vals in (("STEP_DONE", {"step": k, "cost": 1000}), ("GUIDANCE_ID", values)):
                fid, data = enc.encode(name, vals)
                if name == "GUIDANCE_ID" and k in corrupt:
                    data = bytes([data[0] ^ 4]) + data[1:]
                w.on_message_received(can.Message(timestamp=float(k), arbitration_id=fid, data=data,
                                                  is_extended_id=False))
    return path


@pytest.mark.parametrize("suffix", [".log", ".asc"])
def test_the_last_frame_that_passes_its_checks_is_the_priors(tmp_path, suffix):
    earlier = LEARNT | {"drag": 0.1}
    log = write_log(tmp_path / f"bus{suffix}", [earlier, LEARNT, LEARNT | {"drag": 0.9}], corrupt={2})
    r = priors_from(read_frames(log))
    assert r["rejected"] == 1 and r["frames"] == 2 and r["time_s"] == pytest.approx(1.0)
    for k in ("drag", "drag_sigma", "ballast", "ballast_sigma"):
        assert r["priors"][k] == pytest.approx(LEARNT[k], abs=1e-12), k  # on the LSB grid: exact
    assert priors_from(read_frames(log), at=0.5)["priors"]["drag"] == pytest.approx(0.1)


def test_a_diverged_estimate_is_not_carried_over_and_the_error_says_where_the_last_valid_one_is(tmp_path):
    log = write_log(tmp_path / "bus.log", [LEARNT, LEARNT, LEARNT | {"valid": 0}])
    with pytest.raises(PriorsError, match=r"not valid \(the estimator had diverged\).*--at 1.0"):
        priors_from(read_frames(log))
    assert priors_from(read_frames(log), at=1.0)["priors"]["drag"] == pytest.approx(0.246)


def test_sigmas_are_widened_in_quadrature_up_to_the_uploads_lsb_and_kept_within_the_spec(tmp_path):
    log = write_log(tmp_path / "bus.log", [LEARNT | {"drag_sigma": 0.004}])
    r = priors_from(read_frames(log))
    least = spec().mission["prior_drag_sigma"].min
    assert r["priors"]["drag_sigma"] == least and "raised to the mission spec's least" in r["notes"][0]
    r = priors_from(read_frames(write_log(tmp_path / "w.log", [LEARNT])), widen_drag=0.04, widen_ballast=2e-6)
    assert r["priors"]["drag_sigma"] == pytest.approx(0.05)  # hypot(0.03, 0.04), on the 0.001 grid
    want = math.ceil(math.hypot(3.6e-6, 2e-6) / 1e-7) * 1e-7  # 4.12e-6 rounded up to 4.2e-6
    assert r["priors"]["ballast_sigma"] == pytest.approx(want, abs=1e-12)
    with pytest.raises(PriorsError, match="zero or more"):
        priors_from(read_frames(log), widen_drag=-0.1)


def test_a_learnt_value_outside_the_mission_spec_is_refused(tmp_path):
    top = spec().mission["prior_drag"].max
    log = write_log(tmp_path / "bus.log", [LEARNT | {"drag": 1.02}])
    assert 1.02 > top
    with pytest.raises(PriorsError, match=r"learnt drag 1.02 is outside the mission spec's prior_drag range"):
        priors_from(read_frames(log))


def test_bad_inputs_get_clear_errors(tmp_path):
    with pytest.raises(PriorsError, match="log not found"):
        read_frames(tmp_path / "missing.log")
    (tmp_path / "notes.txt").write_text("hello")
    with pytest.raises(PriorsError, match="expected a CAN log"):
        read_frames(tmp_path / "notes.txt")
    log = write_log(tmp_path / "bus.log", [LEARNT], corrupt={0})  # nothing passes its checks
    with pytest.raises(PriorsError, match=r"no GUIDANCE_ID frame \(1 rejected\)"):
        priors_from(read_frames(log))


def test_the_cli_writes_a_priors_table_a_scenario_takes(tmp_path):
    log = write_log(tmp_path / "bus.log", [LEARNT])
    out = tmp_path / "priors.toml"
    r = subprocess.run([sys.executable, "-m", "glider_tools.cli", "telemetry", "priors", str(log), "--out", str(out),
                        "--widen-drag", "0.05", "--json"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    table = tomllib.loads(out.read_text())["priors"]
    assert table["drag"] == pytest.approx(0.246) and table["drag_sigma"] == pytest.approx(0.059)
    scenario = tmp_path / "next.toml"
    scenario.write_text('name = "next"\ntarget_depth = 50.0\n' + out.read_text())
    priors = load_scenario(str(scenario)).priors
    assert (priors.drag, priors.drag_sigma, priors.ballast) == (table["drag"], table["drag_sigma"], table["ballast"])
    r = subprocess.run([sys.executable, "-m", "glider_tools.cli", "telemetry", "priors", str(tmp_path / "no.log")],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode != 0 and "log not found" in r.stderr


def test_guidance_id_carries_the_priors_in_mission_priors_own_layout():
    """The tool writes a frame's values as the next upload's: the two frames' signals must agree."""
    from glider_tools.can_codec import load_db
    from glider_tools.telemetry.priors import KEYS
    db = load_db()
    said, uploaded = db.get_message_by_name("GUIDANCE_ID"), db.get_message_by_name("MISSION_PRIORS")
    for k in KEYS:
        a, b = said.get_signal_by_name(k), uploaded.get_signal_by_name(k)
        assert (a.start, a.length, a.is_signed, a.scale, a.offset) == (b.start, b.length, b.is_signed, b.scale, b.offset), k
