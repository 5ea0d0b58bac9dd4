#!/usr/bin/env python3
"""Per-pass GPU times of two yamidama binaries, measured in one sitting: runs are interleaved
(old, new, old, new, ...) so that drift of the machine hits both alike; each run renders FRAMES
frames and reports each pass's median (`--stats-json`); the table gives, per scene and pass,
the median over runs of both binaries and their ratio.

    tools/compare-pass-times.py OLD_BIN NEW_BIN [--runs 5] [--frames 8] [--size 320x180]
        [--scene demo --scene assets/scenes/showcase.toml ...]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile


def run(binary, scene, size, frames, out, pairs=()):
    """One run: each pass's median GPU ms, and the device's name. `pairs` are `--set` knobs."""
    cmd = [binary, "render", "--scene", scene, "--size", size, "--frames", str(frames),
           "--out", os.path.join(out, "frame.png"), "--stats-json", os.path.join(out, "s.json")]
    for p in pairs:
        cmd += ["--set", p]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    stats = json.load(open(os.path.join(out, "s.json")))
    return {p["name"]: p["gpu_ms"] for p in stats["passes"] if p["gpu_ms"] is not None}, stats["device"]["name"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--frames", type=int, default=8)
    ap.add_argument("--size", default="320x180")
    ap.add_argument("--scene", action="append")
    a = ap.parse_args()
    scenes = a.scene or ["demo", "assets/scenes/showcase.toml", "assets/scenes/fortress.toml"]
    device = "?"
    with tempfile.TemporaryDirectory() as out:
        for scene in scenes:
            times = {"old": {}, "new": {}}
            for i in range(a.runs):
                for which in ("old", "new") if i % 2 == 0 else ("new", "old"):
                    passes, device = run(getattr(a, which), scene, a.size, a.frames, out)
                    for name, ms in passes.items():
                        times[which].setdefault(name, []).append(ms)
            print(f"\n{scene} ({a.size}, {a.runs} runs of {a.frames} frames each, {device})")
            print(f"{'pass':<16}{'old ms':>10}{'new ms':>10}{'new/old':>10}")
            total = [0.0, 0.0]
            for name in times["old"]:
                o = statistics.median(times["old"][name])
                n = statistics.median(times["new"].get(name, [float("nan")]))
                total[0] += o
                total[1] += n
                print(f"{name:<16}{o:>10.3f}{n:>10.3f}{n / o if o else float('nan'):>10.3f}")
            print(f"{'sum':<16}{total[0]:>10.3f}{total[1]:>10.3f}{total[1] / total[0]:>10.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
