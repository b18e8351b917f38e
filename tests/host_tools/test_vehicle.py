"""Vehicle file: derived constants against the seed (section 3.2), and clear errors."""
import re

import pytest

from glider_tools.cli import main as cli_main
from glider_tools.vehicle import VehicleError, load_vehicle


def test_reduced_constants_match_seed(slocum):
    # Seed section 3.2: R_m = 1.2932 1/m, W_m = 0.046475 m/s^2, R_I = 0.39013 1/m.
    assert slocum.R_m == pytest.approx(1.2932, abs=5e-5)
    assert slocum.W_m == pytest.approx(0.046475, abs=5e-7)
    # R_I from rho S c / (2 I_q) with the printed inputs is 0.39005: 0.02 % below the
    # printed 0.39013 (rounding of the printed I_q or chord); 0.05 % is the tolerance.
    assert slocum.R_I == pytest.approx(0.39013, rel=5e-4)


def test_physical_effective_mass_differs_from_table_mass(slocum):
    # ERRATA: m_u, m_w at alpha* give 52.52 kg, the tables use 52.77 kg.
    import math
    a = 0.0814
    m_phys = slocum.m_u * slocum.m_w / (slocum.m_u + (slocum.m_w - slocum.m_u) * math.cos(a) ** 2)
    assert m_phys == pytest.approx(52.52, abs=0.01)
    assert slocum.m_eff == 52.77


def _write(tmp_path, text):
    p = tmp_path / "v.toml"
    p.write_text(text)
    return p


@pytest.mark.parametrize("edit, key, what", [
    (lambda t: t.replace("C_D0 = 0.056 ", "C_D0_typo = 0.056 "), "C_D0_typo", "unknown key"),
    (lambda t: re.sub(r"\nK = 0.8248[^\n]*", "", t), "K", "missing key"),
    (lambda t: t.replace("I_q = 23.76", 'I_q = "heavy"'), "I_q", "must be a number"),
    (lambda t: t.replace("m_u = 52.33", "m_u = -52.33"), "m_u", "must be positive"),
    (lambda t: t.replace("m_eff = 52.77", "m_eff = 0"), "m_eff", "must be positive"),
    (lambda t: t.replace("C_L_max = 0.55", "C_L_max = 0.005"), "C_L_min/C_L_max", "inverted bounds"),
    (lambda t: t.replace("r1x_min = -0.08", "r1x_min = 0.09"), "r1x_min/r1x_max", "inverted bounds"),
    (lambda t: t.replace("C_m_alpha = -0.1459", "C_m_alpha = 0.1459"), "C_m_alpha", "must be negative"),
    (lambda t: t + "\n[extras]\nx = 1\n", "[extras]", "unknown section"),
    (lambda t: t.replace("rho = 1027.0", "rho = true"), "rho", "must be a number"),
    (lambda t: t.replace("g = 9.81", "g = nan"), "g", "must be finite"),
])
def test_bad_vehicle_file_names_file_key_and_problem(tmp_path, vehicle_text, edit, key, what):
    path = _write(tmp_path, edit(vehicle_text))
    with pytest.raises(VehicleError) as e:
        load_vehicle(path)
    msg = str(e.value)
    assert str(path) in msg and key in msg and what in msg


def test_missing_and_unparsable_files(tmp_path):
    with pytest.raises(VehicleError, match="not found"):
        load_vehicle(tmp_path / "nope.toml")
    with pytest.raises(VehicleError, match="not valid TOML"):
        load_vehicle(_write(tmp_path, "[vehicle\nname="))
    with pytest.raises(VehicleError) as e:  # a scenario's `vehicle = "a\tb.toml"`: named on one line
        load_vehicle("a\tb.toml")
    assert str(e.value) == "'a\\tb.toml': vehicle file not found"


def test_cli_exits_2_with_one_clear_message(tmp_path, vehicle_text, capsys):
    path = _write(tmp_path, vehicle_text.replace("m_w = 116.58", "m_w = -1"))
    assert cli_main(["polar", "--vehicle", str(path), "--json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "m_w" in err[0] and "must be positive" in err[0]
