#!/usr/bin/env bash
# Issue 21's GPU figures (docs/perf.md, "Performance part 1"): the fortress at 1920x1080 with
# its effect list, today's binary (.gpu/yamidama-old) beside the new one (.gpu/yamidama), RUNS
# (default 2) runs of FRAMES (default 200) frames per configuration, alternating binaries, plus the new knobs one at a time.
# Run on the GPU machine from the project root after gpu-prep.sh filled .gpu/ and the old
# binary was copied to .gpu/yamidama-old:  bash tools/gpu-perf21.sh   (results under $OUT)
set -u
. "$(dirname "$0")/progress.sh"
out=${OUT:-out/gpu21}
mkdir -p "$out"
here=$(pwd)/.gpu
# The binaries may travel compressed (the carried tree is size-limited).
for b in yamidama yamidama-old; do
  [ -f "$here/$b.gz" ] && gunzip -f "$here/$b.gz" && chmod +x "$here/$b"
done
# run.sh's environment, once, then each binary directly.
for f in "$here"/deb/*.deb; do dpkg -x "$f" / 2>/dev/null; done
ldconfig 2>/dev/null || true
icd=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
[ -f "$icd" ] && export VK_DRIVER_FILES="$icd" VK_ICD_FILENAMES="$icd"
export LD_LIBRARY_PATH="$here/lib:/usr/local/nvidia/lib64:/usr/local/nvidia/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader > "$out/gpu.txt" 2>&1 || true
configs=(
  "old|old|"
  "new|new|"
  "new-split|new|--set light_pass=split"
  "new-nocache|new|--set shadow_cache=off"
  "new-raster-post|new|--set post=raster"
  "new-scale075|new|--set render_scale=0.75"
  "old-low|old|--set quality=low"
  "new-low|new|--set quality=low"
  "old-1024|old|--set lights=1024 --set effects="
  "new-1024-fused|new|--set lights=1024 --set effects= --set light_pass=fused"
  "new-1024-split|new|--set lights=1024 --set effects= --set light_pass=split"
)
runs=${RUNS:-2}
frames=${FRAMES:-200}
# ONLY="old new ...": just those configurations (a short device budget).
if [ -n "${ONLY:-}" ]; then
  kept=()
  for c in "${configs[@]}"; do
    case " $ONLY " in *" ${c%%|*} "*) kept+=("$c") ;; esac
  done
  configs=("${kept[@]}")
fi
steps=$(( ${#configs[@]} * runs )) k=0
for i in $(seq "$runs"); do
  for c in "${configs[@]}"; do
    IFS='|' read -r name bin args <<< "$c"
    k=$((k + 1)); progress "$k" "$steps" "$name, run $i"
    exe="$here/yamidama"; [ "$bin" = old ] && exe="$here/yamidama-old"
    # shellcheck disable=SC2086
    "$exe" render --scene assets/scenes/fortress.toml --size 1920x1080 --frames "$frames" --set validation=off \
      $args --stats-json "$out/$name-$i.json" --out "$out/$name.png" > "$out/$name-$i.log" 2>&1 || echo "$name run $i failed"
  done
done
# Validation on NVIDIA, the new defaults and the split form.
for extra in "" "--set light_pass=split --set render_scale=0.75"; do
  "$here/yamidama" render --scene assets/scenes/fortress.toml --size 1920x1080 --frames 10 --set validation=on $extra \
    --stats-json "$out/validated${extra:+-split}.json" --out "$out/validated.png" > "$out/validated${extra:+-split}.log" 2>&1
done
echo "done: $(cat "$out/gpu.txt")"
