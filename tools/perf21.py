#!/usr/bin/env python3
"""Issue 21's headless figures (docs/perf.md, "Performance part 1"): two yamidama binaries side by
side, runs interleaved (old, new, new, old, ...) so the machine's drift hits both; each run
renders FRAMES frames of the fortress and reports each pass's median (`--stats-json`); the table
gives per configuration the median over runs of every pass of either binary, and the frame's
sum without the read-back.

    tools/perf21.py OLD_BIN NEW_BIN [--runs 3] [--frames 10] [--size 640x360]
"""
import argparse
import importlib.util
import os
import statistics
import sys
import tempfile

HALL = "camera=0,2,-2,0,2,-30"
# name, --set pairs for the old binary, for the new one (None: the new one only).
CONFIGS = [
    ("defaults", [], []),
    ("quality=low", ["quality=low"], ["quality=low"]),
    ("low, render_scale=0.5", None, ["quality=low", "render_scale=0.5"]),
    ("defaults, render_scale=0.5", None, ["render_scale=0.5"]),
    ("first hall, low", ["quality=low", HALL], ["quality=low", HALL]),
    ("first hall, low, fused", None, ["quality=low", HALL, "light_pass=fused"]),
    ("first hall, low, shadow_cache=off, post=raster", None,
     ["quality=low", HALL, "shadow_cache=off", "post=raster"]),
]


# One run of a binary: compare-pass-times.py's (each pass's median GPU ms, and the device).
_spec = importlib.util.spec_from_file_location("compare_pass_times", os.path.join(os.path.dirname(__file__),
                                                                                 "compare-pass-times.py"))
_compare = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_compare)


def run(binary, pairs, size, frames, out):
    return _compare.run(binary, "assets/scenes/fortress.toml", size, frames, out, ["validation=off", *pairs])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--size", default="640x360")
    a = ap.parse_args()
    device = "?"
    with tempfile.TemporaryDirectory() as out:
        for k, (name, old_pairs, new_pairs) in enumerate(CONFIGS):
            print(f"[{k + 1}/{len(CONFIGS)}] {name}", file=sys.stderr)
            which = [("new", new_pairs)] + ([("old", old_pairs)] if old_pairs is not None else [])
            times = {w: {} for w, _ in which}
            for i in range(a.runs):
                for w, pairs in which if i % 2 == 0 else list(reversed(which)):
                    passes, device = run(getattr(a, w), pairs, a.size, a.frames, out)
                    for p, ms in passes.items():
                        times[w].setdefault(p, []).append(ms)
            names = list(times.get("old", {}))
            names += [p for p in times["new"] if p not in names]
            print(f"\n{name} ({a.size}, {a.runs} runs of {a.frames} frames, {device})")
            print(f"{'pass':<20}{'old ms':>10}{'new ms':>10}")
            sums = {w: 0.0 for w in times}
            for p in names:
                row = f"{p:<20}"
                for w in ("old", "new"):
                    if w not in times:
                        row += f"{'':>10}"
                        continue
                    v = times[w].get(p)
                    m = statistics.median(v) if v else None
                    if m is not None and p != "readback":
                        sums[w] += m
                    row += f"{m:>10.2f}" if m is not None else f"{'-':>10}"
                print(row)
            print(f"{'sum (no readback)':<20}" + "".join(
                f"{sums[w]:>10.2f}" if w in sums else f"{'':>10}" for w in ("old", "new")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
