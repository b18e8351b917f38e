"""Issue 10: the mission's identification leg (identify_polar). A glide where pitch pins alpha learns
one drag number at its C_L: C_D0 and K are one unknown there, and 15 % more induced drag reads as
+12 % C_D0 (mismatch_induced_plus15, 2026-12-24). The leg flies polar_id_C_L_step lower in C_L for
about 80 s of the first dive; that glide and the dive's own are the polar fit's two readings
(firmware/core/polar_fit.hpp), and the fit, accepted, is flown.

Each run is judged against the true vehicle's achievable optimum, which has no leg: the leg's range
cost counts. Default sensor noise, the seed's start, one 100 m dive. Measured in brackets."""
import dataclasses

import pytest

import optima  # tests/optima.py: the optima shared by the session
from glider_sil.estimator_report import estimator_errors
from glider_sil.runner import run
from glider_sil.scenario import load_scenario, plant_vehicle
from glider_tools.vehicle import DEFAULT_VEHICLE, load_vehicle

FILE = load_vehicle(DEFAULT_VEHICLE)


def _fly(tmp_path, sc, true_K):
    v = plant_vehicle(sc)
    main = run(sc, tmp_path / "main")
    ach = optima.achievable(sc, v)
    est = estimator_errors(tmp_path / "main" / "run.lcmlog", v.C_D0, sc.ballast_offset, sc.trim_offset,
                           true_K=true_K, true_lift_scale=1.0)
    frac = main.range_m / ach.range_m
    print(sc.name, f"fraction {frac:.4f} stalled {main.stalled} max alpha {main.max_alpha:.3f}", est)
    assert not main.stalled, f"stalled: max alpha {main.max_alpha:.3f} rad against {v.alpha_stall:.3f}"
    return frac, est


def test_the_leg_tells_parasite_from_induced_drag(firmware, tmp_path):
    """K +15 % in a -0.1 m/s head current. [0.9904 of the achievable optimum (0.9882 without the leg:
    the fit flown repays it within the dive); C_D0 -0.6 % (+11.9 % without); K flown +13.0 % of the
    file's, -1.7 % of the truth; lift +2.4 %.] The fit's K is within 5 % of the truth's and C_D0
    within 3 %: issue 10's 10 % with the one direction the priors keep."""
    sc = load_scenario("mismatch_induced_plus15_identify.toml")
    frac, est = _fly(tmp_path, sc, true_K=FILE.K * 1.15)
    assert frac >= 0.98
    assert abs(est["C_D0"]["error_fraction"]) <= 0.03
    assert abs(est["K"]["flown"] / est["K"]["true"] - 1.0) <= 0.05
    assert abs(est["lift_scale"]["flown"] - 1.0) <= 0.05


@pytest.mark.slow
def test_the_leg_on_the_files_vehicle_learns_the_file(firmware, tmp_path):
    """The default mission on the vehicle of the file, with the leg: what it costs, and that the fit
    says the file. [0.9870 of the achievable optimum (0.9987 without the leg: its 1.2 % is the
    price of knowing the vehicle in a single 100 m dive); K flown -2.2 %, lift -0.8 %, C_D0 +0.2 %.]"""
    sc = load_scenario("default.toml")
    sc = dataclasses.replace(sc, mission=dataclasses.replace(sc.mission, identify_polar=True))
    frac, est = _fly(tmp_path, sc, true_K=FILE.K)
    assert frac >= 0.98
    assert abs(est["C_D0"]["error_fraction"]) <= 0.03
    assert est["K"]["flown"] != FILE.K, "no fit was flown: the leg did not run, or its fit was refused"
    assert abs(est["K"]["flown"] / FILE.K - 1.0) <= 0.05
    assert abs(est["lift_scale"]["flown"] - 1.0) <= 0.03
