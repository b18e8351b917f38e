"""LCM's UDP multicast stays on this machine only inside a private network namespace."""
from __future__ import annotations

import shutil
import socket

LCM_GROUP = "239.255.76.67"  # LCM's default multicast group; a run differs by its port


def private_lcm_url() -> tuple[socket.socket, str]:
    """An LCM URL of this run's own: LCM's group on a UDP port from the OS, kept bound (with
    SO_REUSEADDR, as LCM binds it) for the run, so no other run picks the same port and two runs in
    one namespace never hear each other. Close the socket when the run ends."""
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    s.bind(("", 0))
    return s, f"udpm://{LCM_GROUP}:{s.getsockname()[1]}?ttl=0"


def netns_ready() -> bool:
    """True inside a private network namespace with multicast routed on loopback."""
    try:  # /proc/net/dev lists the interfaces of this process's network namespace
        lines = open("/proc/net/dev").read().splitlines()[2:]
    except OSError:
        return False
    ifaces = sorted(line.split(":")[0].strip() for line in lines)
    return ifaces == ["lo"] and shutil.which("ip") is not None
