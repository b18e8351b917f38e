"""Shared fixtures. The package is installed editable by `make setup`."""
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
