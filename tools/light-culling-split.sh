#!/usr/bin/env bash
# The lighting pass's culling share: the fortress's first hall with N lights, per tile size,
# shading on (the whole pass) and off (culling alone), lighting-pass median GPU ms.
#   tools/light-culling-split.sh BIN SIZE FRAMES "COUNTS"
set -u
. "$(dirname "$0")/progress.sh"
bin=${1:?binary}; size=${2:-1920x1080}; frames=${3:-100}; counts=${4:-"1024 4096"}
tmp=$(mktemp -d)
steps=$(($(wc -w <<<"$counts") * 6)) k=0
echo -e "lights\ttile\tshading\tlighting_ms"
for n in $counts; do
  for t in 8 16 32; do
    for s in on off; do
      k=$((k + 1)); progress "$k" "$steps" "$n lights, tile $t, shading $s"
      $bin render --scene assets/scenes/fortress.toml --size "$size" --frames "$frames" --set validation=off \
        --set camera=0,2.2,-3,1.5,2.6,-30 --set lights="$n" --set tile="$t" --set shading="$s" \
        --stats-json "$tmp/s.json" --out "$tmp/o.png" > /dev/null 2>&1 || { echo -e "$n\t$t\t$s\tfailed"; continue; }
      ms=$(python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(next(p['gpu_ms'] for p in d['passes'] if p['name']=='lighting'))" "$tmp/s.json")
      echo -e "$n\t$t\t$s\t$ms"
    done
  done
done
rm -rf "$tmp"
