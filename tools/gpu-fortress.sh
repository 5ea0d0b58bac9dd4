#!/usr/bin/env bash
# Renders the fortress and the figures at 1920x1080 on the GPU machine (see docs/perf.md):
# three runs of 200 frames for each view, stats and the last frame under $OUT.
# Run there as: bash tools/gpu-fortress.sh   (after gpu-prep.sh filled .gpu/)
set -u
. "$(dirname "$0")/progress.sh"
out=${OUT:-out/gpu}
mkdir -p "$out"
# Five views three times, then two validated runs.
steps=17 k=0
run() { # name, extra args...
  local name=$1; shift
  for i in 1 2 3; do
    k=$((k + 1)); progress "$k" "$steps" "$name, run $i"
    bash .gpu/run.sh render --size 1920x1080 --frames 200 --set validation=off \
      --stats-json "$out/$name-$i.json" --out "$out/$name.png" "$@" > "$out/$name-$i.log" 2>&1 || echo "$name run $i failed"
  done
}
run court --scene assets/scenes/fortress.toml
run hall --scene assets/scenes/fortress.toml --set camera=0,2,-2,0,2,-30
run arena --scene assets/scenes/fortress.toml --set camera=0,6,-62,0,4,-90
run figures --scene assets/scenes/showcase.toml --set anim=idle
run demo
# Validation on NVIDIA: a few frames of each scene with the layer on.
for s in fortress showcase; do
  k=$((k + 1)); progress "$k" "$steps" "$s with validation"
  bash .gpu/run.sh render --size 1920x1080 --frames 10 --set validation=on --scene assets/scenes/$s.toml \
    --stats-json "$out/validated-$s.json" --out "$out/validated-$s.png" > "$out/validated-$s.log" 2>&1
done
head -3 "$out/court-1.log"
