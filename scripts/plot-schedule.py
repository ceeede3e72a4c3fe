#!/usr/bin/env python3
"""Draws a variant's schedule from its stages.csv as an SVG: one lane per unit, a bar per stage
and frame (the model's version of the paper's Figure 8). Standard library only.

    scripts/plot-schedule.py out/v1/stages.csv [--frames 0:3] [-o schedule.svg]
"""
import argparse
import csv
import os
import sys
import xml.etree.ElementTree as ET
from xml.sax.saxutils import escape

# One colour per stage, S1..S10.
COLOURS = ["#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f",
           "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac"]
LANE_H, LANE_GAP, LEFT, TOP, WIDTH = 28, 10, 70, 40, 1200


def parse_frames(text):
    try:
        first, last = (int(v) for v in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--frames '{text}': expected FIRST:LAST")
    if first < 0 or last < first:
        raise argparse.ArgumentTypeError(f"--frames '{text}': expected 0 <= FIRST <= LAST")
    return first, last


def read_rows(path, frames):
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            want = ["frame", "stage", "unit", "start_cycle", "end_cycle", "cycles"]
            if reader.fieldnames != want:
                sys.exit(f"plot-schedule: {path}: not a stages.csv (header {reader.fieldnames})")
            rows = [r for r in reader if r["unit"] != "all"
                    and frames[0] <= int(r["frame"]) <= frames[1]]
    except OSError as e:
        sys.exit(f"plot-schedule: {path}: {e.strerror}")
    if not rows:
        sys.exit(f"plot-schedule: {path}: no stage rows for frames {frames[0]}:{frames[1]}")
    return rows


def render(rows, clock_mhz, title):
    units = sorted({r["unit"] for r in rows}, key=lambda u: (len(u), u))
    t0 = min(int(r["start_cycle"]) for r in rows)
    t1 = max(int(r["end_cycle"]) for r in rows)
    scale = WIDTH / max(t1 - t0, 1)
    height = TOP + len(units) * (LANE_H + LANE_GAP) + 60
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{LEFT + WIDTH + 20}" '
           f'height="{height}" font-family="sans-serif" font-size="11">',
           f'<text x="{LEFT}" y="20" font-size="14">{escape(title)}</text>']
    for i, unit in enumerate(units):
        y = TOP + i * (LANE_H + LANE_GAP)
        out.append(f'<text x="8" y="{y + LANE_H * 0.65:.1f}">{escape(unit)}</text>')
        out.append(f'<rect x="{LEFT}" y="{y}" width="{WIDTH}" height="{LANE_H}" fill="#f4f4f4"/>')
    for r in rows:
        y = TOP + units.index(r["unit"]) * (LANE_H + LANE_GAP)
        x = LEFT + (int(r["start_cycle"]) - t0) * scale
        w = max((int(r["end_cycle"]) - int(r["start_cycle"])) * scale, 0.5)
        stage = int(r["stage"][1:])
        us = int(r["cycles"]) / clock_mhz
        out.append(f'<rect x="{x:.2f}" y="{y}" width="{w:.2f}" height="{LANE_H}" '
                   f'fill="{COLOURS[(stage - 1) % 10]}"><title>frame {r["frame"]} {r["stage"]} '
                   f'on {r["unit"]}: {us:.1f} us</title></rect>')
        if w > 30:
            out.append(f'<text x="{x + 3:.2f}" y="{y + LANE_H * 0.65:.1f}" fill="white">'
                       f'{r["stage"]} f{r["frame"]}</text>')
    axis_y = TOP + len(units) * (LANE_H + LANE_GAP) + 15
    ms = (t1 - t0) / clock_mhz / 1000
    for k in range(11):
        x = LEFT + WIDTH * k / 10
        out.append(f'<line x1="{x:.1f}" y1="{axis_y - 8}" x2="{x:.1f}" y2="{axis_y - 2}" stroke="black"/>')
        out.append(f'<text x="{x:.1f}" y="{axis_y + 10}" text-anchor="middle">'
                   f'{ms * k / 10:.1f} ms</text>')
    legend_y = axis_y + 30
    for s in range(10):
        x = LEFT + s * 70
        out.append(f'<rect x="{x}" y="{legend_y - 9}" width="10" height="10" fill="{COLOURS[s]}"/>')
        out.append(f'<text x="{x + 14}" y="{legend_y}">S{s + 1}</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n", len(units)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("stages_csv")
    ap.add_argument("--frames", type=parse_frames, default=(0, 2), help="FIRST:LAST (default 0:2)")
    ap.add_argument("--clock-mhz", type=float, default=100.0, help="cycles to time (default 100)")
    ap.add_argument("-o", "--output", default="schedule.svg")
    args = ap.parse_args()
    rows = read_rows(args.stages_csv, args.frames)
    svg, lanes = render(rows, args.clock_mhz,
                        f"{args.stages_csv}: frames {args.frames[0]}-{args.frames[1]}")
    ET.fromstring(svg)  # well-formed, or this raises before anything is written
    tmp = args.output + ".tmp"
    try:
        with open(tmp, "w") as f:
            f.write(svg)
        os.replace(tmp, args.output)  # never a half-written output
    except OSError as e:
        sys.exit(f"plot-schedule: {args.output}: {e.strerror}")
    print(f"wrote {args.output}: {len(rows)} spans on {lanes} units")


if __name__ == "__main__":
    main()
