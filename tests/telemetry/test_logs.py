"""LCM logs: recorded from real traffic, read back, summarised, plotted; bad logs handled."""
import threading
import time

import lcm
import pytest

from glider_tools.telemetry import logs
from glider_tools.telemetry.plots import plot_log
from gg_lcm import guidance_state_t


def test_read_decodes_every_known_message_and_reports_unknown(dive_log):
    t = logs.read_log(dive_log)
    assert t.events == 3 * 1200 + 1 and t.error is None
    assert {k: len(v) for k, v in t.rows.items()} == {"TRUTH": 1200, "GUIDANCE": 1200, "CAN0": 1200}
    assert t.unknown == {"SOMETHING_ELSE": 1}
    assert t.rows["CAN0"][500]["message"] == "NAV_DEPTH" and t.rows["CAN0"][500]["status"] == "ok"
    assert t.rows["CAN0"][500]["depth"] == pytest.approx(7.0, abs=0.01)


def test_summary_and_csv(dive_log, tmp_path):
    t = logs.read_log(dive_log)
    s = logs.summary(t, target_depth=5.0)
    assert s["dive_leg_time_s"] == pytest.approx(5.0 / 0.14, abs=0.11)
    assert s["dive_leg_range_m"] == pytest.approx(0.3 * 5.0 / 0.14, abs=0.05)
    assert [m["mode"] for m in s["mode_changes"]] == ["DIVE", "GLIDE_DOWN", "PULLUP", "GLIDE_UP"]
    files = logs.write_csv(t, tmp_path / "csv")
    assert sorted(p.name for p in files) == ["CAN0.csv", "GUIDANCE.csv", "TRUTH.csv"]
    lines = (tmp_path / "csv" / "TRUTH.csv").read_text().splitlines()
    assert len(lines) == 1201 and "sim_time" in lines[0] and "log_time_s" in lines[0]


def test_truncated_log_keeps_what_was_read(dive_log, tmp_path):
    data = dive_log.read_bytes()
    cut = tmp_path / "cut.lcmlog"
    cut.write_bytes(data[: len(data) // 2])
    t = logs.read_log(cut)
    n = sum(len(v) for v in t.rows.values())
    assert 1000 < n < 3600
    corrupt = tmp_path / "corrupt.lcmlog"
    b = bytearray(data)
    b[len(b) // 3: len(b) // 3 + 64] = b"\xff" * 64  # garbage inside an event header
    corrupt.write_bytes(bytes(b))
    t2 = logs.read_log(corrupt)
    assert sum(len(v) for v in t2.rows.values()) > 1000
    with pytest.raises(logs.LogError, match="not found"):
        logs.read_log(tmp_path / "missing.lcmlog")


def test_record_real_lcm_traffic_loses_nothing(netns, tmp_path):
    out = tmp_path / "rec.lcmlog"
    stop = threading.Event()
    result = {}
    progress = {}
    th = threading.Thread(target=lambda: result.update(n=logs.record(out, stop=stop, progress=progress)))
    th.start()
    deadline = time.monotonic() + 30.0  # generous: readiness and delivery by handshake, not by sleeping
    while not progress.get("ready") and time.monotonic() < deadline:
        time.sleep(0.01)
    lc = lcm.LCM()
    for k in range(200):  # paced like telemetry (a same-process burst overflows UDP buffers)
        g = guidance_state_t()
        g.step = k
        lc.publish("GUIDANCE", g.encode())
        lc.publish("OTHER", b"x" * 10)
        time.sleep(0.002)
    while progress.get("events", 0) < 400 and time.monotonic() < deadline:
        time.sleep(0.01)
    stop.set()
    th.join(timeout=5)
    assert result["n"] == 400
    t = logs.read_log(out)
    assert [r["step"] for r in t.rows["GUIDANCE"]] == list(range(200))
    assert t.unknown == {"OTHER": 200}


def test_plots_are_produced_and_not_empty(dive_log, tmp_path, slocum):
    files = plot_log(logs.read_log(dive_log), tmp_path / "png", slocum)
    assert len(files) == 7
    assert all(p.stat().st_size > 5000 for p in files)


def test_watch_shows_live_state(netns):
    import io

    from glider_tools.telemetry.watch import watch
    out = io.StringIO()
    stop = threading.Event()

    def publish():
        lc = lcm.LCM()
        k = 0
        while not stop.is_set():
            g = guidance_state_t()
            g.step, g.mode, g.sim_time, g.m_depth, g.x_u_c = k, 2, 0.1 * k, 12.5, -0.19
            lc.publish("GUIDANCE", g.encode())
            k += 1
            time.sleep(0.01)
    th = threading.Thread(target=publish)
    th.start()
    n = watch(duration_s=60.0, out=out, max_updates=30)  # the deadline only guards a broken bus
    stop.set()
    th.join()
    screen = out.getvalue()
    assert n == 30
    assert "\x1b[H" in screen and "mode GLIDE_DOWN" in screen and "depth   12.50 m" in screen and "u -0.190" in screen
