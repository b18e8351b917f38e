"""The telemetry tests' recorded dive (synthetic_dive.py)."""
import pytest

from synthetic_dive import write_dive


@pytest.fixture
def dive_log(tmp_path):
    return write_dive(tmp_path / "dive.lcmlog")
