"""The two firmware targets the plant can fly: the host build `glider_fw` as a process on the
LCM bus, or the Cortex-M4F flight image under QEMU (processor in the loop), its UART on a
loopback TCP socket and python-can's `slcan` bus on it (shared/notes/qemu-cortex-m.md)."""
from __future__ import annotations

import shutil
import socket
import subprocess
import time
from pathlib import Path

import can

from glider_tools.vehicle import REPO_ROOT

from .result import SilError

FIRMWARE = REPO_ROOT / "build" / "host" / "platform" / "host" / "glider_fw"
FLIGHT_IMAGE = REPO_ROOT / "build" / "arm" / "platform" / "cortex_m" / "gg_fw.elf"
TARGETS = ("host", "qemu")
PLANT_NODE, FIRMWARE_NODE = 1, 2
def start_host(firmware: Path, lcm_url: str | None, log_path: Path,
               append: bool = False) -> subprocess.Popen:
    """glider_fw on the LCM bus CAN0, its stderr (mode transitions, counters) in log_path
    (appended to when the firmware is started again: a restart fault). The mission is not on its
    command line: it is uploaded over the bus, as to the flight image (mission_upload.py)."""
    args = [str(firmware), "--can", "lcm:CAN0", "--node-id", str(FIRMWARE_NODE), "--idle-exit", "20"]
    if lcm_url:
        args += ["--lcm-url", lcm_url]
    with log_path.open("a" if append else "w") as log:  # the child keeps its own copy of the descriptor
        return subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=log)


def reserve_port() -> socket.socket:
    """A loopback port from the OS, kept bound (SO_REUSEADDR, not listening) while QEMU binds it
    too: nobody else gets the port between our choice and QEMU's bind (measured: a third bind is
    refused). Close it once QEMU listens."""
    s = socket.socket()
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    s.bind(("127.0.0.1", 0))
    return s


def qemu_command(image: Path, port: int) -> list[str]:
    """QEMU mps2-an386 with the image, its UART0 on a loopback TCP server (shared/notes: nodelay=on)."""
    return ["qemu-system-arm", "-M", "mps2-an386", "-nographic", "-monitor", "none",
            "-chardev", f"socket,id=c0,host=127.0.0.1,port={port},server=on,wait=off,nodelay=on",
            "-serial", "chardev:c0", "-kernel", str(image)]


def start_qemu(image: Path, log_path: Path) -> tuple[subprocess.Popen, can.BusABC]:
    """QEMU mps2-an386 running the flight image, and the python-can `slcan` bus on its UART."""
    if shutil.which("qemu-system-arm") is None:
        raise SilError("qemu-system-arm not found (run `make setup`)")
    with reserve_port() as held, log_path.open("w") as log:
        port = held.getsockname()[1]
        qemu = subprocess.Popen(qemu_command(image, port), stdout=subprocess.DEVNULL, stderr=log)
        return qemu, _open_slcan(qemu, port, log_path)


QEMU_START_S = 20.0  # s for QEMU's serial socket to open: 5 s was too short beside two busy cores (test-all)


def _open_slcan(qemu: subprocess.Popen, port: int, log_path: Path) -> can.BusABC:
    deadline = time.monotonic() + QEMU_START_S
    while time.monotonic() < deadline:
        try:
            bus = can.Bus(interface="slcan", channel=f"socket://127.0.0.1:{port}", sleep_after_open=0)
        except (can.CanError, OSError):
            if qemu.poll() is not None:
                break
            time.sleep(0.05)
            continue
        # pyserial's socket:// leaves Nagle on: the second small write of a step then waits for
        # QEMU's delayed ACK, 44 ms a step (measured). Its socket is private; set it if it is there.
        sock = getattr(getattr(bus, "serialPortOrig", None), "_socket", None)
        if sock is not None:
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        return bus
    qemu.kill()
    raise SilError(f"QEMU's serial socket on port {port} did not open in {QEMU_START_S:g} s (see {log_path})")


def stop(proc: subprocess.Popen) -> None:
    proc.terminate()
    try:
        proc.wait(timeout=5)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
