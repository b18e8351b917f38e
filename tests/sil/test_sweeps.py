"""The shipped sweeps of Tables 3.3 and 3.5 in the SIL (slow: `make test-all`, about 12 minutes, and
4 more for the rows near the top of theta(alpha) with other noise seeds).

Per row: the real firmware, the (L/D)max baseline in the same SIL, and the achievable optimum
(pitch dynamics and servo limits, glider_tools.optimal_rigid) from the tables' inertial start.
Floors are the measured fraction of the achievable optimum less about half a percent
(measured 2026-12-14 in brackets, then 2026-12-17 where the alpha hold and the faster pitch
reference changed a row). No row may stall. Issue 10 asks >= 0.98 per row, mean >= 0.99, and the
0.1 m/s updraft >= 0.95: the 2026-12-17 figures meet them (mean 0.997, least 0.965), and so do the
2026-12-23 ones, with the pitch floor (mean 0.995, least 0.965; the rows near the top pay the floor's
first minute or two: tail +0.10/+0.15 0.993/0.991, Table 3.5 updraft 0.05 0.983).
"""
import dataclasses
import math

import pytest

import optima  # tests/optima.py: the optima shared by the session
from glider_sil import report
from glider_sil.estimator_report import estimator_errors
from glider_sil.runner import run
from glider_sil.scenario import load_scenario
from glider_tools.vehicle import load_vehicle

FLOORS = {  # scenario: least fraction of the achievable optimum
    "table33_um005": 0.995,   # [0.999]
    "table33_um010": 0.995,   # [0.999]
    "table33_um015": 0.995,   # [0.999]
    "table33_um020": 0.995,   # [0.999]
    "table33_um025": 0.99,    # [0.998]
    "table33_up000": 0.995,   # [1.000]
    "table33_up005": 0.995,   # [1.000]
    # [0.993 on 2026-12-23 (seed 2 0.993): its first 70 s fly the pitch floor until the drag is known;
    # 0.999; 0.999 on 2026-12-17, held]
    "table33_up010": 0.985,
    # [0.994; 0.997 on 2026-12-17: held, the reference at the servo's pace; 0.9985 on 2026-12-22, seeds
    # 2/3 0.9984/0.9988: the stall guard reads the held alpha in steady glides only; 0.991 on
    # 2026-12-23, seed 3 0.991: the pitch floor until the drag is known]
    "table33_up015": 0.985,
    # [0.966; 0.995 on 2026-12-17; 0.9969 on 2026-12-22, seeds 2/3 0.9968/0.9969] was 44 s at alpha
    # 0.04, flattening at 0.01 rad/s
    # 0.9955 on 2026-12-23, with the pitch floor
    "table33_up020": 0.99,
    "table35_down005": 0.995, # [1.000]
    "table35_down010": 0.995, # [1.000]
    "table35_down015": 0.995, # [0.998]
    "table35_down020": 0.995, # [1.001]
    # [0.993; 0.997 on 2026-12-17, held; 0.983 on 2026-12-23 (seeds 2/3 0.983/0.983), its first 70 s at
    # the pitch floor: issue 10's 0.98 is the floor]
    "table35_up005": 0.98,
    "table35_up010": 0.955,   # [0.745 capped at C_L 0.315; 0.965 on 2026-12-17: alpha 0.145 held from the sink rate]
}


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(FLOORS))
def test_sweep_row(firmware, tmp_path, name):
    sc = load_scenario(f"{name}.toml")
    v = load_vehicle(sc.vehicle)
    main = run(sc, tmp_path / "main")
    base = run(sc, tmp_path / "base", guidance="ldmax")
    ach = optima.achievable(sc, v)
    s = report.summary(main, base, optima.offline(sc, v), ach)
    print(name, {k: s.get(k) for k in ("range_m", "fraction_of_optimum", "fraction_of_achievable",
                                       "gain_captured", "gain_captured_of_achievable")})
    assert not main.stalled and not base.stalled
    assert s["fraction_of_achievable"] >= FLOORS[name]
    assert main.range_m >= base.range_m - 0.5   # never worse than holding (L/D)max (0.5 m: noise)
    # Issue 10's estimator accuracy, 60 s after each glide began, on every row: alpha <= 0.5 deg,
    # V_r <= 1 cm/s, w_c <= 5 mm/s. Measured 2026-12-22, worst rows: alpha 0.32 deg (tail +0.20),
    # V_r 0.71 cm/s (tail +0.20), w_c 1.6 mm/s (tail +0.15). Before the held glide's speed was the
    # held alpha's and the stall guard read the held alpha in steady glides only, the tail +0.15 row
    # read alpha 0.55 deg and V_r 1.12 cm/s, the tail +0.20 row V_r 1.20 cm/s. With the pitch floor
    # (2026-12-23): alpha 0.14 deg and V_r 0.48 cm/s (tail +0.10), w_c 1.0 mm/s (tail +0.05).
    est = estimator_errors(tmp_path / "main" / "run.lcmlog", v.C_D0)
    print(name, {k: est[k] for k in ("alpha_rms_rad", "V_r_rms_mps", "w_c_rms_mps")})
    assert est["alpha_rms_rad"] <= math.radians(0.5)
    assert est["V_r_rms_mps"] <= 0.01
    assert est["w_c_rms_mps"] <= 0.005


# The rows whose glides sit near the top of theta(alpha) (tail currents, updrafts), where one
# depth-rate residual can move the identified drag most, flown again with other sensor-noise seeds:
# the floors above are seed 1's. Measured 2026-12-21 with seeds 2 and 3: up010 0.999, up015 0.997,
# up020 0.995, 3.5 up005 0.997, 3.5 up010 0.965 (each seed within 0.001 of the other). Before the
# steadiness window watched the pitch rate all through it, up015 with seed 3 flew 0.8825 (+84 %
# C_D0 learnt at the turn of the dive entry's pitch overshoot).
NEAR_THE_TOP = ["table33_up010", "table33_up015", "table33_up020", "table35_up005", "table35_up010"]


@pytest.mark.slow
@pytest.mark.parametrize("seed", [2, 3])
@pytest.mark.parametrize("name", NEAR_THE_TOP)
def test_sweep_row_with_other_noise(firmware, tmp_path, name, seed):
    sc = dataclasses.replace(load_scenario(f"{name}.toml"), seed=seed)
    v = load_vehicle(sc.vehicle)
    main = run(sc, tmp_path / "main")
    frac = main.range_m / optima.achievable(sc, v).range_m
    print(name, seed, main.range_m, frac)
    assert not main.stalled
    assert frac >= FLOORS[name]
