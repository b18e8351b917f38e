"""One campaign member, run where a Dask worker runs it: `glider-sil run MEMBER.toml` as a child
process in a network namespace of its own, so

- its LCM traffic is confined to it, wherever the worker lives (a worker on a cluster node needs
  the network to reach its scheduler, so the worker itself cannot sit in a private namespace);
- a crash or a hang of the run (plant or firmware) is the member's outcome, not the worker's;
- the campaign flies exactly what `glider-sil run` flies alone: the same summary.

The child dies with its worker (PR_SET_PDEATHSIG, kept across the exec chain unshare -> sh ->
python), so a killed worker leaves no run behind to write into a folder the re-run will use.
Runs write into a temporary folder renamed into place when they end: a folder is whole or absent."""
from __future__ import annotations

import ctypes
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

# summary.json keys that describe the machine and the moment, not the flight: left out when two
# runs of one member are compared (campaign.identical_view)
VOLATILE = ("speed_factor", "wall_time_s", "wall_split_s", "lcm_url")
NETNS_SETUP = "ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo"


def _die_with_parent() -> None:  # runs in the child between fork and exec
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    os.setsid()  # its own process group: a timeout stops the whole run, firmware included


def netns_command(argv: list[str]) -> list[str]:
    """argv in a new user and network namespace with multicast routed on loopback."""
    return ["unshare", "-rn", "sh", "-c", f'{NETNS_SETUP} && exec "$@"', "member", *argv]


def _tail(b: bytes, n: int = 2000) -> str:
    return b.decode("utf-8", "replace")[-n:]


def run_member(member: str, run_dir: str, compare: str, timeout_s: float, optimum_cache: str | None) -> dict:
    """Fly one member; returns its record (status, exit code, summary or the reason it has none)."""
    run_dir_p = Path(run_dir)
    tmp = run_dir_p.with_name(f"{run_dir_p.name}.part-{socket.gethostname()}-{os.getpid()}")
    shutil.rmtree(tmp, ignore_errors=True)
    argv = [sys.executable, "-m", "glider_sil.cli", "run", member, "--out", str(tmp), "--compare", compare, "--json"]
    if optimum_cache:
        argv += ["--optimum-cache", optimum_cache]
    env = {k: v for k, v in os.environ.items() if k != "GG_IN_NETNS"}
    t0 = time.perf_counter()
    p = subprocess.Popen(netns_command(argv), stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env,
                         preexec_fn=_die_with_parent)
    try:
        out, err = p.communicate(timeout=timeout_s)
        status = {0: "completed", 2: "bad_input", 3: "failed"}.get(p.returncode, "failed")
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGTERM)  # glider-sil stops its firmware and keeps the logs
        try:
            out, err = p.communicate(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            out, err = p.communicate()
        status = "hung"
    rec = {"name": Path(member).stem, "member": member, "status": status, "exit": p.returncode,
           "wall_s": time.perf_counter() - t0, "worker": f"{socket.gethostname()}:{os.getpid()}",
           "run_dir": run_dir, "summary": None}
    summary = tmp / "summary.json"
    if status == "completed" and summary.exists():
        rec["summary"] = json.loads(summary.read_text())
    elif status == "completed":
        status = rec["status"] = "failed"  # exit 0 without a summary
    if status != "completed":
        rec["stderr"] = _tail(err)
        lines = _tail(err, 400).strip().splitlines()
        rec["reason"] = (f"still running after {timeout_s:.0f} s of wall time: stopped" if status == "hung"
                         else lines[-1] if lines else f"exit {p.returncode}")
        if tmp.exists():
            (tmp / "member_stderr.txt").write_bytes(err)
    if tmp.exists():
        shutil.rmtree(run_dir_p, ignore_errors=True)
        os.replace(tmp, run_dir_p)
    return rec
