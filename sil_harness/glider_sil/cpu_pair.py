"""The plant and its firmware share one CPU: the lockstep is strict ping-pong (one side always
waits for the other), so two cores buy nothing, while on this kind of machine (a VM) waking a
process on the other core is what costs. Measured here, an LCM round trip between two Python
processes: 294 us unpinned, 93 us pinned to two different cores, 32 us on one core; the default
mission went from 226x to 398x real time (benchmarks/bench_sil.py).

Runs that fly at once must not share a CPU: each run claims its CPU with a lock file (flock, so a
crashed run frees it), trying the idlest CPUs first; when every CPU is claimed the run goes
unpinned. A child started while the claim is held (the firmware) inherits the affinity."""
from __future__ import annotations

import fcntl
import os
import tempfile
import time
from pathlib import Path

LOCK_DIR = Path(os.environ.get("GLIDER_SIL_CPU_LOCKS", tempfile.gettempdir()))
SAMPLE_S = 0.02  # the window over which the CPUs' idle time orders them


def _idle_ticks() -> dict[int, int]:
    """Idle + iowait ticks per CPU, from /proc/stat."""
    out = {}
    try:
        lines = Path("/proc/stat").read_text().splitlines()
    except OSError:
        return out
    for line in lines:
        name, *f = line.split()
        if name.startswith("cpu") and name[3:].isdigit() and len(f) >= 5:
            out[int(name[3:])] = int(f[3]) + int(f[4])
    return out


def idlest_first(cpus: list[int]) -> list[int]:
    """The CPUs ordered by how idle they were over the last SAMPLE_S (ties: by number)."""
    a = _idle_ticks()
    time.sleep(SAMPLE_S)
    b = _idle_ticks()
    return sorted(cpus, key=lambda c: (-(b.get(c, 0) - a.get(c, 0)), c))


class CpuClaim:
    """Pins this process (and the children it starts while it holds the claim) to one CPU.
    request: "auto" (a free CPU, idlest first, or none when all are claimed), "none", or a CPU
    number (pinned without a lock: the caller chose). Restores the old affinity on release."""

    _held: list["CpuClaim"] = []  # this process's claims: a claim inside one chooses as the first did

    def __init__(self, request: str | int = "auto"):
        self.cpu: int | None = None
        self._fd: int | None = None
        self._old = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else None
        if self._old is None or request == "none":
            return
        if self._held:  # as the first claim found it
            self._old = self._held[0]._old
        allowed = sorted(self._old)
        if request != "auto":
            cpu = int(request)
            if cpu not in allowed:
                raise ValueError(f"CPU {cpu} is not one this process may run on ({allowed})")
            self._pin(cpu)
            return
        if len(allowed) < 2:
            return  # already on one CPU (taskset, a cgroup): nothing to choose
        for cpu in idlest_first(allowed):
            fd = os.open(LOCK_DIR / f"gliderguide-cpu{cpu}.lock", os.O_RDONLY | os.O_CREAT, 0o666)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                os.close(fd)
                continue
            self._fd = fd
            self._pin(cpu)
            return

    def _pin(self, cpu: int) -> None:
        os.sched_setaffinity(0, {cpu})
        self.cpu = cpu
        self._held.append(self)

    def release(self) -> None:
        if self.cpu is not None and self._old is not None:
            self._held.remove(self)  # in any order: back to the newest claim still held, or to the start
            os.sched_setaffinity(0, {self._held[-1].cpu} if self._held else self._old)
        if self._fd is not None:
            os.close(self._fd)  # the lock goes with the descriptor
        self.cpu, self._fd = None, None

    def __enter__(self) -> "CpuClaim":
        return self

    def __exit__(self, *exc) -> None:
        self.release()
