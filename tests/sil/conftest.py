"""SIL tests use real LCM (UDP multicast) and the real firmware binary. `make test` runs pytest
inside a private network namespace (scripts/netns.sh) so no traffic leaves loopback."""
import subprocess
from pathlib import Path

import pytest

from glider_sil.runner import FIRMWARE, FLIGHT_IMAGE

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def firmware(netns):
    subprocess.run(["make", "-s", "firmware"], cwd=REPO, check=True, capture_output=True)
    assert FIRMWARE.exists()
    return FIRMWARE


@pytest.fixture(scope="session")
def flight_image():
    subprocess.run(["make", "-s", "firmware-arm"], cwd=REPO, check=True, capture_output=True)
    assert FLIGHT_IMAGE.exists()
    return FLIGHT_IMAGE
