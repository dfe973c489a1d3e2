#!/usr/bin/env python3
"""crowd_report: one self-contained HTML page about a crowdsim run folder or sweep folder.

    python3 crowd_report.py RUN_DIR|SWEEP_DIR [--out FILE.html]   (or: crowdsim report DIR)

Reads what `crowdsim run` wrote (scenario.json, trajectories.csv, metrics.csv, events.jsonl,
summary.json and, with --brain llm, llm.jsonl) and writes one HTML file (default
RUN_DIR/report.html) whose figures are inline base64 PNGs: no other file, no network, so the
page can be mailed or archived on its own. A folder holding sweep.json is a `crowdsim sweep`
folder: its page (default SWEEP_DIR/sweep_report.html) is sweep_report.py's, beside this
file. Exit status: 0 written, 1 a bad or unreadable folder (the message names the file),
2 a usage error.
"""

import argparse
import array
import base64
import csv
import html
import io
import json
import math
import os
import sys
import time

PROG = "crowd_report"

# Walking together, as the simulator counts it (sim/world/snapshot.cpp sampleMetrics):
# agents that name each other as cohesion neighbours and stand within this distance.
TOGETHER_DISTANCE_M = 3.0
# A pair is drawn as a walking group when it walked together at least this long in total
# (or a quarter of a shorter run): long enough that a pair passing within 3 m for a moment
# does not count, short enough to catch a pair walking from one stand to the next.
TOGETHER_MIN_SECONDS = 5.0
# Speeds in the speed map are of mobile agents only (staff at their stands stand still by
# design and would only pull the mean down); a cell needs this many samples to show a mean.
SPEED_MIN_SAMPLES = 5
# Figures are this wide; the page scales them down to the window.
FIG_WIDTH_IN = 12.0
DPI = 100


class ReportError(Exception):
    """A problem with the run folder; the message names the file."""


def fail(message, code=1):
    print(f"{PROG}: {message}", file=sys.stderr)
    sys.exit(code)


# ---------------------------------------------------------------------------------------
# Reading the run folder


def read_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except FileNotFoundError:
        raise ReportError(f"{path}: not found") from None
    except json.JSONDecodeError as e:
        raise ReportError(f"{path}: not valid JSON (line {e.lineno}: {e.msg})") from None
    except OSError as e:
        raise ReportError(f"{path}: cannot read ({e.strerror})") from None


def read_jsonl(path):
    """Every line of a JSON-lines file as an object; a bad line is an error naming it."""
    out = []
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            for n, line in enumerate(f, 1):
                if not line.strip():
                    continue
                try:
                    out.append(json.loads(line))
                except json.JSONDecodeError as e:
                    raise ReportError(f"{path}:{n}: not valid JSON ({e.msg})") from None
    except FileNotFoundError:
        raise ReportError(f"{path}: not found") from None
    except OSError as e:
        raise ReportError(f"{path}: cannot read ({e.strerror})") from None
    return out


def read_csv_columns(path, wanted, others=None):
    """The columns named in `wanted` ({name: int, float, str or another conversion}) of a CSV
    file with a header, numbers as typed arrays (8 bytes a value: a thousand agents'
    trajectories are millions of them), text as lists. With `others` (a conversion), every
    other column of the header too, after the wanted ones in the header's order (a sweep's
    table has a column per figure its runs had). Fields are read with the csv module, so
    quoted names (with commas or quotes) are fine."""
    try:
        with open(path, newline="", encoding="utf-8") as f:
            reader = csv.reader(f)
            try:
                header = next(reader)
            except StopIteration:
                raise ReportError(f"{path}: empty (no header line)") from None
            index = {name: i for i, name in enumerate(header)}
            missing = [name for name in wanted if name not in index]
            if missing:
                raise ReportError(f"{path}: no column {', '.join(repr(m) for m in missing)} in the header")
            if others is not None:
                wanted = dict(wanted, **{name: others for name in header if name not in wanted})
            picks = [(name, index[name], conv) for name, conv in wanted.items()]
            cols = {name: [] if conv is str else array.array("q" if conv is int else "d")
                    for name, conv in wanted.items()}
            for n, row in enumerate(reader, 2):
                if not row:
                    continue
                try:
                    for name, i, conv in picks:
                        cols[name].append(conv(row[i]))
                except (IndexError, ValueError) as e:
                    raise ReportError(f"{path}:{n}: bad row ({e})") from None
            return cols
    except FileNotFoundError:
        raise ReportError(f"{path}: not found") from None
    except OSError as e:
        raise ReportError(f"{path}: cannot read ({e.strerror})") from None


class Run:
    """What one run folder holds, read once."""

    def __init__(self, run_dir, np):
        self.dir = run_dir
        if not os.path.exists(run_dir):
            raise ReportError(f"{run_dir}: no such folder")
        if not os.path.isdir(run_dir):
            raise ReportError(f"{run_dir}: not a folder (give the folder `crowdsim run --out` wrote)")
        summary_path = os.path.join(run_dir, "summary.json")
        if not os.path.exists(summary_path):
            raise ReportError(f"{summary_path}: not found: not a finished crowdsim run folder "
                              "(crowdsim run writes summary.json last, when the run is complete)")
        self.summary = read_json(summary_path)
        self.scenario = read_json(os.path.join(run_dir, "scenario.json"))
        env = self.scenario.get("environment", {})
        params = self.scenario.get("parameters", {})
        self.fps = float(params.get("fps", 50))
        self.decision_interval = int(params.get("decision_interval", 100))
        self.bounds = env.get("bounds", {"min": [0, 0], "max": [1, 1]})
        self.walls = env.get("walls", [])
        self.obstacles = env.get("obstacles", [])
        self.locations = env.get("locations", [])
        self.facts = [f["id"] for f in self.scenario.get("facts", [])]
        self.agents = {a["id"]: a for a in self.scenario.get("agents", [])}

        # metrics.csv: the columns by name (another column may come and go; the order is no
        # contract), the fact and location columns named from the scenario.
        metrics_path = os.path.join(run_dir, "metrics.csv")
        base = {"frame": int, "time": float, "mean_speed": float, "dialogs": int,
                "walking_groups": int, "largest_walking_group": int}
        self.knows_cols = {f: "knows_" + f for f in self.facts}
        self.at_cols = {l["name"]: "at_" + l["name"] for l in self.locations}
        wanted = dict(base)
        wanted.update({c: int for c in self.knows_cols.values()})
        wanted.update({c: int for c in self.at_cols.values()})
        self.metrics = {k: np.asarray(v) for k, v in read_csv_columns(metrics_path, wanted).items()}

        traj_path = os.path.join(run_dir, "trajectories.csv")
        t = read_csv_columns(traj_path, {"frame": int, "agent": int, "x": float, "y": float,
                                         "vx": float, "vy": float})
        frames = np.asarray(t["frame"], dtype=np.int64)
        agents = np.asarray(t["agent"], dtype=np.int64)
        # Positions as [sampled frame, agent] grids; NaN where an agent was not active.
        self.frames = np.unique(frames)
        self.agent_ids = np.unique(agents)
        fi = np.searchsorted(self.frames, frames)
        ai = np.searchsorted(self.agent_ids, agents)
        shape = (len(self.frames), len(self.agent_ids))
        self.X = np.full(shape, np.nan)
        self.Y = np.full(shape, np.nan)
        self.S = np.full(shape, np.nan)
        self.X[fi, ai] = t["x"]
        self.Y[fi, ai] = t["y"]
        self.S[fi, ai] = np.hypot(np.asarray(t["vx"]), np.asarray(t["vy"]))
        self.column = {int(a): i for i, a in enumerate(self.agent_ids)}
        self.mobile = np.array([bool(self.agents.get(int(a), {}).get("mobile", True)) for a in self.agent_ids],
                               dtype=bool)

        self.events = read_jsonl(os.path.join(run_dir, "events.jsonl"))
        llm_path = os.path.join(run_dir, "llm.jsonl")
        self.llm = read_jsonl(llm_path) if os.path.exists(llm_path) else None
        self.llm_path = llm_path

    def name(self, agent_id):
        a = self.agents.get(agent_id)
        return a.get("name", "") if a else ""

    def seconds(self, frame):
        return frame / self.fps


# ---------------------------------------------------------------------------------------
# Analyses


def mutual_timeline(run):
    """[(first frame, {(a, b): a < b, both name the other as a cohesion neighbour})]: from the
    scenario's cohesion lists, then each time the decisions of events.jsonl changed them. A
    decision logged at frame f is applied at the start of the step from f to f+1, so the rows
    of frame f+1 are the first to show it (as metrics.csv does)."""
    state = {aid: set(a.get("cohesion_neighbours", [])) for aid, a in run.agents.items()}

    def mutual():
        return {(a, b) for a, ns in state.items() for b in ns if a < b and a in state.get(b, ())}

    timeline = [(0, mutual())]
    by_frame = {}
    for e in run.events:
        if e.get("type") == "decision":
            by_frame.setdefault(int(e["frame"]), []).append(e)
    for frame in sorted(by_frame):
        for e in by_frame[frame]:
            state[int(e["agent"])] = set(int(c) for c in e.get("cohesion", []))
        timeline.append((frame + 1, mutual()))
    return timeline


def together_masks(run, np):
    """{(a, b): bool array over the sampled frames}: when each pair walked together (both
    ways cohesion neighbours, within TOGETHER_DISTANCE_M)."""
    timeline = mutual_timeline(run)
    masks = {}
    n = len(run.frames)
    for k, (start, pairs) in enumerate(timeline):
        end = timeline[k + 1][0] if k + 1 < len(timeline) else math.inf
        lo = int(np.searchsorted(run.frames, start, side="left"))
        hi = n if end == math.inf else int(np.searchsorted(run.frames, end, side="left"))
        if hi <= lo:
            continue
        for a, b in pairs:
            ca, cb = run.column.get(a), run.column.get(b)
            if ca is None or cb is None:
                continue
            d = np.hypot(run.X[lo:hi, ca] - run.X[lo:hi, cb], run.Y[lo:hi, ca] - run.Y[lo:hi, cb])
            close = d < TOGETHER_DISTANCE_M  # NaN (an inactive agent) compares false
            if close.any():
                m = masks.setdefault((a, b), np.zeros(n, dtype=bool))
                m[lo:hi] |= close
    return masks


def components(pairs):
    """Connected groups (sorted id lists) of the agents linked by `pairs`."""
    parent = {}

    def root(x):
        while parent.setdefault(x, x) != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for a, b in pairs:
        parent[root(a)] = root(b)
    groups = {}
    for x in list(parent):
        groups.setdefault(root(x), []).append(x)
    return sorted((sorted(g) for g in groups.values()), key=lambda g: (-len(g), g))


def sample_seconds(run):
    """Simulated seconds one trajectory sample stands for (1/fps, or more with --every N)."""
    if len(run.frames) < 2:
        return 1.0 / run.fps
    return float(run.frames[1] - run.frames[0]) / run.fps


def groups_by_frame(run, masks, np):
    """For each sampled frame, the groups walking together then (sorted id lists)."""
    if not masks:
        return [[] for _ in run.frames]
    pairs = list(masks)
    together = np.stack([masks[p] for p in pairs], axis=1)  # [frame, pair]
    return [components([pairs[j] for j in np.flatnonzero(row)]) for row in together]


def walking_groups(run, frame_groups, np):
    """The groups that walked together for a while, longest first: [(members, bool array over
    the sampled frames when exactly these walked together, seconds)], and the threshold [s].
    A group is its set of members: a pair joined by a third for a while is another group
    then, so each colour in the figure is one company, not a chain of everyone who ever
    walked beside someone who walked beside them."""
    dt = sample_seconds(run)
    duration = run.seconds(float(run.frames[-1])) if len(run.frames) else 0.0
    threshold = min(TOGETHER_MIN_SECONDS, 0.25 * duration)
    when = {}
    for i, groups in enumerate(frame_groups):
        for g in groups:
            when.setdefault(tuple(g), []).append(i)
    out = []
    for members, frames in when.items():
        if len(frames) * dt >= threshold:
            mask = np.zeros(len(run.frames), dtype=bool)
            mask[frames] = True
            out.append((list(members), mask, len(frames) * dt))
    out.sort(key=lambda g: (-g[2], g[0]))
    return out, threshold


def per_tick(run, frame_groups, np):
    """Per decision interval: (tick start frame, walking groups, agents walking together,
    dialogs that talked, silent dialogs, agents in dialogs)."""
    last = int(run.frames[-1]) if len(run.frames) else 0
    # Ticks that began before the last frame: no step follows the last frame, so a tick
    # starting there never ran.
    ticks = list(range(0, max(1, last), max(1, run.decision_interval)))
    dialogs = {}
    for e in run.events:
        if e.get("type") == "dialog":
            t = int(e["frame"]) // max(1, run.decision_interval)
            d = dialogs.setdefault(t, [0, 0, 0])
            d[0 if e.get("talk") else 1] += 1
            d[2] += len(e.get("agents", []))
    rows = []
    for k, start in enumerate(ticks):
        # Walking groups at the end of the tick (its last sampled frame).
        end = ticks[k + 1] if k + 1 < len(ticks) else last + 1
        i = int(np.searchsorted(run.frames, end, side="left")) - 1
        groups = frame_groups[i] if i >= 0 else []
        talk, silent, people = dialogs.get(k, [0, 0, 0])
        rows.append((start, len(groups), sum(len(g) for g in groups), talk, silent, people))
    return rows


def provenance_tree(run, fact):
    """(nodes, edges, retellings) of one fact's provenance: nodes {agent: frame learned
    (0 for those who knew at the start)}, parent edges [(from, to, frame)] in order, and how
    many tellings went to someone who knew already."""
    p = run.summary.get("fact_provenance", {}).get(fact, {})
    learned = {int(a): 0 for a in p.get("known_at_start", [])}
    edges, retold = [], 0
    for t in p.get("told", []):
        src, dst, frame = int(t["from"]), int(t["to"]), int(t["frame"])
        if src not in learned:
            # A teller with no recorded source (it learned some other way): its own root.
            learned[src] = frame
        if dst in learned:
            retold += 1
            continue
        learned[dst] = frame
        edges.append((src, dst, frame))
    return learned, edges, retold


# ---------------------------------------------------------------------------------------
# Figures


def fig_to_img(fig, alt):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI, bbox_inches="tight")
    import matplotlib.pyplot as plt
    plt.close(fig)
    data = base64.b64encode(buf.getvalue()).decode("ascii")
    return f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{data}">'


def draw_floor(ax, run, labels=True):
    """The hall: bounds, walls, obstacles and locations, for orientation under a plot."""
    import matplotlib.patches as patches
    import matplotlib.transforms as transforms
    (x0, y0), (x1, y1) = run.bounds["min"], run.bounds["max"]
    ax.add_patch(patches.Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ec="#444", lw=1))
    for w in run.walls:
        pts = w.get("points", [])
        if len(pts) >= 2:
            ax.plot([p[0] for p in pts], [p[1] for p in pts], color="#333", lw=2.5, solid_capstyle="butt", zorder=3)
    for o in run.obstacles:
        (cx, cy), (sx, sy) = o["center"], o["size"]
        r = patches.Rectangle((cx - sx / 2, cy - sy / 2), sx, sy, fc="#bbb", ec="#777", lw=0.6, zorder=2)
        r.set_transform(transforms.Affine2D().rotate_deg_around(cx, cy, o.get("rotation", 0)) + ax.transData)
        ax.add_patch(r)
    for l in run.locations:
        (lx, ly), rad = l["position"], l.get("radius", 1.0)
        ax.add_patch(patches.Circle((lx, ly), rad, fill=False, ec="#3a6ea5", lw=0.8, ls="--", zorder=4))
        if labels:
            ax.text(lx, ly + rad + 0.2, l["name"], ha="center", va="bottom", fontsize=7, color="#234", zorder=5)
    ax.set_xlim(x0 - 0.5, x1 + 0.5)
    ax.set_ylim(y0 - 0.5, y1 + 0.5)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def floor_figsize(run, width=FIG_WIDTH_IN):
    (x0, y0), (x1, y1) = run.bounds["min"], run.bounds["max"]
    return (width, max(3.0, width * (y1 - y0) / max(1e-6, x1 - x0) * 0.9))


def time_series_figure(plt, run, series, title, ylabel):
    """Lines of per-frame counts over simulated time, one per (label, values)."""
    fig, ax = plt.subplots(figsize=(FIG_WIDTH_IN, 4.2))
    t = run.metrics["time"]
    cmap = plt.get_cmap("tab20" if len(series) > 10 else "tab10")
    for k, (label, values) in enumerate(series):
        ax.plot(t, values, lw=1.6, color=cmap(k % cmap.N), label=label)
    ax.set_xlabel("simulated time [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.set_xlim(t[0] if len(t) else 0, t[-1] if len(t) else 1)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    return fig


def knowledge_section(plt, run):
    if not run.facts:
        return "<p>This scenario has no facts.</p>"
    agents = len(run.agents)
    series = [(f, run.metrics[c]) for f, c in run.knows_cols.items()]
    fig = time_series_figure(plt, run, series, f"agents who know each fact (of {agents})", "agents")
    fig.axes[0].set_ylim(0, agents * 1.03)  # the whole crowd: how far each fact got, at a glance
    return fig_to_img(fig, "knowledge of each fact over time")


def occupancy_section(plt, run):
    if not run.locations:
        return "<p>This scenario has no locations.</p>"
    series = [(n, run.metrics[c]) for n, c in run.at_cols.items()]
    fig = time_series_figure(plt, run, series, "mobile agents inside each location's radius", "agents")
    return fig_to_img(fig, "occupancy of each location over time")


def groups_section(plt, run, frame_groups, np):
    rows = per_tick(run, frame_groups, np)
    t = np.array([run.seconds(r[0]) for r in rows])
    width = run.decision_interval / run.fps
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(FIG_WIDTH_IN, 6.5), sharex=True)
    a1.step(t, [r[1] for r in rows], where="post", lw=1.8, color="#1f77b4", label="walking groups (end of tick)")
    a1.step(t, [r[2] for r in rows], where="post", lw=1.2, color="#ff7f0e", label="agents walking together")
    a1.plot(run.metrics["time"], run.metrics["walking_groups"], lw=0.8, ls="--", color="#222",
            label="walking groups, every frame (metrics.csv)")
    a1.set_ylabel("groups / agents")
    a1.set_title("walking together: mutual cohesion neighbours within 3 m")
    a1.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    a1.grid(alpha=0.3)
    talk = np.array([r[3] for r in rows])
    silent = np.array([r[4] for r in rows])
    a2.bar(t, talk, width=width * 0.9, align="edge", color="#2ca02c", label="dialogs that talked")
    a2.bar(t, silent, width=width * 0.9, align="edge", bottom=talk, color="#c7e9c0", label="silent groups")
    a2.plot(t + width / 2, [r[5] for r in rows], "o-", ms=3, lw=1, color="#d62728", label="agents in dialogs")
    a2.set_ylabel("dialogs / agents")
    a2.set_xlabel("simulated time [s] (one bar per decision tick of %g s)" % width)
    a2.set_title("dialogs per decision tick (events.jsonl)")
    a2.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    a2.grid(alpha=0.3)
    a2.set_xlim(0, t[-1] + width if len(t) else 1)
    # The same groups, frame by frame, against the simulator's own count: a check that the
    # report reads cohesion and positions as the simulation meant them.
    row = {int(f): k for k, f in enumerate(run.metrics["frame"])}
    compared = agree = 0
    for i, f in enumerate(run.frames):
        k = row.get(int(f))
        if k is None:
            continue
        groups = frame_groups[i]
        compared += 1
        agree += len(groups) == run.metrics["walking_groups"][k] and \
            max([len(g) for g in groups] + [0]) == run.metrics["largest_walking_group"][k]
    dialog_events = [e for e in run.events if e.get("type") == "dialog"]
    talked = sum(1 for e in dialog_events if e.get("talk"))
    told = sum(len(e.get("facts_told", [])) for e in dialog_events)
    lead = (f"<p>{len(dialog_events)} dialog groups in events.jsonl ({talked} talked), {told} facts told; "
            f"decision ticks every {run.decision_interval} frames. Walking groups from the decisions' cohesion "
            f"lists and trajectories.csv match metrics.csv's count and largest group in {agree} of "
            f"{compared} sampled frames"
            + ("" if agree == compared else " (trajectories.csv rounds positions to 0.1 mm, so a pair within a "
               "hair of 3 m apart can count on the other side of it)") + ".</p>")
    return lead + fig_to_img(fig, "walking groups and dialogs per decision tick")


def trajectory_section(plt, run, frame_groups, np):
    groups, threshold = walking_groups(run, frame_groups, np)
    fig, ax = plt.subplots(figsize=floor_figsize(run))
    draw_floor(ax, run)
    for c in range(len(run.agent_ids)):
        if run.mobile[c]:
            ax.plot(run.X[:, c], run.Y[:, c], color="#9a9a9a", lw=0.5, alpha=0.7, zorder=6)
        else:  # a static agent stays where it stands: one mark
            at = np.flatnonzero(~np.isnan(run.X[:, c]))
            if len(at):
                ax.plot(run.X[at[0], c], run.Y[at[0], c], "s", color="#9a9a9a", ms=3, zorder=6)
    cmap = plt.get_cmap("tab10" if len(groups) <= 10 else "tab20")
    rows = []
    for k, (members, mask, seconds) in enumerate(groups):
        colour = cmap(k % cmap.N)
        first = int(np.flatnonzero(mask)[0])
        for a in members:
            c = run.column[a]
            ax.plot(np.where(mask, run.X[:, c], np.nan), np.where(mask, run.Y[:, c], np.nan), color=colour,
                    lw=2.2, alpha=0.9, zorder=8, solid_capstyle="round")
            ax.plot(run.X[first, c], run.Y[first, c], "o", color=colour, ms=4.5, zorder=9)
        ax.plot([], [], color=colour, lw=2.2, label=f"group {k + 1}")
        spans = np.flatnonzero(mask)
        label = ", ".join(f"#{a} {run.name(a)}" for a in members)
        rgb = "#%02x%02x%02x" % tuple(int(255 * v) for v in colour[:3])
        rows.append(f'<tr><td><span class="swatch" style="background:{rgb}"></span>group {k + 1}</td>'
                    f"<td>{len(members)}</td><td>{seconds:.1f}</td>"
                    f"<td>{run.seconds(float(run.frames[spans[0]])):.1f}–{run.seconds(float(run.frames[spans[-1]])):.1f}</td>"
                    f"<td>{html.escape(label)}</td></tr>")
    ax.set_title("trajectories: every path thin grey (squares: static agents); "
                 "in colour where a group walked together")
    if groups:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False, ncol=1 + len(groups) // 25)
    img = fig_to_img(fig, "trajectories with the groups that walked together highlighted")
    rule = (f"<p>A walking group: agents that named each other as cohesion neighbours and walked within "
            f"{TOGETHER_DISTANCE_M:g} m (linked pair by pair), drawn when the same members walked together for at "
            f"least {threshold:.1f} s in total; dots mark where they first walked together.</p>")
    if groups:
        table = ("<table><tr><th>group</th><th>agents</th><th>seconds together</th><th>from–to [s]</th>"
                 "<th>members</th></tr>" + "".join(rows) + "</table>")
    else:
        table = "<p>No group walked together that long in this run.</p>"
    return rule + img + table


def maps_section(plt, run, np):
    (x0, y0), (x1, y1) = run.bounds["min"], run.bounds["max"]
    # Cells of 1 m (coarser on floors longer than 80 m, in 0.5 m steps): a person standing
    # still in one then counts as 1 person/m², not as the 4/m² a 0.5 m cell would make of a
    # single body; still fine enough to show the lanes between stands.
    cell = max(1.0, math.ceil(max(x1 - x0, y1 - y0) / 80 / 0.5) * 0.5)
    xe = np.arange(x0, x1 + cell * 0.999, cell)
    ye = np.arange(y0, y1 + cell * 0.999, cell)
    ok = ~np.isnan(run.X)
    xs, ys = run.X[ok], run.Y[ok]
    count, _, _ = np.histogram2d(xs, ys, bins=[xe, ye])
    density = count / max(1, len(run.frames)) / (cell * cell)
    mob = ok & run.mobile[np.newaxis, :]
    mcount, _, _ = np.histogram2d(run.X[mob], run.Y[mob], bins=[xe, ye])
    msum, _, _ = np.histogram2d(run.X[mob], run.Y[mob], bins=[xe, ye], weights=run.S[mob])
    speed = np.ma.masked_where(mcount < SPEED_MIN_SAMPLES, msum / np.maximum(mcount, 1))
    dens = np.ma.masked_where(count == 0, density)
    out = []
    from matplotlib.colors import Normalize, PowerNorm
    # Density on a square-root scale: staff standing at their posts fill their cells all
    # the time, and on a linear scale the walking crowd would be one pale shade beside them.
    for values, title, unit, cmap, norm in (
            (speed, "mean speed of mobile agents per cell", "m/s", "viridis", Normalize()),
            (dens, "time-averaged density (all agents, square-root colour scale)", "persons/m²", "magma_r",
             PowerNorm(0.5, vmin=0))):
        fig, ax = plt.subplots(figsize=floor_figsize(run))
        cm = plt.get_cmap(cmap).copy()
        cm.set_bad("#f2f2f2")
        mesh = ax.pcolormesh(xe, ye, values.T, cmap=cm, norm=norm, shading="flat", zorder=1)
        draw_floor(ax, run, labels=False)
        bar = fig.colorbar(mesh, ax=ax, fraction=0.03, pad=0.02)
        bar.set_label(unit)
        ax.set_title(f"{title}, {cell:g} m cells")
        out.append(fig_to_img(fig, title))
    peak = float(density.max()) if density.size else 0.0
    lead = (f"<p>From trajectories.csv ({len(run.frames)} sampled frames). Speed: cells with fewer than "
            f"{SPEED_MIN_SAMPLES} samples are blank. Peak time-averaged density {peak:.2f} persons/m².</p>")
    return lead + "".join(out)


def provenance_section(plt, run):
    if not run.facts:
        return "<p>This scenario has no facts.</p>"
    parts = []
    for fact in run.facts:
        learned, edges, retold = provenance_tree(run, fact)
        children = {}
        for src, dst, frame in edges:
            children.setdefault(src, []).append((frame, dst))
        has_parent = {dst for _, dst, _ in edges}
        roots = sorted((f, a) for a, f in learned.items() if a not in has_parent)
        # Rows in depth-first order, children by the time they learned it: each subtree
        # stands together, the first told at the top.
        order = []
        stack = [a for _, a in reversed(roots)]
        while stack:
            a = stack.pop()
            order.append(a)
            stack.extend(d for _, d in sorted(children.get(a, []), reverse=True))
        row = {a: i for i, a in enumerate(order)}
        n = len(order)
        fig, ax = plt.subplots(figsize=(FIG_WIDTH_IN, min(30.0, max(2.5, 0.22 * n + 1.2))))
        last = run.seconds(max([0] + [f for f in learned.values()]))
        end = max(last, run.seconds(float(run.frames[-1])) if len(run.frames) else 1.0)
        depth = {}
        for a in order:
            depth[a] = 0
        for src, dst, _ in edges:
            depth[dst] = depth.get(src, 0) + 1
        cmap = plt.get_cmap("viridis")
        maxd = max(depth.values()) if depth else 0
        for a in order:
            t0 = run.seconds(learned[a])
            kids = children.get(a, [])
            if kids:  # its line: from learning it to the last time it told someone
                ax.plot([t0, run.seconds(max(f for f, _ in kids))], [row[a], row[a]], color="#999", lw=1, zorder=1)
        for src, dst, frame in edges:
            t = run.seconds(frame)
            ax.plot([t, t], [row[src], row[dst]], color="#999", lw=1, zorder=1)
        for a in order:
            colour = cmap(depth[a] / max(1, maxd) * 0.85)
            ax.plot(run.seconds(learned[a]), row[a], "o", ms=6, color=colour, zorder=3)
            if n <= 150:
                ax.text(run.seconds(learned[a]) + end * 0.006, row[a], f"#{a} {run.name(a)}", va="center",
                        fontsize=7 if n > 40 else 8, zorder=4)
        ax.set_ylim(n - 0.5 + 0.3, -0.8)
        ax.set_xlim(-end * 0.02, end * 1.1)
        ax.set_yticks([])
        ax.set_xlabel("simulated time the agent learned it [s]")
        ax.set_title(f"fact '{fact}': who told whom (colour: depth from those who knew it at the start)")
        ax.grid(axis="x", alpha=0.3)
        starters = [a for a, f in learned.items() if a not in has_parent]
        knowers = run.summary.get("fact_knowers", {}).get(fact, len(learned))
        parts.append(f"<h3>{html.escape(fact)}</h3><p>{len(starters)} knew it at the start, {len(edges)} were told "
                     f"(depth up to {maxd}), {retold} tellings to someone who knew already; "
                     f"{knowers} knew it at the end.</p>" + fig_to_img(fig, f"provenance tree of {fact}"))
    return "".join(parts)


def llm_section(plt, run, np):
    if run.llm is None:
        return "<p>No language model in this run (no llm.jsonl: the run's brain was " \
               f"<code>{html.escape(str(run.summary.get('brain', '?')))}</code>).</p>"
    header = run.llm[0] if run.llm and "format" in run.llm[0] else {}
    records = [r for r in run.llm if "request" in r]
    cfg = header.get("config", {})
    by_status, by_kind, failures = {}, {}, {}
    latencies, prompt_tok, completion_tok = [], [], []
    for r in records:
        by_status[r.get("status", "?")] = by_status.get(r.get("status", "?"), 0) + 1
        by_kind[r.get("kind", "?")] = by_kind.get(r.get("kind", "?"), 0) + 1
        if r.get("error_kind"):
            failures[r["error_kind"]] = failures.get(r["error_kind"], 0) + 1
        for x in r.get("exchanges", []):
            if "seconds" in x:
                latencies.append(float(x["seconds"]))
        u = r.get("usage", {})
        prompt_tok.append(int(u.get("prompt_tokens", 0)))
        completion_tok.append(int(u.get("completion_tokens", 0)))
    s = run.summary.get("llm", {})
    lat = np.array(latencies)

    def pct(q):
        return f"{np.percentile(lat, q) * 1000:.0f} ms" if len(lat) else "–"

    endpoints = ", ".join(e.get("base_url", "?") for e in cfg.get("endpoints", []))
    rows = [("models (dialog / movement)", f"{cfg.get('dialog_model', '?')} / {cfg.get('movement_model', '?')}"),
            ("endpoints", endpoints or "–"),
            ("requests", f"{len(records)} (" + ", ".join(f"{k} {v}" for k, v in sorted(by_kind.items())) + ")"),
            ("by status", ", ".join(f"{k} {v}" for k, v in sorted(by_status.items())) or "–"),
            ("HTTP exchanges", f"{len(lat)}; latency p50 {pct(50)}, p95 {pct(95)}, max {pct(100)}"),
            ("prompt tokens", f"{sum(prompt_tok)} (largest request {max(prompt_tok, default=0)})"),
            ("completion tokens", f"{sum(completion_tok)}"),
            ("estimated cost", f"${float(s.get('cost_usd', 0.0)):.4f} (from the --prices table; a model without "
                               "a price costs nothing)" + ("; the budget stopped new requests"
                                                            if s.get("budget_stopped") else "")),
            ("cache hits, retries, repairs", f"{s.get('cache_hits', 0)}, {s.get('retries', 0)}, {s.get('repairs', 0)}")]
    table = "<table>" + "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(str(v))}</td></tr>"
                                for k, v in rows) + "</table>"
    if failures:
        table += ("<h3>Failures by kind</h3><table><tr><th>kind</th><th>requests</th></tr>"
                  + "".join(f"<tr><td>{html.escape(k)}</td><td>{v}</td></tr>" for k, v in sorted(failures.items()))
                  + "</table>")
    else:
        table += "<p>No failed request.</p>"
    if not records:
        return table + "<p>The record holds no request.</p>"
    fig, (a1, a2, a3) = plt.subplots(1, 3, figsize=(FIG_WIDTH_IN, 3.6))
    if len(lat):
        a1.hist(lat * 1000, bins=min(40, max(5, len(lat) // 4)), color="#1f77b4")
    a1.set_xlabel("latency of one HTTP exchange [ms]")
    a1.set_ylabel("exchanges")
    a1.set_title("latency")
    # Tokens of the requests a reply reported usage for (a failed exchange has none); prompt
    # and completion apart, as they differ by an order of magnitude.
    used = [(p, c) for p, c in zip(prompt_tok, completion_tok) if p or c]
    for ax, k, colour, what in ((a2, 0, "#9467bd", "prompt"), (a3, 1, "#ff7f0e", "completion")):
        values = [u[k] for u in used]
        if values:
            ax.hist(values, bins=min(40, max(5, len(values) // 4)), color=colour)
        ax.set_xlabel(f"{what} tokens per request")
        ax.set_ylabel("requests")
        ax.set_title(f"{what} tokens ({len(values)} requests with usage)")
    fig.tight_layout()
    return table + fig_to_img(fig, "LLM latency and tokens")


def summary_section(run):
    """summary.json as a table: scalars as they are, one level of objects flattened
    ('frame_ms.p50'); the provenance (drawn below) and per-agent token counts left out."""
    skip = {"fact_provenance"}
    rows = []

    def fmt(v):
        if isinstance(v, float):
            return f"{v:.6g}"
        if isinstance(v, (dict, list, bool)) or v is None:  # as summary.json spells them
            return json.dumps(v, ensure_ascii=False)
        return str(v)

    for k, v in run.summary.items():
        if k in skip:
            continue
        if isinstance(v, dict):
            for k2, v2 in v.items():
                if k2 == "tokens_by_agent":
                    continue
                rows.append((f"{k}.{k2}", fmt(v2)))
        else:
            rows.append((k, fmt(v)))
    return ("<table class=\"summary\">" + "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>"
                                                  for k, v in rows) + "</table>")


CSS = """
body { font-family: DejaVu Sans, Helvetica, Arial, sans-serif; margin: 24px auto; max-width: 1240px;
       color: #222; background: #fff; }
h1 { margin-bottom: 0.2em; }
h2 { border-bottom: 2px solid #3a6ea5; padding-bottom: 4px; margin-top: 2em; }
img { max-width: 100%; display: block; margin: 10px 0; }
table { border-collapse: collapse; margin: 8px 0; font-size: 14px; }
th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: left; vertical-align: top; }
th { background: #eef3f8; }
table.summary { columns: 2; }
.swatch { display: inline-block; width: 12px; height: 12px; margin-right: 6px; vertical-align: middle; }
nav a { margin-right: 14px; }
.muted { color: #666; font-size: 13px; }
"""

SECTIONS = [("summary", "Summary"), ("knowledge", "Knowledge of each fact"), ("occupancy", "Occupancy of each location"),
            ("groups", "Walking groups and dialogs"), ("trajectories", "Trajectories and walking groups"),
            ("maps", "Speed and density"), ("provenance", "Fact provenance"), ("llm", "Language model")]


def build_page(run, np, plt):
    frame_groups = groups_by_frame(run, together_masks(run, np), np)
    body = {
        "summary": summary_section(run),
        "knowledge": knowledge_section(plt, run),
        "occupancy": occupancy_section(plt, run),
        "groups": groups_section(plt, run, frame_groups, np),
        "trajectories": trajectory_section(plt, run, frame_groups, np),
        "maps": maps_section(plt, run, np),
        "provenance": provenance_section(plt, run),
        "llm": llm_section(plt, run, np),
    }
    name = html.escape(str(run.summary.get("scenario", "run")))
    nav = "".join(f'<a href="#{k}">{html.escape(t)}</a>' for k, t in SECTIONS)
    sections = "".join(f'<section id="{k}"><h2>{html.escape(t)}</h2>{body[k]}</section>' for k, t in SECTIONS)
    sim = run.summary.get("simulated_seconds", 0)
    return (f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>crowdsim report: {name}</title>"
            f"<style>{CSS}</style></head><body><h1>crowdsim report: {name}</h1>"
            f"<p class=\"muted\">{html.escape(os.path.abspath(run.dir))} · {run.summary.get('agents', '?')} agents · "
            f"{run.summary.get('frames', '?')} frames ({float(sim):.1f} s simulated) · brain "
            f"{html.escape(str(run.summary.get('brain', '?')))}</p><nav>{nav}</nav>{sections}</body></html>\n")


def main(argv):
    parser = argparse.ArgumentParser(prog=PROG, description="Write one self-contained HTML report of a crowdsim run "
                                     "folder or sweep folder.")
    parser.add_argument("run_dir", metavar="RUN_DIR|SWEEP_DIR",
                        help="the folder crowdsim run wrote, or one crowdsim sweep wrote (it holds sweep.json)")
    parser.add_argument("--out", metavar="FILE.html",
                        help="where to write the page (default RUN_DIR/report.html, SWEEP_DIR/sweep_report.html)")
    args = parser.parse_args(argv)  # a usage error exits 2
    start = time.monotonic()  # the time printed at the end includes loading matplotlib
    try:
        import numpy as np
        import matplotlib
        matplotlib.use("Agg")  # no display: figures are drawn into memory only
        import matplotlib.pyplot as plt
    except ImportError as e:
        other = os.path.realpath(sys.executable) != os.path.realpath("/usr/bin/python3")
        fail(f"needs matplotlib (and numpy) for {sys.executable}: {e}. On Debian install the package "
             "python3-matplotlib (apt-get install python3-matplotlib; tools/setup.sh does)"
             + ("; it serves Debian's /usr/bin/python3, which crowdsim report runs: run this script with that"
                if other else ""))
    sweep = os.path.isfile(os.path.join(args.run_dir, "sweep.json"))
    out = args.out or os.path.join(args.run_dir, "sweep_report.html" if sweep else "report.html")
    try:
        if sweep:
            import sweep_report  # beside this file (a script's folder is first on sys.path)
            page = sweep_report.build_page(args.run_dir, plt)
        else:
            page = build_page(Run(args.run_dir, np), np, plt)
    except ReportError as e:
        fail(str(e))
    try:
        with open(out, "w", encoding="utf-8") as f:
            f.write(page)
    except OSError as e:
        fail(f"{out}: cannot write ({e.strerror})")
    print(f"report: wrote {os.path.abspath(out)} ({len(page) // 1024} KB in {time.monotonic() - start:.1f} s)")
    return 0


if __name__ == "__main__":
    # sweep_report imports this file as crowd_report: let that be this very module, not a
    # second copy, so the ReportError it raises is the one main() catches.
    sys.modules.setdefault("crowd_report", sys.modules[__name__])
    # No __pycache__ folder beside the script, in the source tree or an installed share/.
    sys.dont_write_bytecode = True
    sys.exit(main(sys.argv[1:]))
