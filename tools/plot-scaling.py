#!/usr/bin/env python3
"""Draws light-count scaling (tools/light-scaling.sh output, TSV) as an SVG line chart:
lighting-pass time against light count, tiled and brute force, log-log.
    tools/plot-scaling.py scaling.tsv "title" > plot.svg
Stands in until `yamidama bench` draws its plots (issue 6)."""
import math
import sys

rows = [l.rstrip("\n").split("\t") for l in open(sys.argv[1]) if l.strip()]
title = sys.argv[2] if len(sys.argv) > 2 else "lighting pass time against light count"
head, data = rows[0], rows[1:]
col = {name: i for i, name in enumerate(head)}
series = {}
for r in data:
    if len(r) < len(head):
        continue
    series.setdefault(r[col["culling"]], []).append((float(r[col["lights"]]), float(r[col["lighting_ms"]])))
W, H, L, R, T, B = 640, 400, 70, 20, 40, 50
xs = [x for s in series.values() for x, _ in s]
ys = [y for s in series.values() for _, y in s]
x0, x1 = math.log10(min(xs)), math.log10(max(xs))
y0, y1 = math.floor(math.log10(min(ys))), math.ceil(math.log10(max(ys)))
px = lambda x: L + (math.log10(x) - x0) / (x1 - x0) * (W - L - R)
py = lambda y: H - B - (math.log10(y) - y0) / (y1 - y0) * (H - T - B)
out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
       f'<rect width="{W}" height="{H}" fill="white"/>',
       f'<text x="{W / 2}" y="20" text-anchor="middle" font-size="14">{title}</text>']
for e in range(int(y0), int(y1) + 1):
    y = py(10 ** e)
    out.append(f'<line x1="{L}" y1="{y:.1f}" x2="{W - R}" y2="{y:.1f}" stroke="#ddd"/>')
    out.append(f'<text x="{L - 6}" y="{y + 4:.1f}" text-anchor="end">{10 ** e:g} ms</text>')
for x in sorted(set(xs)):
    out.append(f'<line x1="{px(x):.1f}" y1="{T}" x2="{px(x):.1f}" y2="{H - B}" stroke="#eee"/>')
    out.append(f'<text x="{px(x):.1f}" y="{H - B + 16}" text-anchor="middle">{int(x)}</text>')
out.append(f'<text x="{W / 2}" y="{H - 10}" text-anchor="middle">point lights (log scale)</text>')
colors = {"tiled": "#c0392b", "none": "#2c3e50"}
labels = {"tiled": "tiled (16x16 tiles)", "none": "brute force (culling=none)"}
for k, (name, pts) in enumerate(sorted(series.items(), reverse=True)):
    pts.sort()
    path = " ".join(f"{px(x):.1f},{py(y):.1f}" for x, y in pts)
    c = colors.get(name, "#888")
    out.append(f'<polyline points="{path}" fill="none" stroke="{c}" stroke-width="2"/>')
    for x, y in pts:
        out.append(f'<circle cx="{px(x):.1f}" cy="{py(y):.1f}" r="3" fill="{c}"/>')
    out.append(f'<text x="{L + 10}" y="{T + 16 + 16 * k}" fill="{c}">{labels.get(name, name)}</text>')
out.append("</svg>")
print("\n".join(out))
