"""The plant and its firmware fly on one CPU (glider_sil/cpu_pair.py): runs at once get different
CPUs, the claim is released with the run, and the results never depend on where a run flew."""
import os
import subprocess
import sys
import threading
import time

import pytest

from glider_sil import cpu_pair
from glider_sil.cpu_pair import CpuClaim
from glider_sil.runner import run
from glider_sil.scenario import load_scenario

CPUS = sorted(os.sched_getaffinity(0))
needs_two = pytest.mark.skipif(len(CPUS) < 2, reason="needs two CPUs to choose between")


@pytest.fixture
def locks(tmp_path, monkeypatch):
    """Claims in a folder of the test's own: real runs elsewhere on the machine hold theirs in /tmp."""
    monkeypatch.setattr(cpu_pair, "LOCK_DIR", tmp_path)
    return tmp_path


@needs_two
def test_claims_at_once_get_different_cpus_then_none_is_left(locks):
    before = os.sched_getaffinity(0)
    claims = [CpuClaim() for _ in CPUS]
    try:
        got = [c.cpu for c in claims]
        assert sorted(got) == CPUS  # one each: no two runs share a CPU
        assert os.sched_getaffinity(0) == {got[-1]}
        extra = CpuClaim()
        assert extra.cpu is None  # every CPU is claimed: this run goes unpinned
        extra.release()
    finally:
        for c in reversed(claims):
            c.release()
    assert os.sched_getaffinity(0) == before  # the old affinity is back
    with CpuClaim() as again:  # and the released CPUs are free again
        assert again.cpu in CPUS


@needs_two
def test_a_claim_held_by_another_process_is_respected_and_freed_when_it_dies(locks):
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time; from glider_sil import cpu_pair; "
         f"cpu_pair.LOCK_DIR = __import__('pathlib').Path({str(locks)!r}); "
         "c = cpu_pair.CpuClaim(); print(c.cpu, flush=True); time.sleep(60)"],
        stdout=subprocess.PIPE, text=True)
    try:
        theirs = int(holder.stdout.readline())
        with CpuClaim() as mine:
            assert mine.cpu is not None and mine.cpu != theirs
    finally:
        holder.kill()  # a crash: the kernel drops its lock with its descriptors
        holder.wait()
    claims = [CpuClaim() for _ in CPUS]
    try:
        assert sorted(c.cpu for c in claims) == CPUS
    finally:
        for c in claims:
            c.release()


def test_explicit_cpu_and_none(locks):
    with CpuClaim(CPUS[-1]) as c:
        assert c.cpu == CPUS[-1] and os.sched_getaffinity(0) == {CPUS[-1]}
    with CpuClaim("none") as c:
        assert c.cpu is None and os.sched_getaffinity(0) == set(CPUS)
    with pytest.raises(ValueError, match="not one this process may run on"):
        CpuClaim(max(CPUS) + 64)


def test_the_firmware_flies_on_the_plants_cpu_and_results_do_not_depend_on_it(firmware, locks, tmp_path):
    sc = load_scenario("default.toml")
    seen = {}

    def watch():  # the firmware's affinity while the run flies
        deadline = time.time() + 10
        while time.time() < deadline and "fw" not in seen:
            for pid in subprocess.run(["pgrep", "-P", str(os.getpid()), "glider_fw"], capture_output=True,
                                      text=True).stdout.split():
                seen["fw"] = os.sched_getaffinity(int(pid))
            time.sleep(0.05)

    w = threading.Thread(target=watch)
    w.start()
    pinned = run(sc, tmp_path / "auto", max_steps=1500, cpu="auto")
    w.join()
    free = run(sc, tmp_path / "none", max_steps=1500, cpu="none")
    if len(CPUS) >= 2:
        assert len(seen["fw"]) == 1  # glider_fw inherited the plant's single CPU
    assert pinned.trace.z == free.trace.z and pinned.trace.theta == free.trace.theta  # bit for bit
    assert pinned.trace.mode == free.trace.mode and pinned.transitions == free.transitions
    assert os.sched_getaffinity(0) == set(CPUS)
