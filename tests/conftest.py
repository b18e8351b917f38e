"""Shared fixtures. The package is installed editable by `make setup`."""
import subprocess
from pathlib import Path

import pytest

from glider_tools.vehicle import load_vehicle

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def slocum():
    return load_vehicle(REPO / "vehicles" / "slocum.toml")


@pytest.fixture
def vehicle_text():
    return (REPO / "vehicles" / "slocum.toml").read_text()


@pytest.fixture(scope="session")
def netns():
    """LCM (UDP multicast) tests run only inside the private network namespace of `make test`."""
    from glider_sil.netns import netns_ready
    if not netns_ready():
        pytest.fail("LCM tests must run in a private network namespace: use `make test` "
                    "(or scripts/netns.sh .venv/bin/python -m pytest)")


@pytest.fixture(scope="session")
def firmware(netns):
    from glider_sil.runner import FIRMWARE
    subprocess.run(["make", "-s", "firmware"], cwd=REPO, check=True, capture_output=True)
    assert FIRMWARE.exists()
    return FIRMWARE


@pytest.fixture(scope="session")
def flight_image():
    from glider_sil.runner import FLIGHT_IMAGE
    subprocess.run(["make", "-s", "firmware-arm"], cwd=REPO, check=True, capture_output=True)
    assert FLIGHT_IMAGE.exists()
    return FLIGHT_IMAGE
