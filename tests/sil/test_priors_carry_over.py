"""A deployment's learnt vehicle carried over to the next: the firmware's GUIDANCE_ID frames in the
first flight's CAN log become the second flight's MISSION_PRIORS (glider-tools telemetry priors).

C_D0 +25 %, one 100 m dive, default sensor noise. Measured 2026-12-24: the first flight learnt
+24.6 % (0.9972 of the achievable optimum); the second, started there with the sigma widened by 5 %
of the file's C_D0, flew 0.9986, its alpha RMS 0.55 mrad against 1.98 (the drag is known from its
first glide, so its polar is flown from the start).
"""
import dataclasses

import pytest

import optima  # tests/optima.py: the optima shared by the session
from glider_sil.priors import Priors
from glider_sil.runner import run
from glider_sil.scenario import DEFAULT_VEHICLE, load_scenario, plant_vehicle
from glider_tools.telemetry.logs import read_log
from glider_tools.telemetry.priors import priors_from, read_frames
from glider_tools.vehicle import load_vehicle

WIDEN_DRAG = 0.05  # the weeks between deployments: fouling


def _guidance(path):
    return read_log(path / "run.lcmlog", {"GUIDANCE"}).rows["GUIDANCE"]


def test_the_next_deployment_starts_from_what_the_last_one_learnt(tmp_path):
    sc = load_scenario("mismatch_drag_plus25.toml")
    C_D0 = load_vehicle(DEFAULT_VEHICLE).C_D0
    first = tmp_path / "first"
    run(sc, first)
    from_logger = priors_from(read_frames(first / "can.log"), widen_drag=WIDEN_DRAG)
    from_lcm = priors_from(read_frames(first / "run.lcmlog"), widen_drag=WIDEN_DRAG)
    assert from_logger["priors"] == from_lcm["priors"]  # the same frames, as the bus logger and LCM saw them
    assert from_logger["rejected"] == 0
    p = from_logger["priors"]
    last = _guidance(first)[-1]  # what the firmware held at the end, in full precision
    assert p["drag"] == pytest.approx(last["x_C_D0"] / C_D0 - 1.0, abs=0.5e-3 + 1e-6)  # half the frame's LSB
    assert p["ballast"] == pytest.approx(last["x_ballast"], abs=0.5e-7 + 1e-12)
    assert 0.20 < p["drag"] < 0.30  # it did learn the +25 %

    nxt = dataclasses.replace(sc, priors=Priors(**p))
    second = tmp_path / "second"
    res = run(nxt, second)
    g0 = _guidance(second)[0]
    assert g0["x_C_D0"] == pytest.approx(C_D0 * (1.0 + p["drag"]), rel=1e-5)
    assert g0["x_C_D0_sigma"] == pytest.approx(C_D0 * p["drag_sigma"], rel=1e-5)
    achievable = optima.achievable(sc, plant_vehicle(sc)).range_m
    assert not res.stalled and res.surfaced
    assert res.range_m / achievable >= 0.997  # measured 0.9986; the first flight 0.9972


def test_a_fitted_polar_shape_is_carried_to_the_next_deployment(tmp_path):
    """K +15 % in a -0.1 m/s head current. The first flight flies the identification leg
    (identify_polar) and fits C_D0 and K apart; its GUIDANCE_POLAR frames carry the fitted K and lift
    slope with their posterior sigmas, and the next flight, without a leg, flies that shape from its
    first step (MISSION_POLAR). [Measured 2026-12-24: carried K +13.0 % (sigma 4.7 %), lift +2.4 %;
    the second flight 0.9996 of the achievable optimum, the first 0.9904, without the leg and without
    priors 0.9882.]"""
    first_sc = load_scenario("mismatch_induced_plus15_identify.toml")
    file = load_vehicle(DEFAULT_VEHICLE)
    first = tmp_path / "first"
    run(first_sc, first)
    got = priors_from(read_frames(first / "can.log"), widen_drag=WIDEN_DRAG)
    p = got["priors"]
    last = _guidance(first)[-1]
    assert p["K"] == pytest.approx(last["x_K"] / file.K - 1.0, abs=0.5e-3 + 1e-6)  # half the frame's LSB
    assert p["lift"] == pytest.approx(last["x_lift_scale"] - 1.0, abs=0.5e-3 + 1e-6)
    assert 0.08 < p["K"] < 0.22 and p["K_sigma"] < 0.15  # it learnt K the truth's way, better than the spec's prior

    sc = dataclasses.replace(first_sc, mission=dataclasses.replace(first_sc.mission, identify_polar=False),
                             priors=Priors(**p))
    second = tmp_path / "second"
    res = run(sc, second)
    g0 = _guidance(second)[0]
    assert g0["x_K"] == pytest.approx(file.K * (1.0 + p["K"]), rel=1e-5)  # flown from the first step
    achievable = optima.achievable(sc, plant_vehicle(sc)).range_m
    print(p, f"second flight {res.range_m / achievable:.4f} of the achievable optimum")
    assert not res.stalled and res.surfaced
    assert res.range_m / achievable >= 0.99


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 3])
def test_a_carried_fit_of_a_held_glide_never_stalls_the_next_one(tmp_path, seed):
    """combo_updraft (C_D0 +25 %, K -15 %, C_L_alpha -10 %, C_m_alpha +20 %, 0.05 m/s updraft): its held
    dive fits the polar, and the next flight starts from that fit. Seed 3's fit is off (lift -0.8 %,
    K -19 %) at posterior sigmas that do not cover it (6.6 %, 3 %): carried at them, the next flight
    held alpha 0.178, past the stall (0.172). The stall cap now reads a carried shape at no less than
    the spec's sigmas until the flight's own fit. [Measured 2026-12-24, first / second flight: seed 1
    0.9784 / 0.9895 of the achievable optimum, max alpha 0.151 / 0.146, alpha RMS 0.41 / 0.14 deg;
    seed 3 0.9724 / 0.9840, 0.171 / 0.163.]"""
    sc = dataclasses.replace(load_scenario("mismatch_combo_updraft.toml"), seed=seed)
    v = plant_vehicle(sc)
    run(sc, tmp_path / "first")
    p = priors_from(read_frames(tmp_path / "first" / "can.log"), widen_drag=WIDEN_DRAG)["priors"]
    res = run(dataclasses.replace(sc, priors=Priors(**p)), tmp_path / "second")
    frac = res.range_m / optima.achievable(sc, v).range_m
    print(p, f"second flight {frac:.4f}, max alpha {res.max_alpha:.3f}")
    assert not res.stalled and res.max_alpha < v.stall_margin * v.alpha_stall
    assert frac >= 0.98
