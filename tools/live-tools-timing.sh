#!/usr/bin/env bash
# The live tools' figures on one machine (docs/tools.md): shader hot reload's time from a save
# to the rewritten frame (`render --watch` with scripted saves of the lighting shader and of an
# include), the profile's per-pass medians beside passes[].gpu_ms (--stats-json), and
# `bench --quick`'s wall time. Results go to $OUT (default out/live-tools).
#   BIN="target/release/yamidama" SIZE=640x360 tools/live-tools-timing.sh      # here
#   bash .gpu/live-tools-timing.sh                                            # a GPU machine (gpu-prep.sh)
# SKIP_BENCH=1 leaves the bench out.
set -u
OUT=${OUT:-out/live-tools}
mkdir -p "$OUT"
# BIN: how to run the binary (default the packaged one); SIZE: the frames' size.
BIN=${BIN:-bash .gpu/run.sh}
SIZE=${SIZE:-1920x1080}
run() { $BIN "$@"; }
run gpus > "$OUT/gpus.txt" 2>&1
# 1. Profile vs passes, fortress and showcase at 1080p, 60 frames.
for s in fortress showcase; do
  run render --scene assets/scenes/$s.toml --size $SIZE --frames 60 --out /tmp/$s.png --stats-json "$OUT/profile-$s.json" > "$OUT/profile-$s.log" 2>&1
  python3 - "$OUT/profile-$s.json" > "$OUT/profile-$s.txt" 2>&1 <<'PY' || true
import json, sys
s = json.load(open(sys.argv[1]))
prof = {p["name"]: p for p in s["profile"]["passes"]}
print(f'{s["device"]["name"]}, {s["scene"]}, {s["size"][0]}x{s["size"][1]}: pass, passes[].gpu_ms, profile median, worst, frames')
for p in s["passes"]:
    q = prof.get(p["name"], {})
    print(f'{p["name"]:<14} {p["gpu_ms"]!s:>10} {q.get("median_ms")!s:>10} {q.get("worst_ms")!s:>10} {q.get("frames")}')
PY
done
# 2. render --watch: six saves of lighting.comp, two of an include (brdf.glsl: every lit pass).
for s in fortress showcase; do
  rm -rf /tmp/sg && cp -r shaders_glsl /tmp/sg
  run render --watch --scene assets/scenes/$s.toml --size $SIZE --out /tmp/w.png --set shader_dir=/tmp/sg > "$OUT/watch-$s.log" 2>&1 &
  pid=$!
  for i in $(seq 1 60); do grep -q watching "$OUT/watch-$s.log" && break; sleep 0.5; done
  for i in 1 2 3 4 5 6; do
    if [ $((i % 2)) = 1 ]; then from='vec4(result, 1.0)'; to='vec4(result * 1.5, 1.0)'; else from='vec4(result * 1.5, 1.0)'; to='vec4(result, 1.0)'; fi
    sed -i "s/imageStore(hdr_out, pixel, $from);/imageStore(hdr_out, pixel, $to);/" /tmp/sg/deferred/lighting.comp
    sleep 2
  done
  for i in 1 2; do echo "// edit $i" >> /tmp/sg/include/brdf.glsl; sleep 4; done
  kill $pid 2>/dev/null; pkill -f "render --watch" 2>/dev/null; wait $pid 2>/dev/null
done
[ -n "${SKIP_BENCH:-}" ] && exit 0
# 3. bench --quick, its wall time (the promise: seconds on every driver).
start=$(date +%s%N)
run bench --quick --out /tmp/bq > "$OUT/bench-quick.log" 2>&1; rc=$?
echo "bench --quick: $(( ($(date +%s%N) - start) / 1000000 )) ms wall, exit $rc" > "$OUT/bench-quick-time.txt"
cp -r /tmp/bq "$OUT/bench-quick" 2>/dev/null || true
