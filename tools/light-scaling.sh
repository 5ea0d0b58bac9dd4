#!/usr/bin/env bash
# Light-count scaling of the lighting pass, tiled against brute force, on the fortress's first
# hall: for each light count and culling mode, `render --frames N` and one summary line
# (lighting ms, whole frame ms, light evaluations, lights per tile). Used for docs/perf.md
# until `yamidama bench` draws the plot (issue 6).
#   tools/light-scaling.sh BIN SIZE FRAMES "COUNTS" > out.tsv
set -u
. "$(dirname "$0")/progress.sh"
bin=${1:?binary}; size=${2:-1920x1080}; frames=${3:-100}; counts=${4:-"64 256 1024 4096"}
tmp=$(mktemp -d)
steps=$(($(wc -w <<<"$counts") * 2)) k=0
echo -e "lights\tculling\tlighting_ms\tframe_ms\tevaluations\tmax_per_tile\tmean_per_tile\toverflows"
for n in $counts; do
  for c in tiled none; do
    k=$((k + 1)); progress "$k" "$steps" "$n lights, culling $c"
    $bin render --scene assets/scenes/fortress.toml --size "$size" --frames "$frames" --set validation=off \
      --set camera=0,2.2,-3,1.5,2.6,-30 --set lights="$n" --set culling="$c" \
      --stats-json "$tmp/s.json" --out "$tmp/o.png" > /dev/null 2>&1 || { echo -e "$n\t$c\tfailed"; continue; }
    python3 - "$tmp/s.json" "$n" "$c" <<'PY' 2>/dev/null || grep -o '"lighting","gpu_ms":[0-9.]*' "$tmp/s.json"
import json, sys
d = json.load(open(sys.argv[1])); l = d["lights"]
ms = {p["name"]: p["gpu_ms"] for p in d["passes"]}
print(f'{sys.argv[2]}\t{sys.argv[3]}\t{ms["lighting"]:.3f}\t{d["gpu_frame_ms"]:.3f}\t{l["light_evaluations"]}\t{l["lights_per_tile_max"]}\t{l["lights_per_tile_mean"]:.1f}\t{l["tile_overflows"]}')
PY
  done
done
rm -rf "$tmp"
