"""Campaign throughput (issue 14): the same 8 default missions (compare none: the mission only)
on a LocalCluster of 1 worker, then of 2, on this machine. Prints missions per hour per worker
and the scaling. Each member is a full `glider-sil run` in its own network namespace, so the
figure includes process start-up, the summary, the plot and the estimator report."""
import os
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, os.path.dirname(__file__))
from common import report  # noqa: E402

MEMBERS = 8


def main() -> None:
    from glider_sil.campaign.execute import run_campaign
    from glider_sil.campaign.spec import load_campaign
    from glider_sil.scenario import SCENARIO_DIR
    with tempfile.TemporaryDirectory() as d:
        spec = Path(d) / "bench.toml"
        spec.write_text(f'name = "bench"\nbase = "{SCENARIO_DIR / "default.toml"}"\ncompare = "none"\n'
                        f'[random]\ndraws = {MEMBERS}\nseed = {{ integers = [1, 100000] }}\n')
        c = load_campaign(spec)
        rate = {1: [], 2: []}
        # 1, 2, 1: the first pass also warms the page cache; the two 1-worker passes show the noise
        for i, workers in enumerate((1, 2, 1)):
            res = run_campaign(c, Path(d) / f"pass{i}", workers=workers, progress=False)
            assert res["completed"] == MEMBERS, res
            rate[workers].append(MEMBERS / res["wall_time_s"] * 3600.0)
            report(f"campaign, {workers} worker(s): missions per hour per worker", rate[workers][-1] / workers, "/h",
                   extra=f"{MEMBERS} default missions in {res['wall_time_s']:.1f} s (cluster start included)")
        report("campaign scaling, 2 workers over 1", rate[2][0] / max(rate[1]), "x", goal=">= 1.6x on 2 cores",
               extra="against the faster 1-worker pass")


if __name__ == "__main__":
    main()
