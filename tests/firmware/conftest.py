"""Firmware artefacts built by `make firmware firmware-arm` (both run before pytest in `make test`)."""
import shutil
import subprocess
from pathlib import Path

import pytest

from build_lock import make  # tests/build_lock.py

REPO = Path(__file__).resolve().parents[2]
HOST_BUILD = REPO / "build" / "host"
ARM_BUILD = REPO / "build" / "arm"
ARM_ELF = {name: ARM_BUILD / "platform" / "cortex_m" / f"gg_{name}.elf" for name in ("selftest", "fw")}


@pytest.fixture(scope="session")
def arm_elves():
    if shutil.which("arm-none-eabi-gcc") is None:
        pytest.fail("arm-none-eabi-gcc is missing: run `make setup`")
    make("firmware-arm")
    return ARM_ELF


@pytest.fixture(scope="session")
def host_selftest():
    make("firmware")
    return HOST_BUILD / "gg_selftest"


def run_qemu(elf, timeout=120):
    cmd = ["qemu-system-arm", "-M", "mps2-an386", "-nographic", "-monitor", "none",
           "-semihosting-config", "enable=on,target=native", "-icount", "shift=0,align=off,sleep=off",
           "-kernel", str(elf)]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
