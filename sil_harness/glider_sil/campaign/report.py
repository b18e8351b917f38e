"""OUT/report.md and its plots, from the member records in OUT/results/: the distribution of
range over the achievable optimum, the stall and abort counts with their reasons, the worst
members with their scenario files, and the range fraction against each varied dimension."""
from __future__ import annotations

import json
import math
from collections import Counter
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..report import abort_reason  # noqa: E402
from .execute import load_records  # noqa: E402
from .spec import Campaign  # noqa: E402

WORST = 10


def figure_of_merit(s: dict) -> tuple[str, float | None]:
    """(what, value): range over the achievable optimum where the run has it, else over the
    offline optimum, else the range itself."""
    for k, what in (("fraction_of_achievable", "range / achievable optimum"),
                    ("fraction_of_optimum", "range / offline optimum"), ("range_m", "range (m)")):
        if s.get(k) is not None:
            return what, s[k]
    return "range (m)", None


def _numeric(v) -> float | None:
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None


def _label(v) -> str:
    return v if isinstance(v, str) else json.dumps(v, separators=(",", ":"))


def _plots(c: Campaign, recs: list[dict], out: Path) -> list[str]:
    done = [r for r in recs if r["status"] == "completed"]
    merits = [(r, figure_of_merit(r["summary"])) for r in done]
    what = merits[0][1][0] if merits else "range"
    vals = [v for _, (_, v) in merits if v is not None]
    files = []
    if vals:
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.hist(vals, bins=min(40, max(5, len(vals) // 4)))
        ax.set_xlabel(what)
        ax.set_ylabel("members")
        ax.set_title(f"campaign {c.name}: {len(vals)} members")
        fig.tight_layout()
        fig.savefig(out / "distribution.png", dpi=80)
        plt.close(fig)
        files.append("distribution.png")
    dims = [d for d in c.dimensions if len({_label(r["values"].get(d)) for r in done}) > 1]
    if dims and vals:
        fig, axes = plt.subplots(len(dims), 1, figsize=(7, 2.8 * len(dims)), squeeze=False)
        for ax, d in zip(axes[:, 0], dims):
            xs = [r["values"].get(d) for r, _ in merits]
            ys = [v for _, (_, v) in merits]
            if all(_numeric(x) is not None for x in xs):
                ax.plot(xs, ys, "o", ms=3, alpha=0.6)
            else:  # categories (a current table, a fault list): one column each
                cats = sorted({_label(x) for x in xs})
                ax.plot([cats.index(_label(x)) for x in xs], ys, "o", ms=3, alpha=0.6)
                ax.set_xticks(range(len(cats)), [cat[:28] for cat in cats], rotation=30, ha="right", fontsize=7)
            ax.set_xlabel(d)
            ax.set_ylabel(what, fontsize=8)
            ax.grid(True, alpha=0.3)
        fig.tight_layout()
        fig.savefig(out / "sensitivity.png", dpi=80)
        plt.close(fig)
        files.append("sensitivity.png")
    return files


def _sensitivity(c: Campaign, done: list[dict]) -> list[str]:
    """Per varied dimension: the slope and correlation of the figure against a number, or the
    mean and worst figure per category."""
    import numpy as np
    rows = []
    for d in c.dimensions:
        pairs = [(r["values"].get(d), figure_of_merit(r["summary"])[1]) for r in done]
        pairs = [(x, y) for x, y in pairs if y is not None]
        if len({_label(x) for x, _ in pairs}) < 2:
            continue
        if all(_numeric(x) is not None for x, _ in pairs):
            x, y = np.array([p[0] for p in pairs], float), np.array([p[1] for p in pairs], float)
            slope = np.polyfit(x, y, 1)[0]
            corr = np.corrcoef(x, y)[0, 1] if y.std() > 0 else 0.0
            rows.append(f"| `{d}` | slope {slope:+.3g} per unit, correlation {corr:+.2f} |")
        else:
            groups: dict[str, list[float]] = {}
            for x, y in pairs:
                groups.setdefault(_label(x), []).append(y)
            parts = [f"{k[:40]}: mean {np.mean(v):.3f}, worst {min(v):.3f} ({len(v)})" for k, v in sorted(groups.items())]
            rows.append(f"| `{d}` | {'; '.join(parts).replace('|', '/')} |")
    return ["", "## Sensitivity", "", "| dimension | figure against it |", "|---|---|", *rows] if rows else []


def write_report(c: Campaign, out: str | Path) -> Path:
    out = Path(out)
    recs = list(load_records(c, out).values())
    done = [r for r in recs if r["status"] == "completed"]
    not_done = [r for r in recs if r["status"] != "completed"]
    files = _plots(c, recs, out)
    lines = [f"# Campaign `{c.name}`", "",
             f"Campaign file `{c.path}`, base scenario `{c.base}`, seed {c.seed}, members judged against: {c.compare}.",
             f"Varied: {', '.join(f'`{d}`' for d in c.dimensions) or 'nothing'}.", "",
             f"- members: {len(c.members)}; with a record: {len(recs)}; completed: {len(done)}; "
             f"failed, hung or lost: {len(not_done)}"]
    if done:
        what = figure_of_merit(done[0]["summary"])[0]
        vals = sorted(v for v in (figure_of_merit(r["summary"])[1] for r in done) if v is not None)
        if vals:
            q = lambda f: vals[min(len(vals) - 1, int(f * len(vals)))]  # noqa: E731
            lines.append(f"- {what}: min {vals[0]:.3f}, 5 % {q(0.05):.3f}, median {q(0.5):.3f}, "
                         f"95 % {q(0.95):.3f}, max {vals[-1]:.3f}")
        stalls = [r for r in done if r["summary"].get("stalled")]
        aborts = Counter(abort_reason(r["summary"]) for r in done if r["summary"].get("aborted"))
        unsurfaced = [r for r in done if not r["summary"].get("surfaced")]
        lines.append(f"- stalled: {len(stalls)}; aborted: {sum(aborts.values())}"
                     + (" (" + ", ".join(f"{k}: {n}" for k, n in aborts.most_common()) + ")" if aborts else "")
                     + f"; did not surface: {len(unsurfaced)}")
        lines.append(f"- max |alpha| over all members: {math.degrees(max(r['summary']['max_alpha'] for r in done)):.1f} deg")
    if not_done:
        lines += ["", "## Members without a result", "", "| member | status | reason | logs |", "|---|---|---|---|"]
        for r in not_done:
            reason = str(r.get("reason", "")).replace("|", "/")[:160]
            lines.append(f"| `{r['name']}` | {r['status']} | {reason} | `{r.get('run_dir')}` |")
    if done:
        ranked = sorted(done, key=lambda r: figure_of_merit(r["summary"])[1] or 0.0)[:WORST]
        lines += ["", f"## The {len(ranked)} worst members", "",
                  "| member | figure | stalled | abort | varied values | scenario |", "|---|---|---|---|---|---|"]
        for r in ranked:
            s = r["summary"]
            vals = "; ".join(f"{k}={_label(v)}" for k, v in r["values"].items()).replace("|", "/")
            merit = figure_of_merit(s)[1]
            lines.append(f"| `{r['name']}` | {merit:.3f} | {'yes' if s.get('stalled') else 'no'} | "
                         f"{abort_reason(s) or '-'} | {vals[:200]} | `members/{r['name']}.toml` |")
    lines += _sensitivity(c, done)
    lines += ["", *[f"![{f}]({f})" for f in files], ""]
    p = out / "report.md"
    p.write_text("\n".join(lines))
    return p
