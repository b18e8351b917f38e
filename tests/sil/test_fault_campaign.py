"""`glider-sil faults` (issue 11): the fault library flown and judged case by case. The judge's
checks are re-derived here from each case's summary and run folder, so a wrong verdict fails."""
import json
import subprocess
import sys

import pytest

from glider_sil.campaign.faults import fault_campaign
from glider_sil.campaign.spec import fault_library

QUICK = sorted(m.values["case"] for m in fault_campaign(quick=True).members)
# Cases that do not pass yet, each a strict xfail (it fails the suite the day it passes). None today:
# the jammed mass now rises slowly on the pump (it rose tail-first at speed) and a drifting pitch
# reading is found against the mass balance (the climb stalled 7 deg off).
NOT_YET: dict[str, str] = {}
ALL = sorted(fault_library())


def _fly(out, quick: bool):
    p = subprocess.run([sys.executable, "-m", "glider_sil.cli", "faults", *(["--quick"] if quick else []), "--out",
                        str(out), "--workers", "2", "--json"], capture_output=True, text=True, timeout=1800)
    assert p.returncode in (0, 1), p.stderr
    res = json.loads(p.stdout)
    rows = {r["case"]: r for r in json.loads((out / "faults.json").read_text())}
    assert res["cases"] == len(rows) == len(QUICK if quick else ALL)
    assert sorted(res["failed"]) == sorted(c for c, r in rows.items() if not r["pass"])
    assert (p.returncode == 1) == bool(res["failed"])
    return out, rows


@pytest.fixture(scope="module")
def quick_campaign(firmware, tmp_path_factory):
    return _fly(tmp_path_factory.mktemp("faults"), quick=True)


@pytest.fixture(scope="module")
def full_campaign(firmware, tmp_path_factory):
    return _fly(tmp_path_factory.mktemp("faults_all"), quick=False)


def test_quick_set_is_in_the_library_and_the_report_has_every_case(quick_campaign):
    out, rows = quick_campaign
    assert set(QUICK) <= set(fault_library()) and len(QUICK) >= 6
    md = (out / "faults.md").read_text()
    assert all(f"| `{c}` |" in md for c in QUICK)


def _cases(names):
    return [pytest.param(c, marks=pytest.mark.xfail(reason=NOT_YET[c], strict=True)) if c in NOT_YET else c
            for c in names]


def _check(campaign, case):
    out, rows = campaign
    r = rows[case]
    rec = json.loads((out / "results" / f"faults-{case}.json").read_text())
    s = rec["summary"]
    # never NaN, never beyond the actuator limits, whatever the fault (the plant audits every command)
    assert s["command_audit"]["commands"] > 1000
    assert s["command_audit"]["non_finite"] == 0 and s["command_audit"]["out_of_limits"] == 0
    # every frame the plant sent was counted by the firmware, accepted or rejected with a reason,
    # and every corruption injected is a CRC failure on the receiving side
    counted = sum(v for k, v in s["firmware_rx"].items() if k != "gap")
    assert counted == s["plant_tx"]["frames"] and r["frames_ok"], r["frames"]
    assert r["outcome"] == "COMPLETE" or (s["aborted"] and (s["surfaced"] or r["physics"]))
    assert not s["stalled"], f"max |alpha| at speed {r['max_alpha_deg']:.1f} deg"
    assert r["pass"]


@pytest.mark.parametrize("case", _cases(QUICK))
def test_fault_case_passes(quick_campaign, case):
    _check(quick_campaign, case)


@pytest.mark.slow
@pytest.mark.parametrize("case", _cases(ALL))
def test_every_fault_case_passes(full_campaign, case):
    """`make faults`, all of it (issue 11's Must-show), in `make test-all`."""
    _check(full_campaign, case)
