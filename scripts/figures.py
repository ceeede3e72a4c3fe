#!/usr/bin/python3
"""The paper's figures from a run or a sweep directory, as PNG and SVG in DIR/figures/ (or -o):

  run directory (lnt-sim run --out DIR, one variant or all):
    stages        per-stage latency, every variant in the run side by side (mean, min-max bars;
                  log scale: the stages span five decades), the paper's Figures 24-28;
    schedule-V    each variant's schedule as a Gantt chart of its first frames (a lane per unit,
                  a bar per stage), the paper's Figure 8, in ms at the clock summary.json gives;
  sweep directory (lnt-sim sweep --out DIR), each figure the points support:
    pareto        the sweep's points on two columns of results.csv (default the ones --pareto
                  used, else frame latency and achieved fps), the non-dominated ones marked;
    depth         S2 and S5 against the histogram depth S2 reached, a line a variant (the
                  paper's Figures 24(b) and 26(a)), when the points read synthetic:SEED:depth=N
                  inputs of two depths or more (--grid input=...);
    scaling-units processing time and steady-state fps (achieved fps when a point has one
                  frame) against the processing units or modules (a swept key ending
                  ps_units or _modules), a line a variant, each point labelled with its
                  longest stage;
    scaling-clock the same against the PU clock (a swept key ending clock_mhz).
    campaign      a soft-error campaign's (sweep --campaign, DIR/campaign.csv, instead of
                  pareto): per variant and target memory the fractions of its upsets masked,
                  sdc and detected as stacked bars, the 95 % interval of the vulnerable
                  fraction (sdc + detected) at the masked bar's end, the upsets on the right.

A variant appears because the run or the sweep has it: nothing here names one.

    scripts/figures.py DIR [-o OUT] [--frames FIRST:LAST] [--x COLUMN --y COLUMN]
"""
import argparse
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STAGES = [f"S{i}" for i in range(1, 11)]
COLOURS = ["#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f",
           "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac"]


def save(fig, out, name):
    written = []
    for ext in ("png", "svg"):
        path = os.path.join(out, f"{name}.{ext}")
        fig.savefig(path, dpi=120)
        written.append(path)
    plt.close(fig)
    print("wrote " + ", ".join(written))


def stage_figure(summary, out):
    variants = summary["variants"]
    names = list(variants)
    fig, ax = plt.subplots(figsize=(11, 4.5))
    width = 0.8 / max(1, len(names))
    for k, name in enumerate(names):
        st = variants[name]["stages"]
        xs, means, lo, hi = [], [], [], []
        for i, s in enumerate(STAGES):
            if s not in st:
                continue
            m = st[s]["mean_us"]
            xs.append(i + (k - (len(names) - 1) / 2) * width)
            means.append(m)
            lo.append(m - st[s]["min_us"])
            hi.append(st[s]["max_us"] - m)
        ax.bar(xs, means, width, yerr=[lo, hi], capsize=2, label=name,
               error_kw={"elinewidth": 0.8})
    ax.set_yscale("log")
    ax.set_xticks(range(len(STAGES)), STAGES)
    ax.set_ylabel("latency (µs, log)")
    frames = max(v["frames"] for v in variants.values())
    ax.set_title(f"Per-stage latency: {summary['run'].get('input', '?')}, {frames} frames "
                 "(mean; bars: min-max)")
    ax.legend()
    ax.grid(axis="y", which="major", alpha=0.3)
    fig.tight_layout()
    save(fig, out, "stages")


def schedule_figure(run_dir, name, clock_mhz, frames, out):
    path = os.path.join(run_dir, name, "stages.csv")
    if not os.path.exists(path):
        return
    rows = [r for r in csv.DictReader(open(path))
            if r["unit"] != "all" and frames[0] <= int(r["frame"]) <= frames[1]]
    if not rows:
        return
    units = sorted({r["unit"] for r in rows}, key=lambda u: (u != "pu0", u))
    per_ms = clock_mhz * 1000.0  # cycles a millisecond
    fig, ax = plt.subplots(figsize=(12, 0.6 * len(units) + 1.6))
    for r in rows:
        y = units.index(r["unit"])
        start, end = int(r["start_cycle"]) / per_ms, int(r["end_cycle"]) / per_ms
        colour = COLOURS[STAGES.index(r["stage"])] if r["stage"] in STAGES else "grey"
        ax.barh(y, max(end - start, 1e-3), left=start, height=0.6, color=colour,
                edgecolor="white", linewidth=0.3)
    ax.set_yticks(range(len(units)), units)
    ax.invert_yaxis()
    ax.set_xlabel(f"time (ms at {clock_mhz:g} MHz)")
    ax.set_title(f"{name}: schedule of frames {frames[0]}-{frames[1]}")
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in COLOURS]
    ax.legend(handles, STAGES, ncol=10, fontsize=7, loc="upper center",
              bbox_to_anchor=(0.5, -0.25 if len(units) > 3 else -0.4), frameon=False)
    fig.tight_layout()
    save(fig, out, f"schedule-{name}")


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


def pareto_figure(sweep_dir, x_col, y_col, out):
    rows = list(csv.DictReader(open(os.path.join(sweep_dir, "results.csv"))))
    for col in (x_col, y_col):
        if rows and col not in rows[0]:
            sys.exit(f"figures: results.csv has no column '{col}'")
    pts = [(number(r[x_col]), number(r[y_col]), r.get("pareto") in ("1", "true"), r) for r in rows]
    pts = [p for p in pts if p[0] is not None and p[1] is not None]
    if not pts:
        sys.exit("figures: no finished point to plot")
    fig, ax = plt.subplots(figsize=(7, 5))
    for variant in sorted({p[3]["variant"] for p in pts}):
        mine = [p for p in pts if p[3]["variant"] == variant]
        ax.scatter([p[0] for p in mine], [p[1] for p in mine], s=14, label=variant, alpha=0.7)
    front = sorted([p for p in pts if p[2]], key=lambda p: p[0])
    if front:
        ax.plot([p[0] for p in front], [p[1] for p in front], "k-o", markersize=6,
                markerfacecolor="none", label="non-dominated")
    ax.set_xlabel(x_col)
    ax.set_ylabel(y_col)
    ax.set_title(f"Sweep: {len(pts)} points, {len(front)} non-dominated")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save(fig, out, "pareto")


# ---- sweep figures ------------------------------------------------------------------------


class Sweep:
    """A sweep directory: results.csv's rows, the swept columns, each point's summary."""

    def __init__(self, sweep_dir):
        with open(os.path.join(sweep_dir, "results.csv")) as f:
            reader = csv.DictReader(f)
            header = reader.fieldnames or []
            self.rows = list(reader)
        # The swept columns sit between `variant` and `status`.
        self.swept = header[1:header.index("status")] if "status" in header else []
        self.summaries = [None] * len(self.rows)
        jsonl = os.path.join(sweep_dir, "results.jsonl")
        if os.path.exists(jsonl):
            with open(jsonl) as f:
                for line in f:
                    j = json.loads(line)
                    if j.get("point", -1) < len(self.rows):
                        self.summaries[j["point"]] = j.get("summary")

    def ok(self):
        return [(i, r) for i, r in enumerate(self.rows) if r.get("status") == "ok"]


def requested_depth(source):
    for field in (source or "").split(":")[1:]:
        if field.startswith("depth="):
            return number(field[len("depth="):])
    return None


def achieved_depth(sweep, i, row):
    s = sweep.summaries[i]
    if s and "hist_depth" in s:
        return s["hist_depth"]["mean"]
    return requested_depth(row.get("input"))


def series_label(row, columns):
    """The variant, and the values of the swept columns the figure does not plot."""
    rest = [f"{c.split('.')[-1]}={row[c]}" for c in columns if row.get(c)]
    return " ".join([row["variant"]] + rest)


def varying(sweep, rows, exclude):
    return [c for c in sweep.swept
            if c not in exclude and len({r.get(c, "") for _, r in rows}) > 1]


def depth_points(sweep):
    return [(i, r) for i, r in sweep.ok() if requested_depth(r.get("input")) is not None]


def supports_depth(sweep):
    return len({requested_depth(r["input"]) for _, r in depth_points(sweep)}) > 1


def depth_figure(sweep, out):
    pts = depth_points(sweep)
    others = varying(sweep, pts, {"input"})
    series = {}
    for i, r in pts:
        series.setdefault(series_label(r, others), []).append((achieved_depth(sweep, i, r), r))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for ax, stage, figure in zip(axes, ("S2", "S5"), ("24(b)", "26(a)")):
        for label, line in sorted(series.items()):
            line = sorted((d, number(r.get(f"{stage}.mean_us"))) for d, r in line)
            line = [(d, t) for d, t in line if t is not None]
            ax.plot([d for d, _ in line], [t for _, t in line], "-o", markersize=4, label=label)
        ax.set_xscale("log", base=2)
        ax.set_yscale("log")
        ax.set_xlabel("histogram depth (distinct keys in the ROI, as S2 found them)")
        ax.set_ylabel(f"{stage} latency (µs, mean, log)")
        ax.set_title(f"{stage} against depth (the paper's Figure {figure})")
        ax.grid(which="major", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, out, "depth")


# A scaling figure's x axis: the swept keys it takes, by how their names end.
SCALING_AXES = {
    "units": (("ps_units", "_modules"), "processing units / modules"),
    "clock": (("clock_mhz",), "PU clock (MHz)"),
}


def scaling_columns(sweep, axis):
    ends = SCALING_AXES[axis][0]
    return [c for c in sweep.swept if c.endswith(ends)]


def scaling_points(sweep, axis):
    """(x, row) of every finished point that sets one of the axis's keys."""
    columns = scaling_columns(sweep, axis)
    pts = []
    for i, r in sweep.ok():
        values = [number(r[c]) for c in columns if r.get(c)]
        if values:
            pts.append((values[0], r))
    return pts


def supports_scaling(axis):
    def supports(sweep):
        xs = {}
        for x, r in scaling_points(sweep, axis):
            xs.setdefault(r["variant"], set()).add(x)
        return any(len(v) > 1 for v in xs.values())
    return supports


def longest_stage(row):
    means = [(number(row.get(f"{s}.mean_us")), s) for s in STAGES]
    means = [m for m in means if m[0] is not None]
    return max(means)[1] if means else "?"


def camera_line(ax, sweep):
    """The camera's frame rate, when every point's summary gives the same frame period."""
    periods = {s.get("frame_period_us") for s in sweep.summaries if s}
    if len(periods) == 1 and (period := periods.pop()):
        ax.axhline(1e6 / period, color="grey", linestyle="--", linewidth=0.8,
                   label=f"camera ({1e6 / period:g} frames/s)")


def scaling_figure(axis):
    def draw(sweep, out):
        pts = scaling_points(sweep, axis)
        columns = scaling_columns(sweep, axis)
        others = varying(sweep, [(0, r) for _, r in pts], set(columns))
        series = {}
        for x, r in pts:
            series.setdefault(series_label(r, others), []).append((x, r))
        fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
        # Steady state needs two frames' masks a point; with one, the achieved rate.
        fps = ("steady_state_fps", "steady-state frames/s (log)")
        if not all((number(r.get(fps[0])) or 0) > 0 for _, r in pts):
            fps = ("achieved_fps", "achieved frames/s (log)")
        panels = (("processing_latency.mean_us", 1e-3, "processing time (ms, mean, log)"),
                  (fps[0], 1.0, fps[1]))
        for ax, (column, scale, ylabel) in zip(axes, panels):
            for label, line in sorted(series.items()):
                line = sorted((x, number(r.get(column)), longest_stage(r)) for x, r in line)
                line = [(x, y * scale, s) for x, y, s in line if y is not None]
                (drawn,) = ax.plot([x for x, _, _ in line], [y for _, y, _ in line], "-o",
                                   markersize=4, label=label)
                for x, y, s in line:
                    ax.annotate(s, (x, y), textcoords="offset points", xytext=(0, 5),
                                ha="center", fontsize=7, color=drawn.get_color())
            if column == fps[0]:
                camera_line(ax, sweep)
            ax.set_yscale("log")
            ax.set_xlabel(SCALING_AXES[axis][1])
            ax.set_ylabel(ylabel)
            ax.grid(which="both", alpha=0.3)
            ax.legend(fontsize=8)
        keys = ", ".join(columns) if len(columns) <= 6 else \
            f"{len(columns)} tied keys ({columns[0]}, ...)"
        fig.suptitle(f"Scaling: {keys} (labels: each point's longest stage)", fontsize=9)
        fig.tight_layout()
        save(fig, out, f"scaling-{axis}")
    return draw


# The figures a sweep directory can make beyond the Pareto plot: (supported, draw).
SWEEP_FIGURES = [
    (supports_depth, depth_figure),
    (supports_scaling("units"), scaling_figure("units")),
    (supports_scaling("clock"), scaling_figure("clock")),
]


def campaign_figure(sweep_dir, out):
    rows = list(csv.DictReader(open(os.path.join(sweep_dir, "campaign.csv"))))
    variants = list(dict.fromkeys(r["variant"] for r in rows))
    if not variants:
        sys.exit("figures: campaign.csv has no row")
    # A variant's memories top to bottom as the campaign lists them, its "all" row first.
    per_variant = {v: [r for r in rows if r["variant"] == v] for v in variants}
    for v in variants:
        per_variant[v].sort(key=lambda r: r["memory"] != "all")
    height = max(len(r) for r in per_variant.values())
    fig, axes = plt.subplots(1, len(variants), figsize=(4.6 * len(variants), 0.32 * height + 1.8),
                             squeeze=False)
    parts = [("masked", "#59a14f"), ("sdc", "#e15759"), ("detected", "#f28e2b")]
    for ax, v in zip(axes[0], variants):
        mine = per_variant[v]
        ys = range(len(mine))
        left = [0.0] * len(mine)
        for part, colour in parts:
            widths = [number(r[f"{part}_fraction"]) or 0.0 for r in mine]
            ax.barh(ys, widths, left=left, color=colour, label=part, height=0.7)
            left = [a + b for a, b in zip(left, widths)]
        # The masked fraction's interval is the vulnerable fraction's, mirrored.
        for y, r in zip(ys, mine):
            m, lo, hi = (number(r[f"masked_{k}"]) for k in ("fraction", "low", "high"))
            if m is not None:
                ax.errorbar(m, y, xerr=[[m - lo], [hi - m]], color="black", capsize=2,
                            linewidth=0.8)
            ax.text(1.02, y, r["upsets"], va="center", fontsize=7)
        labels = [r["memory"].removeprefix(v + ".") for r in mine]
        ax.set_yticks(list(ys), labels, fontsize=8)
        if labels and labels[0] == "all":
            ax.get_yticklabels()[0].set_fontweight("bold")
        ax.invert_yaxis()
        ax.set_xlim(0, 1.1)
        ax.set_xticks([0, 0.25, 0.5, 0.75, 1.0])
        ax.set_xlabel("fraction of the memory's upsets")
        ax.set_title(f"{v} ({per_variant[v][0]['upsets']} upsets; count on the right)",
                     fontsize=9)
        ax.grid(axis="x", alpha=0.3)
    axes[0][0].legend(loc="lower left", bbox_to_anchor=(0, 1.06), ncol=3, fontsize=8,
                      frameon=False)
    fig.suptitle("Soft-error campaign: outcome of single-bit upsets per memory", fontsize=10)
    fig.tight_layout()
    save(fig, out, "campaign")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir")
    ap.add_argument("-o", "--out")
    ap.add_argument("--frames", default="0:2", help="FIRST:LAST frames of the schedules")
    ap.add_argument("--x", help="sweep: column for x (default frame_latency.mean_us)")
    ap.add_argument("--y", help="sweep: column for y (default achieved_fps)")
    a = ap.parse_args()
    try:
        first, last = (int(v) for v in a.frames.split(":"))
    except ValueError:
        sys.exit(f"figures: --frames '{a.frames}': expected FIRST:LAST")
    out = a.out or os.path.join(a.dir, "figures")
    summary_path = os.path.join(a.dir, "summary.json")
    results_path = os.path.join(a.dir, "results.csv")
    if not os.path.exists(summary_path) and not os.path.exists(results_path):
        sys.exit(f"figures: {a.dir} is neither a run (summary.json) nor a sweep (results.csv)")
    os.makedirs(out, exist_ok=True)
    if os.path.exists(summary_path):
        summary = json.load(open(summary_path))
        # A single variant's summary lists its variant; an `all` run's maps them by name.
        if isinstance(summary.get("variants"), list):
            summary["variants"] = {v["variant"]: v for v in summary["variants"]}
        if not summary.get("variants"):
            sys.exit(f"figures: {summary_path} has no simulated variant (a golden run)")
        stage_figure(summary, out)
        for name, v in summary["variants"].items():
            schedule_figure(a.dir, name, v.get("clock_mhz", 100.0), (first, last), out)
    if os.path.exists(os.path.join(a.dir, "campaign.csv")):
        campaign_figure(a.dir, out)
    elif os.path.exists(results_path):
        pareto_figure(a.dir, a.x or "frame_latency.mean_us", a.y or "achieved_fps", out)
        sweep = Sweep(a.dir)
        for supported, draw in SWEEP_FIGURES:
            if supported(sweep):
                draw(sweep, out)


if __name__ == "__main__":
    main()
