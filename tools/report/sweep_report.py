"""sweep_report: the page of a `crowdsim sweep` folder, made by crowd_report.py for a folder
that holds sweep.json (`crowdsim report SWEEP_DIR`; `crowdsim sweep` and `crowdsim sweep
--aggregate` write it at their end as SWEEP_DIR/sweep_report.html).

Reads sweep.json (the runs as they were asked for), sweep.csv (a row per run: seed, settings,
status, the figures of its summary.json) and sweep_summary.csv (per setting, each figure's
mean and 95% Student-t interval across seeds), all three as `crowdsim sweep` wrote them, and
returns one HTML page: the sweep's settings; the runs that are missing or were interrupted,
with why; and for each figure a plot of every seed's value beside each setting's mean with
its interval, and a table of the means. The numbers in the tables are sweep_summary.csv's
own text: the page computes no statistic of its own that could disagree with it.
"""

import html
import math
import os

import crowd_report as common

# Figures in this order on the page (a name ending in "." is a prefix: every fact's
# knowers), the rest after them as sweep.csv has them: the outcomes first, the run's own
# bookkeeping and wall time last.
FIGURE_ORDER = ["fact_knowers.", "arrived_agents", "mean_speed_mps", "dialogs", "decisions",
                "overlaps_deeper_than_5cm", "max_overlap_m", "stuck_agents", "stuck_episodes", "exited_agents",
                "active_agents", "replans", "mind_failures"]
LAST_FIGURES = ["wall_seconds", "frames"]
# What each figure of summary.json is, and its unit (app/run_summary.cpp writes them).
FIGURE_TEXT = {
    "frames": ("frames simulated", "frames"),
    "arrived_agents": ("agents at their goal at the end", "agents"),
    "exited_agents": ("agents that left through an exit", "agents"),
    "active_agents": ("agents still in the scene at the end", "agents"),
    "dialogs": ("dialogs that talked", "dialogs"),
    "decisions": ("movement decisions", "decisions"),
    "mean_speed_mps": ("mean speed over all agent-frames", "m/s"),
    "overlaps_deeper_than_5cm": ("overlaps deeper than 5 cm", "overlaps"),
    "max_overlap_m": ("deepest overlap", "m"),
    "stuck_agents": ("agents stuck at the end", "agents"),
    "stuck_episodes": ("stuck episodes", "episodes"),
    "replans": ("path replans", "replans"),
    "mind_failures": ("brain failures", "failures"),
    "wall_seconds": ("wall-clock seconds of the run (the machine's and its load's, not the scene's)", "s"),
}
# Plots are half the run report's width, so a plot and its table stand side by side.
PLOT_WIDTH_IN = 6.8
PLOT_HEIGHT_IN = 3.4

CSS = common.CSS + """
.figure { margin: 18px 0 26px; }
.figure h3 { margin-bottom: 2px; }
.side { display: flex; flex-wrap: wrap; gap: 18px; align-items: flex-start; }
.side img { margin: 0; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; }
"""


def number(text):
    """A figure of sweep.csv: empty where the run had none (a missing run)."""
    return float(text) if text else math.nan


def setting_label(ablate, values):
    """The setting a run belongs to, spelled as app/sweep.cpp spells it in sweep_summary.csv."""
    label = variant_label(ablate)
    for key, value in values:
        label += f" {key}={value}"
    return label


def seed_ranges(seeds):
    """[1, 2, 3, 7] as "1-3,7", as --seeds takes them."""
    s = sorted(set(seeds))
    parts, i = [], 0
    while i < len(s):
        j = i
        while j + 1 < len(s) and s[j + 1] == s[j] + 1:
            j += 1
        parts.append(str(s[i]) if i == j else f"{s[i]}-{s[j]}")
        i = j + 1
    return ",".join(parts)


def short_keys(keys):
    """Each --set key by its last part ("decision_interval" for parameters.decision_interval),
    short enough for a plot's axis; the whole key where two would read the same."""
    last = [k.replace("/", ".").rstrip(".").rsplit(".", 1)[-1] or k for k in keys]
    return [s if last.count(s) == 1 else k for s, k in zip(last, keys)]


def variant_label(ablate):
    return "no " + ablate if ablate else "baseline"


def plural(n, word):
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def option(command, flag):
    """The value after `flag` in a run's command line, or None."""
    for k in range(len(command) - 1):
        if command[k] == flag:
            return command[k + 1]
    return None


def figure_text(name):
    if name.startswith("fact_knowers."):
        return f"agents who know the fact '{name[len('fact_knowers.'):]}' at the end", "agents"
    return FIGURE_TEXT.get(name, (name, ""))


def figure_rank(name):
    for k, f in enumerate(FIGURE_ORDER):
        if name == f or (f.endswith(".") and name.startswith(f)):
            return k
    return len(FIGURE_ORDER) + 1 + LAST_FIGURES.index(name) if name in LAST_FIGURES else len(FIGURE_ORDER)


def last_line(path, limit=300):
    """The last line of a file that holds something, cut to `limit` characters, or None."""
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            lines = [line.strip() for line in f if line.strip()]
    except OSError:
        return None
    if not lines:
        return None
    return lines[-1] if len(lines[-1]) <= limit else lines[-1][:limit] + "…"


class Sweep:
    """What a sweep folder holds: the manifest, the table of runs and the table of means."""

    def __init__(self, sweep_dir):
        self.dir = sweep_dir
        manifest_path = os.path.join(sweep_dir, "sweep.json")
        self.manifest = common.read_json(manifest_path)
        if not isinstance(self.manifest, dict) or not isinstance(self.manifest.get("runs"), list) or \
                not all(isinstance(r, dict) for r in self.manifest["runs"]):
            raise common.ReportError(f"{manifest_path}: not a sweep manifest (it has no list of runs)")
        self.set_keys = [str(k) for k in self.manifest.get("set_keys", [])]
        for name in ("sweep.csv", "sweep_summary.csv"):
            if not os.path.exists(os.path.join(sweep_dir, name)):
                raise common.ReportError(f"{os.path.join(sweep_dir, name)}: not found (crowdsim sweep --aggregate "
                                         f"{sweep_dir} builds it from the finished run folders)")
        base = {"run": str, "seed": int, "ablate": str}
        base.update({k: str for k in self.set_keys})
        base["status"] = str
        runs_path = os.path.join(sweep_dir, "sweep.csv")
        self.table = common.read_csv_columns(runs_path, base, others=number)
        self.figures = sorted((c for c in self.table if c not in base), key=figure_rank)
        self.rows = []  # (run, seed, ablate, setting, status), in the manifest's order
        self.values_of = {}  # setting: its --set values, in set_keys' order
        for i, run in enumerate(self.table["run"]):
            values = [self.table[k][i] for k in self.set_keys]
            ablate = self.table["ablate"][i]
            setting = setting_label(ablate, zip(self.set_keys, values))
            self.rows.append((run, self.table["seed"][i], ablate, setting, self.table["status"][i]))
            self.values_of[setting] = values
        # Settings in the order of their first run: ablations outermost, then the --set values.
        self.settings = list(dict.fromkeys(r[3] for r in self.rows))
        self.variant = {r[3]: r[2] for r in self.rows}
        self.short_keys = short_keys(self.set_keys)
        summary = common.read_csv_columns(os.path.join(sweep_dir, "sweep_summary.csv"),
                                          {"setting": str, "figure": str, "runs": int, "mean": str,
                                           "ci95_low": str, "ci95_high": str, "min": str, "max": str})
        self.stats = {}
        for i in range(len(summary["setting"])):
            self.stats[(summary["setting"][i], summary["figure"][i])] = {k: summary[k][i] for k in summary}

    def values(self, figure):
        """{setting: [(seed, value)]} of the finished runs (those the means are of)."""
        out = {}
        for i, (_, seed, _, setting, status) in enumerate(self.rows):
            v = self.table[figure][i]
            if status == "ok" and not math.isnan(v):
                out.setdefault(setting, []).append((seed, v))
        return out


# ---------------------------------------------------------------------------------------
# Sections


def settings_section(sweep):
    runs = sweep.manifest["runs"]
    first = runs[0].get("command", []) if runs else []
    seeds = [int(r["seed"]) for r in runs if "seed" in r]
    n_seeds = len(set(seeds))
    rows = [("scenario", sweep.manifest.get("scenario", "?")),
            ("seeds", f"{seed_ranges(seeds)} ({plural(n_seeds, 'seed')})" if seeds else "–")]
    for k, key in enumerate(sweep.set_keys):
        values = list(dict.fromkeys(str(r["values"][k]) for r in runs if len(r.get("values", [])) > k))
        rows.append((f"--set {key}", ", ".join(values)))
    ablations = list(dict.fromkeys(r.get("ablate", "") for r in runs if r.get("ablate")))
    rows.append(("ablations", ", ".join(f"no {a}" for a in ablations) + " (beside the baseline)" if ablations
                 else "none (the baseline only)"))
    # Older manifests have no frames or brain of their own: the runs' commands do.
    rows.append(("frames", str(sweep.manifest.get("frames", option(first, "--frames") or "?"))))
    rows.append(("brain", str(sweep.manifest.get("brain", option(first, "--brain") or "?"))))
    rows.append(("runs", f"{len(runs)}: {plural(len(sweep.settings), 'setting')} × {plural(n_seeds, 'seed')}"))
    rows.append(("folder", os.path.abspath(sweep.dir)))
    return "<table>" + "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>" for k, v in rows) + \
        "</table>"


def runs_section(sweep):
    counts = {}
    for r in sweep.rows:
        counts[r[4]] = counts.get(r[4], 0) + 1
    ok = counts.get("ok", 0)
    lead = (f"<p>{plural(len(sweep.rows), 'run')}: {ok} finished"
            + "".join(f", {n} {html.escape(s)}" for s, n in sorted(counts.items()) if s != "ok")
            + ". The means and intervals are of the finished runs only.</p>")
    bad = [r for r in sweep.rows if r[4] != "ok"]
    if not bad:
        return lead + "<p>No run is missing or was interrupted.</p>"
    out = []
    for run, seed, _, setting, status in bad:
        folder = os.path.join(sweep.dir, run)
        if status == "interrupted":
            why = "stopped before its last frame (summary.json says interrupted)"
        elif not os.path.isdir(folder):
            why = "no run folder: never run here (run the job list, then crowdsim sweep --aggregate)"
        else:
            log = last_line(os.path.join(folder, "run.log"))
            why = f"no summary.json; run.log ends: {log}" if log else "no summary.json (and no run.log to say why)"
        out.append(f"<tr><td>{html.escape(run)}</td><td class=\"num\">{seed}</td><td>{html.escape(setting)}</td>"
                   f"<td>{html.escape(status)}</td><td>{html.escape(why)}</td></tr>")
    return (lead + "<table class=\"failed\"><tr><th>run</th><th>seed</th><th>setting</th><th>status</th><th>why</th></tr>"
            + "".join(out) + "</table>")


def figure_plot(plt, sweep, name, values):
    """Every finished run's value as a dot (a setting's seeds side by side, in seed order) and
    each setting's mean with its 95% interval as a diamond with bars, coloured by ablation."""
    n = len(sweep.settings)
    fig, ax = plt.subplots(figsize=(max(PLOT_WIDTH_IN, min(common.FIG_WIDTH_IN, 1.2 + 0.8 * n)), PLOT_HEIGHT_IN))
    cmap = plt.get_cmap("tab10")
    variants = list(dict.fromkeys(sweep.variant[s] for s in sweep.settings))
    for i, setting in enumerate(sweep.settings):
        colour = cmap(variants.index(sweep.variant[setting]) % cmap.N)
        points = sorted(values.get(setting, []))
        k = len(points)
        xs = [i - 0.32 + (0.3 * j / (k - 1) if k > 1 else 0.15) for j in range(k)]
        ax.scatter(xs, [v for _, v in points], s=16, color=colour, alpha=0.55, lw=0, zorder=2)
        st = sweep.stats.get((setting, name))
        if st:
            mean, lo, hi = float(st["mean"]), float(st["ci95_low"]), float(st["ci95_high"])
            ax.errorbar([i + 0.15], [mean], yerr=[[mean - lo], [hi - mean]], fmt="D", ms=6, capsize=6, lw=1.8,
                        color=colour, mec="#222", mew=0.6, zorder=3)
    labels = ["\n".join([variant_label(sweep.variant[s])] + [f"{k}={v}" for k, v in zip(sweep.short_keys, sweep.values_of[s])])
              for s in sweep.settings]
    ax.set_xticks(range(n))
    ax.set_xticklabels(labels, fontsize=8, rotation=30 if n > 6 else 0, ha="right" if n > 6 else "center")
    ax.set_xlim(-0.6, n - 0.4)
    text, unit = figure_text(name)
    ax.set_ylabel(unit)
    ax.set_title(text, fontsize=11)
    ax.grid(axis="y", alpha=0.3)
    return common.fig_to_img(fig, f"{name}: each seed and the mean with its 95% interval per setting")


def figure_table(sweep, name):
    # The setting in columns, its ablation and each --set value, rather than one long label.
    head = ("<tr><th>ablation</th>" + "".join(f"<th>{html.escape(k)}</th>" for k in sweep.set_keys) +
            "<th class=\"num\">runs</th><th class=\"num\">mean</th><th>95% interval</th>"
            "<th class=\"num\">±</th><th class=\"num\">min</th><th class=\"num\">max</th></tr>")
    rows = []
    for setting in sweep.settings:
        st = sweep.stats.get((setting, name))
        cells = "".join(f"<td>{html.escape(v)}</td>" for v in [variant_label(sweep.variant[setting])] +
                        sweep.values_of[setting])
        if not st:
            rows.append(f"<tr>{cells}<td colspan=\"6\">no finished run</td></tr>")
            continue
        half = (float(st["ci95_high"]) - float(st["ci95_low"])) / 2
        rows.append(f"<tr>{cells}<td class=\"num\">{st['runs']}</td>"
                    f"<td class=\"num mean\">{html.escape(st['mean'])}</td>"
                    f"<td>[{html.escape(st['ci95_low'])}, {html.escape(st['ci95_high'])}]</td>"
                    f"<td class=\"num\">{half:.4g}</td><td class=\"num\">{html.escape(st['min'])}</td>"
                    f"<td class=\"num\">{html.escape(st['max'])}</td></tr>")
    return "<table>" + head + "".join(rows) + "</table>"


def figures_section(plt, sweep):
    parts, constant = [], []
    for name in sweep.figures:
        values = sweep.values(name)
        seen = {v for points in values.values() for _, v in points}
        if len(seen) <= 1:  # one value in every finished run: a plot would show a flat row
            if seen:
                constant.append(f"{html.escape(name)} {next(iter(seen)):g}")
            continue
        # The plot's title says what the figure is; a wide window shows its table beside it.
        parts.append(f'<div class="figure" id="figure-{html.escape(name)}"><h3>{html.escape(name)}</h3>'
                     f'<div class="side">{figure_plot(plt, sweep, name, values)}{figure_table(sweep, name)}'
                     "</div></div>")
    lead = ("<p>Per figure of the runs' summary.json: each finished run as a dot (a setting's seeds side by side), "
            "each setting's mean across seeds as a diamond with its 95% interval (Student's t), and the same "
            "numbers as sweep_summary.csv has them.</p>")
    if not parts:
        lead += "<p>No figure differs between the finished runs" + \
            (" (no run finished)." if not any(r[4] == "ok" for r in sweep.rows) else ".") + "</p>"
    if constant:
        lead += "<p>The same in every finished run, so not drawn: " + " · ".join(constant) + ".</p>"
    return lead + "".join(parts)


SECTIONS = [("settings", "Settings"), ("runs", "Runs"), ("figures", "Figures: mean and 95% interval per setting")]


def build_page(sweep_dir, plt):
    sweep = Sweep(sweep_dir)
    body = {"settings": settings_section(sweep), "runs": runs_section(sweep), "figures": figures_section(plt, sweep)}
    name = html.escape(os.path.basename(str(sweep.manifest.get("scenario", "sweep"))))
    nav = "".join(f'<a href="#{k}">{html.escape(t.split(":")[0])}</a>' for k, t in SECTIONS)
    sections = "".join(f'<section id="{k}"><h2>{html.escape(t)}</h2>{body[k]}</section>' for k, t in SECTIONS)
    return (f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>crowdsim sweep: {name}</title>"
            f"<style>{CSS}</style></head><body><h1>crowdsim sweep: {name}</h1>"
            f"<p class=\"muted\">{html.escape(os.path.abspath(sweep_dir))} · {plural(len(sweep.rows), 'run')} · "
            f"{plural(len(sweep.settings), 'setting')}</p><nav>{nav}</nav>{sections}</body></html>\n")
