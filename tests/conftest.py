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
