"""The SIL summary's estimator block (glider_sil.estimator_report) on a synthetic log whose errors
are known: a dive glide, a pull-up, a climb glide, each glide's first SETTLE_S left out."""
import math

import lcm
import pytest

from gg_lcm import guidance_state_t, plant_truth_t
from glider_sil.estimator_report import SETTLE_S, estimator_errors
from glider_tools.mission_spec import spec

MODES = spec().modes
DT = 0.5
# (mode, duration s, alpha error rad, V_r error m/s, w_c error m/s)
LEGS = [("GLIDE_DOWN", 200.0, 0.010, 0.02, 0.004), ("PULLUP", 30.0, 0.5, 0.5, 0.5),
        ("GLIDE_UP", 160.0, 0.002, 0.005, -0.001)]


def _write(path):
    log = lcm.EventLog(str(path), "w", overwrite=True)
    k, t = 0, 0.0
    for mode, duration, ea, ev, ew in LEGS:
        for i in range(int(duration / DT)):
            sign = 1 if i % 2 == 0 else -1  # errors of alternating sign: their RMS is their size
            tr = plant_truth_t()
            tr.sim_time, tr.step, tr.s_alpha, tr.s_V_r, tr.s_w_c = t, k, 0.05, 0.4, 0.0
            g = guidance_state_t()
            g.sim_time, g.step, g.mode = t, k, MODES.index(mode)
            g.x_alpha, g.x_V_r, g.x_w_c = 0.05 + sign * ea, 0.4 + sign * ev, sign * ew
            g.x_C_D0 = 0.056
            us = int(round(t * 1e6))
            log.write_event(us, "TRUTH", tr.encode())
            log.write_event(us, "GUIDANCE", g.encode())
            k, t = k + 1, t + DT
    log.close()
    return path


def test_each_glide_has_its_own_rms_and_they_make_the_whole(tmp_path):
    est = estimator_errors(_write(tmp_path / "run.lcmlog"), 0.056)
    glides = est["by_glide"]
    assert [g["mode"] for g in glides] == ["GLIDE_DOWN", "GLIDE_UP"]  # the pull-up is no glide
    assert [g["start_s"] for g in glides] == [0.0, 230.0]
    n = [int((d - SETTLE_S) / DT) for m, d, *_ in LEGS if m.startswith("GLIDE")]
    assert [g["samples"] for g in glides] == n and est["samples"] == sum(n)
    for g, (_, _, ea, ev, ew) in zip(glides, [LEGS[0], LEGS[2]]):
        assert g["alpha_rms_rad"] == pytest.approx(ea, rel=1e-5)  # float32 fields
        assert g["V_r_rms_mps"] == pytest.approx(ev, rel=1e-5)
        assert g["w_c_rms_mps"] == pytest.approx(abs(ew), rel=1e-4)
    whole = math.sqrt(sum(g["samples"] * g["alpha_rms_rad"] ** 2 for g in glides) / est["samples"])
    assert est["alpha_rms_rad"] == pytest.approx(whole, rel=1e-9)
