#!/usr/bin/env python3
"""Judges and plots the runs scripts/soak.sh left in DIR (one folder a run: rss.csv,
frames.jsonl and, for a simulated variant, frames.csv) and writes DIR/soak.md, DIR/soak-rss.png,
DIR/soak-cycles.png and DIR/soak-weights.png.

Checks, per run:
  rss      resident memory at the end of the steady state is at most 10 % above its start (the
           steady state: from 500 frames written, a fifth of a shorter run's, to the last one;
           start and end: the medians of its first and last tenth of samples); its peak and
           the growth per 1,000 frames fitted over it are shown;
  counters every frame's cycle counts are positive and below 2^63, frames are written in order
           (the camera's frame-ready cycles increase), each mask after its frame;
  weights  every used LUT model's weight is in 1..w_cap (lnt.w_cap, 32768 by default);
  drift    processing cycles a frame, fitted on the work the data gave it (frames.csv's work
           columns: histogram depth and key comparisons, K-means iterations and their product with
           the depth, horizon, scored pixels and model tests, LUT actions) plus the frame number:
           the frame number's share over the whole run is under 1 % of the mean (no drift the
           data do not explain); its standard error and the unexplained part are shown.

    scripts/soak-report.py DIR [--w-cap N]
"""
import argparse
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_run(path):
    run = {"name": os.path.basename(path)}
    with open(os.path.join(path, "rss.csv")) as f:
        run["rss"] = [(int(r["frames_written"]), int(r["rss_kb"])) for r in csv.DictReader(f)]
    with open(os.path.join(path, "frames.jsonl")) as f:
        run["frames"] = [json.loads(line) for line in f if line.strip()]
    cycles = os.path.join(path, "frames.csv")
    run["csv"] = list(csv.DictReader(open(cycles))) if os.path.exists(cycles) else None
    return run


def check_rss(run):
    samples = [s for s in run["rss"] if s[1] > 0]
    if not samples:
        return False, "no RSS sample"
    # The steady state: once 500 frames (or a fifth of a shorter run's) are written, until the
    # last one is (after it the process writes its summary and frees its model).
    last = samples[-1][0]
    mark = max(1, min(500, last // 5))
    steady = [s for s in samples if mark <= s[0] < last]
    if len(steady) < 2:
        return True, f"not judged: no samples between frame {mark} and the last"
    # Start and end: the medians of the steady state's first and last tenth of samples, as RSS
    # moves with the input frames in flight (tens of MB under drop).
    w = max(1, len(steady) // 10)
    start = float(np.median([s[1] for s in steady[:w]]))
    end = float(np.median([s[1] for s in steady[-w:]]))
    peak = max(s[1] for s in steady)
    ok = end <= start * 1.10
    # What is left growing, if anything: the fitted slope over the steady state.
    frames = np.array([float(s[0]) for s in steady])
    slope = np.polyfit(frames, np.array([float(s[1]) for s in steady]), 1)[0] if np.ptp(frames) else 0
    return ok, (f"{start / 1024:.1f} MB (frames {steady[0][0]}-{steady[w - 1][0]}) -> "
                f"{end / 1024:.1f} MB (frames {steady[-w][0]}-{steady[-1][0]}), "
                f"{100 * (end - start) / start:+.1f} %; peak {peak / 1024:.1f} MB; "
                f"{slope * 1000 / 1024:+.2f} MB per 1,000 frames")


def check_counters(run):
    if run["csv"] is None:
        return True, "golden: no cycles"
    rows = [r for r in run["csv"] if r["status"] == "processed"]
    bad, last_written = [], -1
    for r in rows:
        written, mask = int(r["written_cycle"]), int(r["mask_cycle"])
        lat, proc = int(r["latency_cycles"]), int(r["processing_cycles"])
        if not (0 < lat < 2**63 and 0 < proc < 2**63) or mask < written or written <= last_written:
            bad.append(r["frame"])
        last_written = written
    last = int(rows[-1]["mask_cycle"]) if rows else 0
    return not bad, (f"{len(rows)} processed frames, last mask at cycle {last:,} "
                     f"({last / 1e8:.0f} s at 100 MHz)" + (f"; bad: {bad[:5]}" if bad else ""))


def check_weights(run, w_cap):
    bad = 0
    for f in run["frames"]:
        for m in f.get("lut") or []:
            if m is not None and not (1 <= int(m["w"]) <= w_cap):
                bad += 1
    return bad == 0, f"{bad} weights outside 1..{w_cap}"


# What the data make a frame's stages do (frames.csv's work columns): S2's histogram depth and
# key comparisons, S5's iterations (and their product with the depth: each iteration visits every
# key), S9's horizon, S10's scored pixels and model tests, S8's LUT actions.
WORK = ("hist_depth", "hist_probes", "kmeans_iters", "horizon", "pixels_scored", "model_tests",
        "lut_update", "lut_addition", "lut_replacement", "lut_discard")


def work_of(run, rows, golden):
    """The work columns of `rows`: the run's own; for a run from before frames.csv had
    hist_probes/pixels_scored/model_tests, golden's records of the same frames, which are the
    run's only when it processed every frame (then its LUT went through the same updates)."""
    if all(k in rows[0] for k in WORK):
        return {k: np.array([float(r[k]) for r in rows]) for k in WORK}, "its own"
    processed = sum(1 for r in run["csv"] if r["status"] == "processed")
    if golden is None or processed != len(run["csv"]):
        return None, None
    by_frame = {f["frame"]: f for f in golden["frames"]}
    out = {k: np.array([float(r[k]) for r in rows]) for k in WORK if k in rows[0]}
    for k in WORK:
        if k not in out:
            out[k] = np.array([float(by_frame[int(r["frame"])][k]) for r in rows])
    return out, "golden's (every frame processed)"


def drift(run, golden):
    if run["csv"] is None:
        return True, "golden: no cycles", None
    rows = [r for r in run["csv"] if r["status"] == "processed" and r["roi_valid"] == "true"]
    # Past the LUT's warm-up (its first 5 %), and only where there are frames enough for the fit
    # to mean something.
    rows = rows[len(rows) // 20:]
    if len(rows) < 500:
        return True, f"not judged: {len(rows)} frames (500 needed for the fit)", None
    work, source = work_of(run, rows, golden)
    if work is None:
        return False, "no work counts (frames.csv without model_tests, and no golden run of the same frames)", None
    y = np.array([float(r["processing_cycles"]) for r in rows])
    n = np.array([float(r["frame"]) for r in rows])
    cols = [np.ones_like(y)] + [work[k] for k in WORK] + [work["kmeans_iters"] * work["hist_depth"], n]
    x = np.stack(cols, axis=1)
    coef, *_ = np.linalg.lstsq(x, y, rcond=None)
    residual = y - x @ coef
    span = n.max() - n.min()
    share = coef[-1] * span / y.mean()
    # The frame number's standard error, to tell a trend from the fit's noise.
    sigma2 = residual @ residual / max(1, len(y) - x.shape[1])
    error = np.sqrt(sigma2 * np.linalg.pinv(x.T @ x)[-1, -1]) * span / y.mean()
    return abs(share) < 0.01, (f"frame-number share {100 * share:+.3f} % of the mean "
                               f"(± {100 * error:.3f} %; the work, {source}, leaves "
                               f"{100 * residual.std() / y.mean():.2f} % unexplained)"), (n, y)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir")
    ap.add_argument("--w-cap", type=int, default=32768)
    a = ap.parse_args()
    runs = [read_run(os.path.join(a.dir, d)) for d in sorted(os.listdir(a.dir))
            if os.path.isfile(os.path.join(a.dir, d, "rss.csv"))]
    if not runs:
        sys.exit(f"soak-report: no runs in {a.dir}")
    lines = ["# Soak", "", "| run | frames | rss | counters | weights | drift |", "|---|---|---|---|---|---|"]
    failed = False
    fits = {}
    golden = next((r for r in runs if r["csv"] is None), None)
    for r in runs:
        checks = [check_rss(r), check_counters(r), check_weights(r, a.w_cap)]
        ok_d, text_d, fit = drift(r, golden)
        checks.append((ok_d, text_d))
        if fit is not None:
            fits[r["name"]] = fit
        failed |= not all(ok for ok, _ in checks)
        lines.append(f"| {r['name']} | {len(r['frames'])} | " +
                     " | ".join(("ok: " if ok else "FAIL: ") + t for ok, t in checks) + " |")
    open(os.path.join(a.dir, "soak.md"), "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))

    fig, ax = plt.subplots(figsize=(9, 4))
    for r in runs:
        # Against the stream's frame the run had reached (under drop, most are never written).
        reached = [f["frame"] for f in r["frames"]]
        xs, ys = zip(*[(reached[n - 1] if n else 0, kb / 1024) for n, kb in r["rss"] if kb > 0])
        ax.plot(xs, ys, label=r["name"], linewidth=0.9)
    ax.set(xlabel="stream frame (the last written)", ylabel="resident memory (MB)",
           title="Soak: memory (the drop at the end: the process freeing its model)")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(a.dir, "soak-rss.png"), dpi=110)

    if fits:
        # A panel a run: overlaid, the later runs' points hide the earlier ones'.
        fig, axes = plt.subplots(len(fits), 1, figsize=(9, 1.2 + 1.8 * len(fits)), sharex=True,
                                 squeeze=False)
        for ax, (name, (n, y)) in zip(axes[:, 0], fits.items()):
            ax.plot(n, y / 1e5, ".", markersize=1.5)
            ax.set_title(name, fontsize=9)
            ax.set_ylabel("ms at 100 MHz", fontsize=8)
        axes[-1, 0].set_xlabel("stream frame")
        fig.suptitle("Soak: processing cycles a frame (past the LUT's warm-up)")
        fig.tight_layout()
        fig.savefig(os.path.join(a.dir, "soak-cycles.png"), dpi=110)

    fig, ax = plt.subplots(figsize=(9, 4))
    for r in runs:
        tot = [sum(int(m["w"]) for m in (f.get("lut") or []) if m) for f in r["frames"]]
        ax.plot([f["frame"] for f in r["frames"]], tot, label=r["name"], linewidth=0.8)
    ax.set(xlabel="stream frame", ylabel="sum of LUT weights", title="Soak: LUT weights")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(a.dir, "soak-weights.png"), dpi=110)
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
