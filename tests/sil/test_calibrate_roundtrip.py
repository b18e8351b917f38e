"""Calibration round trip (issue 13): fly a glider whose drag is 20 % above its vehicle file's and
whose hull displaces 30 cc more than the file says (a ballasting error: `ballast_offset`), with
sensor noise on, in the default mission's head current; calibrate the firmware's own measurements
of the run (run.lcmlog) with `glider-tools calibrate`, and get both back: C_D0 within 5 %, the
volume offset within 5 cc. K and C_L_alpha stay the vehicle file's (they are the plant's), the
hull is rigid in the plant (compressibility 0). Measured: C_D0 0.06625 against 0.0672 (-1.4 %),
offset 27.4 cc against 30 cc, on 16809 samples of two dives.

A pump whose feedback reads 30 cc off (sensors.pump_bias) is another fault: the firmware learns
that offset between its command and the feedback (JamMonitor) and flies as without it
(tests/sil/test_faults.py); it is not a ballasting error and calibrate does not see it."""
import json
import subprocess
import sys

import pytest

from glider_tools.vehicle import load_vehicle

BALLAST = 30e-6  # m^3: the hull displaces 30 cc more than the vehicle file says
DRAG = 1.2


def test_calibrate_recovers_drag_and_volume_offset_of_a_sil_run(firmware, tmp_path):
    from glider_sil.runner import run
    from glider_sil.scenario import load_scenario
    sc = load_scenario("default.toml")
    sc.vehicle_scale = {"C_D0": DRAG}
    sc.ballast_offset = BALLAST
    sc.dives = 2
    run(sc, tmp_path / "run")
    out = tmp_path / "calibrated.toml"
    r = subprocess.run([sys.executable, "-m", "glider_tools.cli", "calibrate", str(tmp_path / "run" / "run.lcmlog"),
                        "--out", str(out), "--compressibility", "0", "--json"], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    res = json.loads(r.stdout)
    v0 = load_vehicle()
    c = res["coefficients"]
    print(json.dumps({k: c[k] for k in ("C_D0", "volume_offset_cc")}), res["w_rms_mps"], res["samples_used"])
    assert c["C_D0"]["value"] == pytest.approx(DRAG * v0.C_D0, rel=0.05)
    # the displaced volume is the pump's reading + 30 cc: the offset added to the reading
    assert c["volume_offset_cc"]["value"] == pytest.approx(BALLAST * 1e6, abs=5.0)
    assert load_vehicle(out).C_D0 == pytest.approx(c["C_D0"]["value"], rel=1e-5)
