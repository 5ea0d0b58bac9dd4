#!/usr/bin/env python3
"""Draws a frame as a Mermaid flowchart from `--stats-json` output (its `frame_graph`): passes
as boxes in order, targets as rounded nodes, an arrow from each target a pass reads and to each
it writes. The picture in docs/architecture.md is this tool's output for the showcase scene:

    yamidama render --scene assets/scenes/showcase.toml --size 320x180 --stats-json s.json
    tools/frame-diagram.py s.json
"""
import json
import sys


def node(name):
    return "t_" + "".join(c if c.isalnum() else "_" for c in name)


def main():
    if len(sys.argv) != 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if len(sys.argv) == 2 else 2
    graph = json.load(open(sys.argv[1]))["frame_graph"]
    sizes = {t["name"]: t for t in graph["targets"]}
    lines = ["flowchart LR"]
    for t in graph["targets"]:
        label = f'{t["name"]}<br/>{t["format"]} {t["width"]}x{t["height"]}'
        lines.append(f'  {node(t["name"])}(["{label}"])')
    for i, p in enumerate(graph["passes"]):
        pid = f"p{i}"
        lines.append(f'  {pid}["{i + 1}. {p["name"]}<br/>{p["kind"]}, {len(p["barriers"])} barriers"]')
        for r in p["reads"]:
            if r in sizes:
                lines.append(f"  {node(r)} --> {pid}")
        for w in p["writes"]:
            if w in sizes:
                lines.append(f"  {pid} --> {node(w)}")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
