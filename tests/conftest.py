"""Shared fixtures. The package is installed editable by `make setup`."""
import subprocess
from pathlib import Path

import pytest

from glider_tools.vehicle import load_vehicle

REPO = Path(__file__).resolve().parents[1]


def pytest_configure(config):
    """The packages under test are this checkout's. The venv's editable install can point at another
    tree (a worktree sharing the venv re-points it when its `make setup` runs), and then every SIL
    test here would fly that tree's code and firmware builds (scripts/editable_here.sh)."""
    import glider_sil
    import glider_tools
    for module in (glider_sil, glider_tools):
        where = Path(module.__file__).resolve()
        if REPO not in where.parents:
            raise pytest.UsageError(f"{module.__name__} is imported from {where.parent}, not from this checkout "
                                    f"({REPO}): the editable install points at another tree; run `make setup` here")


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
