"""The glider-tools command line, run as a user would (a subprocess)."""
import json
import subprocess
import sys

import pytest


def run(*args):
    return subprocess.run([sys.executable, "-m", "glider_tools.cli", *args], capture_output=True, text=True)


def test_polar_json_keys_and_values():
    p = run("polar", "--uc", "-0.2", "--wc", "0", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert {"C_L", "alpha", "V", "gamma", "V_r", "gamma_r", "range_per_depth"} <= out.keys()
    assert out["range_per_depth"] == pytest.approx(1.0538, abs=1e-3)  # = Polar, steady, /100 m


@pytest.mark.parametrize("args, expect, tol", [
    # the seed's printed values, with the tolerances ERRATA and test_seed_tables.py justify:
    (["--strategy", "ldmax", "--uc", "0.2"], 369.0, 1.5),                   # Table 3.3: tail rows within 0.4 m
    (["--strategy", "polar", "--wc", "0.1", "--steady"], 140.0, 1.5),       # Table 3.5: within 0.8 m
    (["--strategy", "polar", "--uc-surface", "-0.3", "--uc-bottom", "0.15"], 182.0, 2.0),  # Table 3.4: 183.8 found
    # regression pin, not the seed's: the converged collocation (the seed's DIDO column is not
    # converged, ERRATA); test_optimal.py checks the solver against that column within its +-5 m
    (["--strategy", "optimal", "--uc", "0.1", "--terminal", "free"], 305.73, 0.1),
])
def test_range_json(args, expect, tol):
    p = run("range", *args, "--depth", "100", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert set(out) == {"range_m", "time_s"}
    assert out["range_m"] == pytest.approx(expect, abs=tol)


@pytest.mark.parametrize("args, words", [
    (["polar", "--uc", "nan"], "must be finite"),
    (["range", "--depth", "-10"], "positive"),
    (["range", "--depth", "1e7"], "at most 6000 m"),      # issue 11: it ran for minutes
    (["polar", "--wc", "-0.3"], "updraft"),
    (["polar", "--vehicle", "/nonexistent.toml"], "not found"),
    (["range", "--uc-surface", "0.1"], "both --uc-surface and --uc-bottom"),
    (["range", "--strategy", "achievable", "--uc-surface", "-0.3", "--uc-bottom", "0.1"], "uniform currents only"),
])
def test_bad_input_exit_2_with_message(args, words):
    p = run(*args, "--json")
    assert p.returncode == 2 and words in p.stderr and p.stdout == ""


def test_range_achievable_json():
    p = run("range", "--strategy", "achievable", "--wc", "0.2", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert set(out) == {"range_m", "time_s", "servo_limited", "horizon_s"}
    assert out["range_m"] == pytest.approx(99.52, abs=0.01)  # tests/host_tools/test_optimal_rigid.py


def test_singular_json():
    p = run("singular", "--uc", "0", "--wc", "0", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert {"lambda_x", "lambda_z", "lambda_V", "lambda_gamma", "Uq_star", "Uq_limits", "mass_position_m",
            "legendre_clebsch", "eigenvalues_surface"} <= out.keys()
    assert out["Uq_star"] == pytest.approx(5.87e-4, abs=5e-7)
    assert len(out["eigenvalues_surface"]) == 4 and all(len(e) == 2 for e in out["eigenvalues_surface"])


def test_pullup_json_reproduces_the_rederived_cost():
    """Section 4.2's pull-up at t_f = 30 s, R_U = 1 from V(0) = V*: J = 2.496e-3 (ERRATA, re-derived
    independently of this code), with the necessary conditions' own checks in the output."""
    p = run("pullup", "--tf", "30", "--r-u", "1", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["J"] == pytest.approx(2.496e-3, abs=1e-6)
    assert out["J_direct"] == pytest.approx(out["J"], rel=1e-4)   # collocation and TPBVP agree
    assert out["bc_residual"] < 1e-8 and out["second_order_margin"] > 0


def test_initial_state_options_are_flown():
    """From the steady best glide itself (--v0 V*, --gamma0 gamma*) the (L/D)max transient is the
    steady glide: 100 m / tan|gamma*| (Table 3.2's glide, 232.6 m); a slower start flies less."""
    import math
    best = json.loads(run("polar", "--json").stdout)
    steady = run("range", "--strategy", "ldmax", "--v0", str(best["V"]), "--gamma0", str(best["gamma"]), "--json")
    assert steady.returncode == 0, steady.stderr
    assert json.loads(steady.stdout)["range_m"] == pytest.approx(100.0 / math.tan(-best["gamma"]), abs=0.01)
    slow = json.loads(run("range", "--strategy", "ldmax", "--v0", "0.30", "--gamma0", "-0.5", "--json").stdout)
    assert slow["range_m"] < json.loads(steady.stdout)["range_m"] - 0.5


def test_tables_for_a_bad_vehicle_exit_2_and_write_nothing(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[vehicle]\nname = 'x'\n")
    out = tmp_path / "gen"
    p = run("tables", "--vehicle", str(bad), "--out", str(out), "--json")
    assert p.returncode == 2 and "bad.toml" in p.stderr and not out.exists()


def test_telemetry_on_a_file_that_is_no_lcm_log_exits_2(tmp_path):
    """Issue 11: `telemetry summary` on garbage returned 0 with an empty summary."""
    junk = tmp_path / "junk.lcmlog"
    junk.write_bytes(b"hello, not a log\n" * 10)
    p = run("telemetry", "summary", str(junk), "--json")
    assert p.returncode == 2 and "not an LCM event log" in p.stderr and p.stdout == ""
