"""db_tools report SESSION.hplog [--out DIR]: a session's review, one
self-contained HTML page (docs/session-log.md, "The session's review").

The page: a summary table, then on one time axis (seconds from the first
frame) the joints with their spread, the confidence, the latency per
frame, and bands where the outputs held (no hand, low confidence, the
watchdog), where the camera gave no frame, where the calibration recorded
or was advised again, with every event (a message hp_wrist said: faults,
reconnects, the calibration's result) marked where it happened and listed
below. Plots by matplotlib (Agg), embedded as PNG data and also written
beside the page."""
import base64
import html
import re
from pathlib import Path

import numpy as np

from . import hand_model as hm
from . import session_log as sl

FINGERS = [("thumb", range(0, 4)), ("index", range(4, 8)), ("middle", range(8, 12)), ("ring", range(12, 16)),
           ("little", range(16, 20))]
# what an event's text says, for its colour and the summary's counts
KINDS = [("camera", r"camera"), ("CAN", r"^CAN "), ("Maestro", r"Maestro"), ("Dynamixel", r"Dynamixel"),
         ("calibration", r"calibrat"), ("other", r"")]


def kind_of(text):
    return next(k for k, pat in KINDS if re.search(pat, text))


def event_times(s):
    """Each event's time on the frames' axis: its own monotonic time when the frames are on the same clock
    (a camera's), else the time of the frame before it in the file (a file source's virtual clock)."""
    if not len(s.t_capture):
        return np.zeros(len(s.events))
    lo, hi = s.t_capture[0] - 60, s.t_capture[-1] + 60
    own = all(lo <= t <= hi for t, _, _ in s.events)
    return np.array([t if own else s.t_capture[max(i, 0)] for t, i, _ in s.events])


def gaps(t, factor=1.75):
    """(start, end, frames missing) of every stretch without frames: longer than factor x the median
    interval (one frame missing is twice it)."""
    if len(t) < 3:
        return [], 0.0
    dt = np.diff(t)
    step = float(np.median(dt))
    out = [(t[i], t[i + 1], int(round(dt[i] / step)) - 1) for i in np.nonzero(dt > factor * step)[0]]
    return out, step


def spans(mask, t):
    """(start, end) of each run of True in mask, on times t."""
    out, start = [], None
    for k, m in enumerate(mask):
        if m and start is None:
            start = k
        if not m and start is not None:
            out.append((t[start], t[k - 1]))
            start = None
    if start is not None:
        out.append((t[start], t[-1]))
    return out


def summary(s, g, step):
    n = len(s.t_capture)
    dur = float(s.t_capture[-1] - s.t_capture[0]) if n > 1 else 0.0
    lat = (s.t_command - s.t_capture) * 1e3
    flag = lambda name: int(np.count_nonzero(s.flags & sl.FLAGS[name]))  # noqa: E731
    rows = [("log", f"version {s.version}, {s.size:,} bytes" + (f", damaged from byte {s.damaged_at:,} (the "
                                                                   "records before it shown)" if s.damaged_at >= 0
                                                                   else "")),
            ("duration", f"{dur:.1f} s ({dur / 60:.1f} min)"),
            ("frames", f"{n:,}" + (f", {1 / step:.1f} a second" if step else "")),
            ("pose", f"{np.count_nonzero(s.status == 0):,}"),
            ("no hand", f"{np.count_nonzero(s.status == 1):,}"),
            ("low confidence", f"{np.count_nonzero(s.status == 2):,}"),
            ("calibrating", f"{np.count_nonzero(s.status == 4):,}"),
            ("watchdog holds (frames)", f"{flag('watchdog_hold'):,}"),
            ("cut by the search's budget", f"{flag('budget_cut'):,}"),
            ("deadman released (frames)", f"{n - flag('enabled'):,}"),
            ("camera gaps", f"{len(g)}, {sum(m for _, _, m in g):,} frames missing, the longest "
                            f"{max((b - a for a, b, _ in g), default=0):.2f} s"),
            ("latency, capture to command", f"median {np.median(lat):.2f} ms, p99 {np.percentile(lat, 99):.2f} "
                                            f"ms, max {lat.max():.2f} ms" if n else "-"),
            ("events", ", ".join(f"{k} {c}" for k, c in _kind_counts(s).items()) or "none")]
    return rows


def _kind_counts(s):
    out = {}
    for _, _, text in s.events:
        k = kind_of(text)
        out[k] = out.get(k, 0) + 1
    return out


def _plot(s, g, et, t0):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = s.t_capture - t0
    posed = (s.status == 0) | (s.status == 2)
    fig, axes = plt.subplots(8, 1, figsize=(13, 17), sharex=True,
                             gridspec_kw={"height_ratios": [2, 2, 2, 2, 2, 1.3, 1.3, 1.1]})
    names = hm.JOINTS
    for ax, (finger, js) in zip(axes, FINGERS):
        for j in js:
            y = np.where(posed, s.pose[:, j], np.nan)
            line, = ax.plot(t, y, lw=0.9, label=names[j].replace(finger + "_", ""))
            sp = np.where(posed, s.spread[:, j], np.nan)
            if np.isfinite(sp).any():
                ax.fill_between(t, y - sp, y + sp, color=line.get_color(), alpha=0.15, lw=0)
        ax.set_ylabel(f"{finger}\ndeg")
        ax.legend(loc="upper right", fontsize=7, ncol=4)
    conf = np.where(posed, s.e_runner_up / np.maximum(s.e, 1), np.nan)
    axes[5].plot(t, conf, lw=0.8, color="tab:purple")
    axes[5].set_ylabel("runner-up E\n/ best E")
    axes[6].plot(t, (s.t_command - s.t_capture) * 1e3, lw=0.7, color="tab:gray")
    axes[6].set_ylabel("latency\nms")
    ax = axes[7]
    bands = [("no hand", s.status == 1, "tab:orange"), ("low confidence", s.status == 2, "gold"),
             ("watchdog hold", (s.flags & sl.FLAGS["watchdog_hold"]) != 0, "tab:red"),
             ("deadman released", (s.flags & sl.FLAGS["enabled"]) == 0, "tab:brown"),
             ("calibrating", s.calibration == 1, "tab:blue"), ("advised: calibrate again", s.calibration == 4,
                                                             "tab:cyan")]
    # one collection per band, per gap row and per kind of event (a long session has thousands of each)
    for row, (label, mask, colour) in enumerate(bands):
        bars = [(a, b - a + 1e-3) for a, b in spans(mask, t)]
        ax.broken_barh(bars, (row / 7, 1 / 7), transform=ax.get_xaxis_transform(), color=colour, lw=0)
        ax.text(1.002, (row + 0.5) / 7, label, transform=ax.transAxes, fontsize=7, va="center")
    holes = [(a - t0, b - a) for a, b, _ in g]
    for x in axes:
        x.broken_barh(holes, (0, 1), transform=x.get_xaxis_transform(), color="k", alpha=0.08, lw=0)
    ax.broken_barh(holes, (6 / 7, 1 / 7), transform=ax.get_xaxis_transform(), color="k", lw=0)
    ax.text(1.002, 6.5 / 7, "camera gap", transform=ax.transAxes, fontsize=7, va="center")
    ax.set_yticks([])
    colours = dict(zip([k for k, _ in KINDS], ["k", "tab:green", "tab:olive", "tab:pink", "tab:blue", "0.5"]))
    kinds = np.array([kind_of(text) for _, _, text in s.events])
    for k, colour in colours.items():
        xs = np.asarray(et)[kinds == k] - t0 if len(kinds) else []
        if len(xs):
            for x in axes:
                x.vlines(xs, 0, 1, transform=x.get_xaxis_transform(), color=colour, lw=0.6, alpha=0.7)
    ax.set_xlabel("seconds from the first frame (grey: no frames; lines: events, by kind)")
    fig.tight_layout()
    return fig


def report(path, out=None):
    """Write the page for session log `path` into `out` (default PATH.report/); returns the page's path."""
    s = sl.read(path)
    if not len(s.t_capture):
        raise sl.SessionLogError(f"{path}: no frame records" + (f" (damaged from byte {s.damaged_at})"
                                                                if s.damaged_at >= 0 else ""))
    out = Path(out or str(path) + ".report")
    out.mkdir(parents=True, exist_ok=True)
    g, step = gaps(s.t_capture)
    et = event_times(s)
    t0 = s.t_capture[0]
    fig = _plot(s, g, et, t0)
    png = out / "timeline.png"
    fig.savefig(png, dpi=90)
    import matplotlib.pyplot as plt
    plt.close(fig)
    rows = summary(s, g, step)
    page = out / "index.html"
    page.write_text(_html(path, rows, base64.b64encode(png.read_bytes()).decode(), s, et, t0))
    return page


def _html(path, rows, png64, s, et, t0):
    esc = html.escape
    table = "\n".join(f"<tr><th>{esc(k)}</th><td>{esc(v)}</td></tr>" for k, v in rows)
    events = "\n".join(f"<tr><td>{x - t0:.2f}</td><td>{esc(kind_of(text))}</td><td>{esc(text)}</td></tr>"
                       for x, (_, _, text) in zip(et, s.events)) or "<tr><td colspan=3>none</td></tr>"
    return f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>Session {esc(Path(path).name)}</title>
<style>body{{font-family:sans-serif;margin:1.5em}} table{{border-collapse:collapse}}
th,td{{border:1px solid #ccc;padding:2px 8px;text-align:left;font-size:13px}} img{{max-width:100%}}</style>
</head><body>
<h1>Session {esc(Path(path).name)}</h1>
<h2>Summary</h2>
<table>
{table}
</table>
<h2>Timeline</h2>
<img alt="joints, spread, confidence, latency, holds and events over time" src="data:image/png;base64,{png64}">
<h2>Events</h2>
<table><tr><th>s</th><th>kind</th><th>what hp_wrist said</th></tr>
{events}
</table>
</body></html>
"""
