#!/usr/bin/env python3
"""Summary and plot of `cartomatic bench-explore` runs (issue 17 §7).

Reads runs.csv or runs_partial.csv (the streamed file an interrupted or
running job leaves), prints a Markdown table per (robots, strategy) with the
Explore-Bench metrics beside the times to 90 % and 99 %, the paired
difference MinPos - greedy (same start poses) and writes Fig. 6 as SVG.
Standard library only.

  tests/bench/fig6_summary.py DIR/runs_partial.csv --svg docs/images/fig6.svg --title T
"""
import argparse
import csv
import math
import statistics
import sys
from collections import defaultdict

COLOURS = {"minpos": "#1f77b4", "nearest": "#d62728", "greedy": "#2ca02c", "hungarian": "#9467bd"}


def num(v):
    return float(v) if v not in ("", None) else math.nan


def mean_std(xs):
    xs = [x for x in xs if not math.isnan(x)]
    if not xs:
        return math.nan, math.nan, 0
    return statistics.fmean(xs), (statistics.stdev(xs) if len(xs) > 1 else 0.0), len(xs)


def svg_plot(points, title, path):
    """points: {strategy: [(robots, mean, std)]}; log2 x axis."""
    w, h, left, right, top, bottom = 640, 400, 70, 130, 40, 50
    xs = sorted({r for pts in points.values() for r, _, _ in pts})
    ys = [m + s for pts in points.values() for _, m, s in pts if not math.isnan(m)]
    if not xs or not ys:
        sys.exit("fig6_summary: no finished run to plot")
    y_max = max(ys) * 1.1
    lx0, lx1 = math.log2(xs[0]), math.log2(xs[-1]) if xs[-1] > xs[0] else math.log2(xs[0]) + 1

    def px(r):
        return left + (math.log2(r) - lx0) / (lx1 - lx0) * (w - left - right)

    def py(v):
        return h - bottom - v / y_max * (h - top - bottom)

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" '
           f'font-family="sans-serif" font-size="12">',
           f'<rect width="{w}" height="{h}" fill="white"/>',
           f'<text x="{w / 2}" y="20" text-anchor="middle" font-size="14">{title}</text>',
           f'<line x1="{left}" y1="{h - bottom}" x2="{w - right}" y2="{h - bottom}" stroke="black"/>',
           f'<line x1="{left}" y1="{top}" x2="{left}" y2="{h - bottom}" stroke="black"/>',
           f'<text x="{(left + w - right) / 2}" y="{h - 12}" text-anchor="middle">robots</text>',
           f'<text x="16" y="{h / 2}" transform="rotate(-90 16 {h / 2})" text-anchor="middle">'
           'simulated time to 99 % (s), mean ± std</text>']
    for r in xs:
        out.append(f'<text x="{px(r):.1f}" y="{h - bottom + 16}" text-anchor="middle">{r}</text>')
    step = 10 ** math.floor(math.log10(y_max / 4))
    step *= 5 if y_max / step > 20 else (2 if y_max / step > 10 else 1)
    v = 0.0
    while v <= y_max:
        out.append(f'<line x1="{left - 4}" y1="{py(v):.1f}" x2="{w - right}" y2="{py(v):.1f}" '
                   'stroke="#ddd"/>')
        out.append(f'<text x="{left - 6}" y="{py(v) + 4:.1f}" text-anchor="end">{v:g}</text>')
        v += step
    for k, (s, pts) in enumerate(sorted(points.items())):
        c = COLOURS.get(s, "black")
        pts = [p for p in sorted(pts) if not math.isnan(p[1])]
        d = " ".join(f"{px(r):.1f},{py(m):.1f}" for r, m, _ in pts)
        out.append(f'<polyline points="{d}" fill="none" stroke="{c}" stroke-width="2"/>')
        for r, m, sd in pts:
            out.append(f'<line x1="{px(r):.1f}" y1="{py(m - sd):.1f}" x2="{px(r):.1f}" '
                       f'y2="{py(m + sd):.1f}" stroke="{c}"/>')
            out.append(f'<circle cx="{px(r):.1f}" cy="{py(m):.1f}" r="3" fill="{c}"/>')
        ly = top + 20 + 18 * k
        out.append(f'<line x1="{w - right + 10}" y1="{ly}" x2="{w - right + 30}" y2="{ly}" '
                   f'stroke="{c}" stroke-width="2"/>')
        out.append(f'<text x="{w - right + 35}" y="{ly + 4}">{s}</text>')
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv")
    ap.add_argument("--svg")
    ap.add_argument("--title", default="Fig. 6")
    a = ap.parse_args()
    try:
        rows = list(csv.DictReader(open(a.csv)))
    except OSError as e:
        sys.exit(f"fig6_summary: cannot read {a.csv}: {e}")
    if not rows or "time_to_99_s" not in rows[0]:
        sys.exit(f"fig6_summary: {a.csv} has no bench-explore runs (no time_to_99_s column)")
    cells = defaultdict(list)
    by_seed = defaultdict(dict)
    for r in rows:
        key = (int(r["robots"]), r["strategy"])
        cells[key].append(r)
        by_seed[(int(r["robots"]), r["seed"])][r["strategy"]] = num(r["time_to_99_s"])
    print("| robots | strategy | runs | t90 s | t99 s | path m | overlap | work CV | CPU s/run |")
    print("|---|---|---|---|---|---|---|---|---|")
    points = defaultdict(list)
    for (robots, s) in sorted(cells):
        rs = cells[(robots, s)]
        t90 = mean_std([num(r["time_to_90_s"]) for r in rs])
        t99 = mean_std([num(r["time_to_99_s"]) for r in rs])
        dist = mean_std([num(r["total_distance_m"]) for r in rs])
        ov = mean_std([num(r["overlap"]) for r in rs])
        cv = mean_std([num(r["work_cv"]) for r in rs])
        cpu = mean_std([num(r["cpu_s"]) for r in rs])
        points[s].append((robots, t99[0], t99[1]))
        print(f"| {robots} | {s} | {len(rs)} | {t90[0]:.1f} ± {t90[1]:.1f} | "
              f"{t99[0]:.1f} ± {t99[1]:.1f} | {dist[0]:.0f} | {ov[0]:.3f} | {cv[0]:.3f} | "
              f"{cpu[0]:.2f} |")
    print("\nPaired t99 difference MinPos - greedy and MinPos - hungarian (same start poses):")
    for robots in sorted({k[0] for k in cells}):
        for other in ("greedy", "hungarian"):
            d = [v["minpos"] - v[other] for (n, _), v in by_seed.items()
                 if n == robots and "minpos" in v and other in v
                 and not math.isnan(v["minpos"]) and not math.isnan(v[other])]
            if not d:
                continue
            m = statistics.fmean(d)
            se = statistics.stdev(d) / math.sqrt(len(d)) if len(d) > 1 else math.nan
            wins = sum(1 for x in d if x < 0)
            print(f"  {robots:2d} robots, vs {other:9s}: {m:+7.1f} s (± {se:.1f} s.e.), "
                  f"MinPos faster in {wins} of {len(d)} pairs")
    total_cpu = sum(num(r["cpu_s"]) for r in rows)
    print(f"\n{len(rows)} runs, {total_cpu:.0f} s CPU in the runs")
    if a.svg:
        svg_plot(points, a.title, a.svg)


if __name__ == "__main__":
    main()
