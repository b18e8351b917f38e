"""`glider-sil sweep` as a user runs it: several scenarios, one run folder each, one table."""
import json
import subprocess
import sys

import optima  # tests/optima.py


def test_sweep_prints_one_row_per_scenario_matching_its_summary(firmware, tmp_path):
    # test_closed_loop flies these two as well: their optima are solved once, in the session's cache
    names = ["default", "table35_down020"]
    p = subprocess.run([sys.executable, "-m", "glider_sil.cli", "sweep", *(f"{n}.toml" for n in names),
                        "--out", str(tmp_path), "--optimum-cache", str(optima.CACHE_DIR)],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    rows = {line.split()[0]: line.split() for line in p.stdout.splitlines() if line.split()[:1] and line.split()[0] in names}
    assert sorted(rows) == sorted(names)
    for n in names:
        s = json.loads((tmp_path / n / "summary.json").read_text())
        cols = rows[n]
        assert float(cols[1]) == round(s["range_m"], 1)                 # firmware range, m
        assert float(cols[2]) == round(s["baseline"]["range_m"], 1)     # (L/D)max baseline
        assert float(cols[4]) == round(s["achievable"]["range_m"], 1)
        assert cols[-1] == ("yes" if s["stalled"] else "no")
        assert (tmp_path / n / "trajectory.png").stat().st_size > 10000


def test_sweep_of_a_missing_scenario_exits_2(tmp_path):
    p = subprocess.run([sys.executable, "-m", "glider_sil.cli", "sweep", "nope.toml", "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and "not found" in p.stderr


def test_gain_share_is_none_when_the_optimum_barely_beats_the_baseline():
    """The share of the optimum's gain captured is a ratio of range differences: below a 1 %
    gain over the baseline it is noise (main 0.4 m past a 0.012 m gain read '3332 %'), not a figure."""
    from glider_sil.report import MIN_GAIN_FRACTION, _gain_share
    assert _gain_share(100.4, 100.0, 100.012) is None
    assert _gain_share(105.0, 100.0, 110.0) == 0.5
    assert _gain_share(100.0 + 2 * MIN_GAIN_FRACTION * 100.0, 100.0, 100.0 + 2 * MIN_GAIN_FRACTION * 100.0) == 1.0
