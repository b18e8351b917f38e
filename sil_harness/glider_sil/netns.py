"""LCM's UDP multicast stays on this machine only inside a private network namespace."""
from __future__ import annotations

import shutil


def netns_ready() -> bool:
    """True inside a private network namespace with multicast routed on loopback."""
    try:  # /proc/net/dev lists the interfaces of this process's network namespace
        lines = open("/proc/net/dev").read().splitlines()[2:]
    except OSError:
        return False
    ifaces = sorted(line.split(":")[0].strip() for line in lines)
    return ifaces == ["lo"] and shutil.which("ip") is not None
