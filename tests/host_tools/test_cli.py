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


@pytest.mark.parametrize("args, expect", [
    (["--strategy", "ldmax", "--uc", "0.2"], 369.0),                          # Table 3.3
    (["--strategy", "polar", "--wc", "0.1", "--steady"], 139.8),              # Table 3.5
    (["--strategy", "polar", "--uc-surface", "-0.3", "--uc-bottom", "0.15"], 183.8),  # Table 3.4
    (["--strategy", "optimal", "--uc", "0.1", "--terminal", "free"], 305.73),
])
def test_range_json(args, expect):
    p = run("range", *args, "--depth", "100", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert set(out) == {"range_m", "time_s"}
    assert out["range_m"] == pytest.approx(expect, abs=0.1)


@pytest.mark.parametrize("args, words", [
    (["polar", "--uc", "nan"], "must be finite"),
    (["range", "--depth", "-10"], "positive"),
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
