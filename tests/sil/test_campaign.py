"""`glider-sil campaign` (issue 14): members are real lockstep runs of the firmware binary, flown
by real dask.distributed workers (a LocalCluster, or a `dask scheduler` + `dask worker` pair over
TCP on loopback), each member in a network namespace of its own."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from glider_sil.campaign.execute import run_campaign
from glider_sil.campaign.member import VOLATILE
from glider_sil.campaign.report import write_report
from glider_sil.campaign.spec import CampaignError, load_campaign
from glider_sil.scenario import SCENARIO_DIR, load_scenario

VENV_BIN = Path(sys.executable).parent


def identical_view(summary: dict) -> dict:
    """A summary without what describes the machine and the moment (wall time, LCM port)."""
    return {k: v for k, v in summary.items() if k not in VOLATILE}


def small_campaign(tmp_path: Path, n: int = 3, compare: str = "none") -> Path:
    """n short missions (40 m) that differ by their noise seed and head current."""
    p = tmp_path / "small.toml"
    p.write_text(f'name = "small"\nbase = "{SCENARIO_DIR / "default.toml"}"\nseed = 5\ncompare = "{compare}"\n'
                 f'member_timeout_s = 300\n[grid]\ntarget_depth = [40.0]\n[random]\ndraws = {n}\n'
                 f'seed = {{ integers = [1, 100000] }}\n"current.u_c" = {{ uniform = [-0.2, 0.0] }}\n')
    return p


def summaries(out: Path) -> dict:
    return {p.stem: identical_view(json.loads(p.read_text())["summary"]) for p in sorted((out / "results").glob("*.json"))}


@pytest.mark.slow  # a campaign (98 s and 65 s here): `make test-all`, as the brief puts campaigns
def test_smoke_campaign_on_a_local_cluster_lands_every_member_with_a_report(firmware, tmp_path):
    """The shipped smoke campaign through a real LocalCluster of 2 workers: every member completes
    with its summary, a re-run of one member alone with `glider-sil run` gives the same summary,
    and the report names every member's figure."""
    out = tmp_path / "smoke"
    p = subprocess.run([sys.executable, "-m", "glider_sil.cli", "campaign", "smoke.toml", "--out", str(out),
                        "--workers", "2", "--json"], capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stderr
    res = json.loads(p.stdout)
    assert set(res) == {"members", "completed", "failed", "wall_time_s", "out"}
    assert res["members"] == res["completed"] == 4 and res["failed"] == 0
    recs = {r.stem: json.loads(r.read_text()) for r in (out / "results").glob("*.json")}
    assert len(recs) == 4 and len({r["worker"] for r in recs.values()}) == 2  # both workers flew
    for r in recs.values():
        s = r["summary"]
        assert s["ended"] == "mission over" and s["surfaced"] and not s["stalled"]
        # the default mission flies within 2 % of the achievable optimum (test_closed_loop pins it
        # tighter); here it shows every member was judged against its own optimum
        assert 0.98 < s["fraction_of_achievable"] < 1.01
    lines = (out / "results.csv").read_text().splitlines()
    assert len(lines) == 5 and lines[0].startswith("name,status,range_m")
    report = (out / "report.md").read_text()
    assert all(f"`{n}`" in report for n in recs) and "range / achievable optimum" in report
    assert (out / "distribution.png").stat().st_size > 5000
    # one member again, alone, as a user would re-run it
    alone = tmp_path / "alone"
    p = subprocess.run([sys.executable, "-m", "glider_sil.cli", "run", str(out / "members" / "smoke-0001.toml"),
                        "--compare", "optimum", "--out", str(alone)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert identical_view(json.loads((alone / "summary.json").read_text())) == identical_view(recs["smoke-0001"]["summary"])


@pytest.mark.slow  # a campaign (98 s and 65 s here): `make test-all`, as the brief puts campaigns
def test_one_worker_two_workers_and_a_tcp_scheduler_give_identical_summaries(firmware, tmp_path):
    c = load_campaign(small_campaign(tmp_path))
    one = run_campaign(c, tmp_path / "one", workers=1, progress=False)
    two = run_campaign(c, tmp_path / "two", workers=2, progress=False)
    assert one["completed"] == two["completed"] == 3
    sched_file = tmp_path / "scheduler.json"
    procs = [subprocess.Popen([str(VENV_BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", "0",
                               "--no-dashboard", "--scheduler-file", str(sched_file)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        for _ in range(300):
            if sched_file.exists() and sched_file.stat().st_size:
                break
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        procs.append(subprocess.Popen([str(VENV_BIN / "dask"), "worker", address, "--nthreads", "1",
                                       "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        tcp = run_campaign(c, tmp_path / "tcp", scheduler=address, progress=False)
    finally:
        for pr in reversed(procs):
            pr.terminate()
            pr.wait(timeout=30)
    assert tcp["completed"] == 3
    a, b, t = summaries(tmp_path / "one"), summaries(tmp_path / "two"), summaries(tmp_path / "tcp")
    assert len(a) == 3 and a == b == t
    assert len({s["range_m"] for s in a.values()}) == 3  # the members really differ


def test_a_killed_worker_costs_no_member_and_an_interrupted_campaign_resumes(firmware, tmp_path):
    """SIGKILL a worker while it flies a member: the scheduler gives the member to a worker again,
    the campaign finishes with every member completed, and the lost attempt's folder is kept
    and named in the record. Then a second call finds nothing left to fly."""
    c = load_campaign(small_campaign(tmp_path, n=4))
    out = tmp_path / "camp"
    killed = []

    def kill_a_worker(rec):
        if killed:
            return
        for _ in range(400):  # a worker's member is running once its .part folder exists
            parts = list((out / "runs").glob("*.part-*"))
            if parts:
                pid = int(parts[0].name.rsplit("-", 1)[1])
                os.kill(pid, signal.SIGKILL)
                killed.append((parts[0].name, pid))
                return
            time.sleep(0.05)

    res = run_campaign(c, out, workers=2, progress=False, on_result=kill_a_worker)
    assert killed, "no member was running to kill"
    assert res["completed"] == 4 and res["failed"] == 0
    recs = [json.loads(p.read_text()) for p in (out / "results").glob("*.json")]
    lost = [r for r in recs if killed[0][0] in r["lost_attempts"]]
    assert len(lost) == 1 and lost[0]["status"] == "completed"
    assert not lost[0]["worker"].endswith(f":{killed[0][1]}")
    again = run_campaign(c, out, workers=1, progress=False)
    assert again["completed"] == 4 and again["wall_time_s"] < 5.0  # no cluster started: nothing to fly


def test_a_member_that_cannot_fly_is_recorded_and_never_stops_the_campaign(firmware, tmp_path):
    """Members that overrun their wall-time limit (1 s here) are stopped and recorded as hung with
    their reason, each in turn: one stuck member does not stop the next."""
    p = small_campaign(tmp_path, n=2)
    p.write_text(p.read_text().replace("member_timeout_s = 300", "member_timeout_s = 1"))
    c = load_campaign(p)
    res = run_campaign(c, tmp_path / "hung", workers=1, progress=False)
    assert res["completed"] == 0 and res["failed"] == 2
    rec = json.loads((tmp_path / "hung" / "results" / "small-0000.json").read_text())
    assert rec["status"] == "hung" and "1 s of wall time" in rec["reason"]
    write_report(c, tmp_path / "hung")
    assert "| `small-0000` | hung |" in (tmp_path / "hung" / "report.md").read_text()


def test_campaign_members_are_valid_scenarios_and_bad_campaigns_name_the_key(tmp_path):
    c = load_campaign("table33_35.toml", members_dir=tmp_path / "m")
    assert len(c.members) >= 200
    currents = {json.dumps(m.values["current"], sort_keys=True) for m in c.members}
    assert len(currents) == 16  # Table 3.3's ten horizontal and Table 3.5's six nonzero vertical
    sc = load_scenario(tmp_path / "m" / f"{c.members[7].name}.toml")
    assert sc.name == c.members[7].name
    assert load_campaign("table33_35.toml").digest() == c.digest()  # the same file, the same members
    for body, key in (('base = "default.toml"\n[grid]\n"current.u_c" = [9.0]', "current.u_c"),
                      ('base = "default.toml"\n[grid]\nfaults = ["nope"]', "nope"),
                      ('base = "default.toml"\n[random]\nseed = { gauss = [1, 2] }', "random.seed"),
                      ('base = "nope.toml"', "base"), ('base = "\\n"', "base: '\\\\n': scenario file not found"),
                      ('bass = 1', "bass")):
        bad = tmp_path / "bad.toml"
        bad.write_text(body)
        with pytest.raises(CampaignError, match=key.replace(".", r"\.")):
            load_campaign(bad, members_dir=tmp_path / "bad")
    p = subprocess.run([sys.executable, "-m", "glider_sil.cli", "campaign", str(bad), "--out", str(tmp_path / "o")],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and p.stderr.count("\n") == 1


def _row_of(current: dict) -> str:
    """The Table 3.3 / 3.5 scenario name of a campaign member's current."""
    from test_sweeps import FLOORS
    for name in FLOORS:
        c = load_scenario(f"{name}.toml").current
        if abs(c.u_surface - current.get("u_c", 0.0)) < 1e-9 and abs(c.w_c - current.get("w_c", 0.0)) < 1e-9:
            return name
    raise KeyError(current)


@pytest.mark.slow
def test_table33_35_campaign_of_208_members_holds_every_row_under_noise(firmware, tmp_path):
    """208 members (16 currents x 13 noise draws) on a LocalCluster of 2: every member lands, none
    stalls, and every member holds its row's floor of tests/sil/test_sweeps.py (measured on one
    noise seed) less 0.005: with its sensor noise drawn from depth 5-30 mm and pitch 1-4 mrad, no
    member fell more than 0.001 below its row's single run (measured 2026-12-16). Only the two
    downdrafts the Slocum cannot climb through (0.15 and 0.20 m/s) abort, for that reason."""
    from test_sweeps import FLOORS
    c = load_campaign("table33_35.toml")
    res = run_campaign(c, tmp_path, workers=2, progress=False)
    assert res["members"] == res["completed"] == 208
    write_report(c, tmp_path)
    for p in (tmp_path / "results").glob("*.json"):
        r = json.loads(p.read_text())
        s, row = r["summary"], _row_of(r["values"]["current"])
        assert not s["stalled"], (r["name"], row)
        assert s["fraction_of_achievable"] >= FLOORS[row] - 0.005, (r["name"], row, s["fraction_of_achievable"])
        if s["aborted"]:
            assert row in ("table35_down015", "table35_down020"), (r["name"], row)
            assert [e["reason"] for e in s["transitions"] if e["to"] == "ABORT"] == ["climb makes no way"]
