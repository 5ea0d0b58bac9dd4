#!/usr/bin/env bash
# The soak (docs/perf.md): the game left running in a window for MINUTES (default 60), on
# lavapipe under Xvfb with validation on, memory sampled every few seconds. Not a CI test: it
# takes the hour it says. Writes OUT (default out/soak)/soak.tsv, soak.png and soak.md; exits
# non-zero on any validation message or a loop of the replay that ends unlike the first.
#   tools/soak.sh [MINUTES] [OUT]       YAMIDAMA_BIN picks the binary (default: release build)
set -euo pipefail
minutes="${1:-60}"
out="${2:-out/soak}"
bin="${YAMIDAMA_BIN:-${CARGO_TARGET_DIR:-target}/release/yamidama}"
if [ ! -x "$bin" ]; then
    echo "no binary at $bin: run \`cargo build --release\` first (or set YAMIDAMA_BIN)" >&2
    exit 1
fi
icd=$(ls /usr/share/vulkan/icd.d/lvp_icd.*.json 2>/dev/null | head -n1)
if [ -z "$icd" ]; then
    echo "lavapipe's ICD is missing (apt install mesa-vulkan-drivers)" >&2
    exit 1
fi
command -v xvfb-run >/dev/null || { echo "xvfb-run is missing (apt install xvfb xauth)" >&2; exit 1; }
# The screen is larger than any size the soak asks for (the settings menu's 1600x900 at most).
VK_DRIVER_FILES="$icd" YAMIDAMA_SILENT=1 YAMIDAMA_REQUIRE_VALIDATION=1 \
    xvfb-run -a -s "-screen 0 1920x1200x24" "$bin" soak --minutes "$minutes" --out "$out" --set validation=on
