#!/usr/bin/env bash
# FXAA's cost per preset on the fortress courtyard, three runs of FRAMES frames each, one line per
# run: preset, fxaa ms, tonemap ms, frame ms.   tools/gpu-fxaa.sh BIN SIZE
set -u
. "$(dirname "$0")/progress.sh"
bin=${1:?binary}; size=${2:-1920x1080}; frames=${3:-200}
tmp=$(mktemp -d)
for p in off low medium high; do
  for i in 1 2 3; do
    k=$((${k:-0} + 1)); progress "$k" 12 "fxaa $p, run $i"
    e=sky,fxaa; [ "$p" = off ] && e=sky
    $bin render --scene assets/scenes/fortress.toml --size "$size" --frames "$frames" --set validation=off \
      --set effects=$e --set fxaa=$([ "$p" = off ] && echo medium || echo "$p") \
      --stats-json "$tmp/s.json" --out "$tmp/o.png" > /dev/null 2>&1 || { echo "$p failed"; continue; }
    python3 -c "import json,sys; d=json.load(open(sys.argv[1])); m={q['name']:q['gpu_ms'] for q in d['passes']}; print(sys.argv[2], round(m.get('fxaa',0),4), round(m['tonemap'],4), round(d['gpu_frame_ms'],4))" "$tmp/s.json" "$p"
  done
done
rm -rf "$tmp"
