"""The generated polar-tangent table: the committed header, read back and looked up in
single precision as the firmware does, stays within 0.2 % of the exact optimum."""
import re

import numpy as np
import pytest

from glider_tools.codegen import GENERATED_DIR, polar_table_hpp
from glider_tools.polar import PolarShape, optimum_C_L_normalised, range_per_depth_normalised
from glider_tools.polar_table import RANGE_BUDGET, PolarTable, build_table
from glider_tools.vehicle import load_vehicle


def _body(text: str, name: str) -> str:
    return re.search(rf"{name}\[[^=]*=\s*\{{(.*?)\n\}};", text, re.S).group(1)


def header_counts(text: str) -> np.ndarray:
    """The header's C_L as its uint16 counts, (n_w, n_u)."""
    n_u = int(re.search(r"n_u = (\d+);", text).group(1))
    return np.array([int(x) for x in re.findall(r"(\d+)u\b", _body(text, "C_L_counts"))]).reshape(-1, n_u)


def parse_header(text: str) -> PolarTable:
    """The table as the firmware reads it: float32 axes, C_L = counts * C_L_step in float32."""
    def arr(name):
        return np.array([float(x.rstrip("f")) for x in re.findall(r"-?[\d.]+(?:e-?\d+)?f", _body(text, name))],
                        dtype=np.float32)
    un, wn = arr("un"), arr("wn")
    step = np.float32(float(re.search(r"C_L_step = ([\d.e-]+)f;", text).group(1)))
    counts = header_counts(text)
    assert counts.shape == (len(wn), len(un)) and counts.max() <= 0xFFFF
    return PolarTable(un, wn, counts.astype(np.float32) * step, 0.0)


@pytest.fixture(scope="module")
def header_table():
    return parse_header((GENERATED_DIR / "polar_table_data.hpp").read_text())


def worst_loss(v, table: PolarTable, n: int, seed: int = 20261214) -> float:
    """Worst relative range-per-depth loss of the table's C_L (single precision lookup) against
    the exact optimum, at n random off-grid currents of the vehicle's m/s domain."""
    shape = PolarShape.of(v)
    rng = np.random.default_rng(seed)
    u = rng.uniform(*v.table_u_c, n)
    w = rng.uniform(*v.table_w_c, n)
    s = v.speed_scale
    worst = 0.0
    for uc, wc in zip(u, w):
        un, wn = uc / s, wc / s
        C_L, clamped = table.lookup_normalised(np.float32(un), np.float32(wn))
        assert not clamped  # the m/s domain lies inside the normalised grid
        best = optimum_C_L_normalised(shape, un, wn)
        r_best = range_per_depth_normalised(shape, best, un, wn)
        r_got = range_per_depth_normalised(shape, C_L, un, wn)
        worst = max(worst, (r_best - r_got) / abs(r_best))
    return worst


def test_committed_table_within_budget_on_random_off_grid_currents(slocum, header_table):
    worst = worst_loss(slocum, header_table, 3000)
    assert worst < RANGE_BUDGET  # 0.2 %; the generator aims at 0.1 %
    print(f"worst relative range loss {worst:.2e}")


def test_the_firmwares_uint16_table_is_the_generators_to_the_bit(slocum, header_table):
    """The header stores C_L as uint16 counts of 2^-16 (half a float table's flash): the C_L the
    firmware dequantises is, bit for bit in float32, the quantised table the generator checked
    against its range budget, and quantising moved C_L by at most one count (1.5e-5: half a count by
    rounding, one at C_L_max, which is rounded down so that no count lies beyond it)."""
    from glider_tools.polar_table import C_L_STEP, _solve_grid
    built = build_table(slocum)
    assert np.array_equal(header_table.C_L, built.C_L.astype(np.float32))
    assert np.float32(C_L_STEP) * np.float32(0xFFFF) > 0.55  # C_L_max fits the counts
    exact = _solve_grid(PolarShape.of(slocum), built.un, built.wn)
    assert np.max(np.abs(built.C_L - exact)) <= C_L_STEP
    assert built.C_L.max() <= slocum.C_L_max and built.C_L.min() >= slocum.C_L_min


def test_outside_the_table_clamps_and_flags(header_table):
    for un, wn in [(-9.0, 0.0), (5.0, 0.2), (0.0, -3.0), (0.0, 9.0)]:
        C_L, clamped = header_table.lookup_normalised(un, wn)
        assert clamped and np.isfinite(C_L) and 0.01 - 1e-6 <= C_L <= 0.55 + 1e-6  # float32 bounds


def _other(tmp_path, vehicle_text, m_net):
    p = tmp_path / "other.toml"
    p.write_text(vehicle_text.replace("C_D0 = 0.056 ", "C_D0 = 0.035 ").replace("K = 0.8248 ", "K = 0.6 ")
                 .replace('name = "slocum"', 'name = "other"').replace("m_net = 0.25 ", f"m_net = {m_net} "))
    return load_vehicle(p)


def test_table_domain_where_the_glider_floats_is_refused(tmp_path, vehicle_text):
    # A low-drag vehicle at 0.25 kg sinks at most 0.085 m/s at C_L_max: a 0.10 m/s updraft in
    # the table domain would make range per depth unbounded. The generator says so.
    from glider_tools.polar import InfeasibleGlide
    with pytest.raises(InfeasibleGlide, match=r"table_w_c_min = -0.1 m/s"):
        build_table(_other(tmp_path, vehicle_text, 0.25))


def test_table_for_another_vehicle_meets_budget_and_differs(tmp_path, vehicle_text, slocum):
    """The header written for another vehicle, read back and checked against that vehicle's exact
    optimum at fresh random currents (not the generator's own check set)."""
    other = _other(tmp_path, vehicle_text, 0.5)
    text = polar_table_hpp(other)
    assert other.sha256[:8] in text and slocum.sha256[:8] not in text
    assert worst_loss(other, parse_header(text), 500, seed=7) < RANGE_BUDGET
