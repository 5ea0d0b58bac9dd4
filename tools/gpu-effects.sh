#!/usr/bin/env bash
# Per-pass GPU time of each optional effect and each shadow/bloom setting on the fortress
# courtyard: three runs of FRAMES frames per variant, one line per run:
#   variant <tab> pass=ms ... <tab> frame=ms
# tools/gpu-effects.sh BIN [SIZE] [FRAMES] [variant ...]   (default: every variant below)
set -u
. "$(dirname "$0")/progress.sh"
bin=${1:?binary}; size=${2:-1920x1080}; frames=${3:-200}; shift 3 2>/dev/null || shift $#
tmp=$(mktemp -d)
declare -A sets=(
  [none]="effects="
  [sky]="effects=sky"
  [ibl]="effects=sky,ibl"
  [ibl_mip]="effects=sky,ibl ibl=mip"
  [vsm2048]="effects=sky,shadows"
  [vsm2048_16bit]="effects=sky,shadows shadow_moments=16"
  [vsm1024]="effects=sky,shadows shadow_size=1024"
  [vsm4096]="effects=sky,shadows shadow_size=4096"
  [vsm_blur0]="effects=sky,shadows shadow_blur=0"
  [vsm_blur8]="effects=sky,shadows shadow_blur=8"
  [hard]="effects=sky,shadows shadow_filter=hard"
  [pcf2]="effects=sky,shadows shadow_filter=pcf2"
  [pcf5]="effects=sky,shadows shadow_filter=pcf5"
  [bloom6]="effects=sky,bloom"
  [bloom3]="effects=sky,bloom bloom_levels=3"
  [particles]="effects=sky,particles"
  [all]="effects=sky,shadows,bloom,fxaa,ibl,particles"
)
order="none sky ibl ibl_mip vsm2048 vsm2048_16bit vsm1024 vsm4096 vsm_blur0 vsm_blur8 hard pcf2 pcf5 bloom6 bloom3 particles all"
[ $# -gt 0 ] && order="$*"
steps=$(($(wc -w <<<"$order") * 3)) k=0
for v in $order; do
  args=(); for kv in ${sets[$v]}; do args+=(--set "$kv"); done
  for i in 1 2 3; do
    k=$((k + 1)); progress "$k" "$steps" "$v, run $i"
    $bin render --scene assets/scenes/fortress.toml --size "$size" --frames "$frames" --set validation=off \
      "${args[@]}" --stats-json "$tmp/s.json" --out "$tmp/o.png" > "$tmp/log" 2>&1 || { echo "$v failed: $(tail -2 "$tmp/log")"; continue; }
    python3 -c "
import json,sys
d=json.load(open(sys.argv[1]))
print(sys.argv[2], ' '.join('%s=%.4f' % (q['name'], q['gpu_ms']) for q in d['passes'] if q['name'] != 'readback'), 'frame=%.4f' % d['gpu_frame_ms'], sep='\t')" "$tmp/s.json" "$v"
  done
done
rm -rf "$tmp"
