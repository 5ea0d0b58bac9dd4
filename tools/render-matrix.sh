#!/usr/bin/env bash
# Renders every scene, view and effect/knob variant at a small size with one binary, so that two
# binaries' images can be compared file by file (`tools/render-matrix.sh compare A B`).
#
#   tools/render-matrix.sh render BIN OUTDIR     write OUTDIR/<case>.png (and a list of cases)
#   tools/render-matrix.sh compare DIR_A DIR_B   byte-compare the decoded pixels of each case
#
# Used to prove a refactor of the renderer changed no pixel (issue 19). Headless, lavapipe is
# enough; about five minutes on two cores.
set -euo pipefail
. "$(dirname "$0")/progress.sh"

size=${SIZE:-96x64}

# Every case, each through `one NAME ARGS...` (a render) or `one_replay SECONDS`: the caller
# defines them (to count the cases, then to render them).
all_cases() {
    local views="lit albedo normal depth roughness metallic emission lights lit_no_post position"
    for scene in demo assets/scenes/showcase.toml assets/scenes/moonlit_floor.toml \
        assets/scenes/fortress.toml assets/scenes/trial_pillar.toml; do
        local s
        s=$(basename "$scene" .toml)
        for view in $views; do
            one "$s.$view" --scene "$scene" --view "$view" --frames 2
        done
        one "$s.noeffects" --scene "$scene" --set effects= --frames 2
        for effect in sky ibl shadows bloom fxaa particles; do
            one "$s.only-$effect" --scene "$scene" --set "effects=$effect" --frames 2
        done
    done
    local v=assets/scenes/showcase.toml
    for knob in shadow_filter=hard shadow_filter=pcf2 shadow_filter=pcf5 shadow_moments=16 shadow_blur=0 \
        shadow_blur=9 shadow_size=512 position=stored tonemap=neutral culling=planes culling=none \
        diffuse=lambert ibl=mip sky_size=32 bloom_levels=1 bloom_levels=8 bloom=3 fxaa=low fxaa=high \
        quality=low quality=ultra tile=8 tile=32 draw_culling=off shading=off lights=0 lights=300 exposure=3; do
        one "showcase.$knob" --scene "$v" --set "$knob" --frames 2
        one "fortress.$knob" --scene assets/scenes/fortress.toml --set "$knob" --frames 2
    done
    one "fortress.position-stored-view" --scene assets/scenes/fortress.toml --set position=stored --view position
    one "fortress.stored-normal" --scene assets/scenes/fortress.toml --set position=stored --view normal
    one "demo.anim" --scene demo --set anim_time=0.7
    # The game's frame: HUD overlay, figures posed by the game, gates, sparks.
    for t in 3 20 60; do
        one_replay "$t"
    done
}

render_cases() {
    local bin=$1 out=$2 total=0 k=0
    mkdir -p "$out"
    : >"$out/cases.txt"
    one() { total=$((total + 1)); }
    one_replay() { total=$((total + 1)); }
    all_cases
    one() {
        local name=$1
        shift
        k=$((k + 1))
        progress "$k" "$total" "$name"
        echo "$name" >>"$out/cases.txt"
        if ! "$bin" render --size "$size" --out "$out/$name.png" "$@" >"$out/$name.log" 2>&1; then
            echo "FAILED $name (see $out/$name.log)" >&2
        fi
    }
    one_replay() {
        local t=$1
        k=$((k + 1))
        progress "$k" "$total" "replay.$t"
        echo "replay.$t" >>"$out/cases.txt"
        "$bin" replay assets/replays/victory.replay --screenshot-at "$t" --size "$size" \
            --out "$out/replay.$t.png" >"$out/replay.$t.log" 2>&1 || echo "FAILED replay.$t" >&2
    }
    all_cases
}

compare_cases() {
    python3 - "$1" "$2" <<'EOF'
import sys, os
from PIL import Image
a, b = sys.argv[1], sys.argv[2]
cases = [l.strip() for l in open(os.path.join(a, "cases.txt")) if l.strip()]
same = diff = missing = 0
for c in cases:
    pa, pb = os.path.join(a, c + ".png"), os.path.join(b, c + ".png")
    if not (os.path.exists(pa) and os.path.exists(pb)):
        print(f"MISSING {c}: {os.path.exists(pa)} {os.path.exists(pb)}")
        missing += 1
        continue
    ia, ib = Image.open(pa).convert("RGBA"), Image.open(pb).convert("RGBA")
    if ia.size == ib.size and ia.tobytes() == ib.tobytes():
        same += 1
        continue
    diff += 1
    if ia.size != ib.size:
        print(f"DIFF {c}: sizes {ia.size} vs {ib.size}")
        continue
    da, db = ia.tobytes(), ib.tobytes()
    n = sum(1 for i in range(0, len(da), 4) if da[i:i + 4] != db[i:i + 4])
    worst = max(abs(x - y) for x, y in zip(da, db))
    print(f"DIFF {c}: {n} of {ia.size[0] * ia.size[1]} pixels differ, largest channel difference {worst}")
print(f"{same} identical, {diff} different, {missing} missing, of {len(cases)} cases")
sys.exit(1 if diff or missing else 0)
EOF
}

case ${1:-} in
render) render_cases "$2" "$3" ;;
compare) compare_cases "$2" "$3" ;;
*)
    sed -n '2,9p' "$0"
    exit 2
    ;;
esac
