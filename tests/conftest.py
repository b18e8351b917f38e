"""Shared fixtures. The package is installed editable by `make setup`."""
import os
from pathlib import Path

import pytest

from glider_tools.vehicle import load_vehicle

import optima  # tests/optima.py
from build_lock import make  # tests/build_lock.py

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


@pytest.fixture(scope="session", autouse=True)
def _optima_shared_by_the_workers(tmp_path_factory):
    """tests/optima.py's cache: under xdist each worker's base temp is a folder of the session's."""
    base = tmp_path_factory.getbasetemp()
    optima.CACHE_DIR = (base.parent if "PYTEST_XDIST_WORKER" in os.environ else base) / "optima"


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
    make("firmware")
    assert FIRMWARE.exists()
    return FIRMWARE


@pytest.fixture(scope="session")
def flight_image():
    from glider_sil.runner import FLIGHT_IMAGE
    make("firmware-arm")
    assert FLIGHT_IMAGE.exists()
    return FLIGHT_IMAGE
