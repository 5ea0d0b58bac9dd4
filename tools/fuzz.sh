#!/usr/bin/env bash
# `make fuzz`: builds the fuzz crate (fuzz/) with coverage instrumentation on stable Rust and
# runs each named libFuzzer target for FUZZ_SECONDS, one at a time, on a working corpus kept
# outside the repository. Prints per target the executions, exec/s, coverage and findings.
#
#   tools/fuzz.sh [TARGET...]        (default: every target; see docs/robustness.md, "Fuzzing")
#
# Environment: FUZZ_SECONDS (60), FUZZ_WORK (~/.cache/yamidama/fuzz: working corpora and logs),
# FUZZ_CARGO_TARGET_DIR (fuzz/target), FUZZ_RSS_MB (2048), FUZZ_TIMEOUT (10 s per input),
# FUZZ_BUILD=0 (skip the build, run the binaries there are).
set -euo pipefail
cd "$(dirname "$0")/.."

targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(gltf scene replay settings set_pairs wav)
seconds=${FUZZ_SECONDS:-60}
work=${FUZZ_WORK:-$HOME/.cache/yamidama/fuzz}
rss_mb=${FUZZ_RSS_MB:-2048}
timeout=${FUZZ_TIMEOUT:-10}
triple=$(rustc -vV | sed -n 's/^host: //p')
# What cargo-fuzz passes, less -Zsanitizer (nightly only): SanitizerCoverage's 8-bit edge
# counters, PC table, comparison tracing and stack depth for libFuzzer's feedback, and the
# debug assertions and overflow checks that turn silent arithmetic bugs into crashes.
rustflags="-Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4 \
-Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table \
-Cllvm-args=-sanitizer-coverage-trace-compares -Cllvm-args=-sanitizer-coverage-stack-depth \
--cfg fuzzing -Cdebug-assertions -Coverflow-checks"

# Its own target folder: other RUSTFLAGS would rebuild the game's every time. --target keeps
# the instrumentation off build scripts and proc macros.
export CARGO_TARGET_DIR=${FUZZ_CARGO_TARGET_DIR:-$PWD/fuzz/target}
# FUZZ_BUILD=0 runs the binaries already built (when another build holds the machine).
if [ "${FUZZ_BUILD:-1}" != 0 ]; then
    (cd fuzz && RUSTFLAGS="$rustflags" ${CARGO:-cargo} build --release --target "$triple" --bins)
fi
bin_dir=$CARGO_TARGET_DIR/$triple/release

# The glTF target also starts from the small sample models of ../shared/assets-ref when it is
# there (third-party files: copied into the working corpus only, never into the repository).
extra_inputs() {
    case $1 in
        gltf) [ -d ../shared/assets-ref ] && find ../shared/assets-ref -type f \( -name '*.glb' -o -name '*.gltf' \) -size -64k ;;
        *) ;;
    esac
    return 0
}

summary=()
found=0
for t in "${targets[@]}"; do
    [ -x "$bin_dir/$t" ] || { echo "no fuzz target '$t' (known: gltf scene replay settings set_pairs wav)"; exit 2; }
    corpus=$work/corpus/$t
    artifacts=fuzz/artifacts/$t
    log=$work/logs/$t.log
    mkdir -p "$corpus" "$artifacts" "$work/logs"
    extra_inputs "$t" | while read -r f; do
        name=$(echo "${f#../shared/assets-ref/}" | tr '/' '_')
        [ -e "$corpus/$name" ] || cp "$f" "$corpus/$name"
    done
    scratch=$(mktemp -d /dev/shm/yamidama-fuzz-XXXXXX 2>/dev/null || mktemp -d)
    start=$work/logs/$t.start
    touch "$start"
    echo "== $t: ${seconds}s, working corpus $corpus, log $log"
    # Fork mode with every kind of finding ignored: a crash, hang or OOM is saved and the
    # fuzzing goes on in a fresh child, so one known bug does not hide the next. New inputs
    # go to the first folder (the working corpus); the seeds and regressions are only read.
    rc=0
    YAMIDAMA_FUZZ_DIR=$scratch nice -n 10 "$bin_dir/$t" "$corpus" "fuzz/corpus/$t" "fuzz/regressions/$t" \
        -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
        -max_total_time="$seconds" -timeout="$timeout" -rss_limit_mb="$rss_mb" \
        -artifact_prefix="$artifacts/" >"$log" 2>&1 || rc=$?
    # The last status line: "#EXECS: cov: C ft: F corp: N exec/s: R oom/timeout/crash: O/T/C time: Ss ...".
    status=$(grep -E '^#[0-9]+: cov:' "$log" | tail -n1)
    execs=$(sed -nE 's/^#([0-9]+):.*/\1/p' <<<"$status")
    secs=$(sed -nE 's/.* time: ([0-9]+)s.*/\1/p' <<<"$status")
    cov=$(grep -oE 'cov: [0-9]+ ft: [0-9]+ corp: [0-9]+' <<<"$status" || true)
    otc=$(sed -nE 's#.*oom/timeout/crash: ([0-9]+/[0-9]+/[0-9]+).*#\1#p' <<<"$status")
    rate="?"
    [ -n "$execs" ] && [ "${secs:-0}" -gt 0 ] && rate=$((execs / secs))
    line="$t: ${execs:-?} executions in ${secs:-?}s (${rate} exec/s), ${cov:-no status line}, oom/timeout/crash ${otc:-?}"
    # Each new finding, re-run alone, grouped by where it panicked (or what kind it is).
    new=$(find "$artifacts" -type f -newer "$start" | sort)
    if [ -n "$new" ]; then
        found=1
        line="$line; new findings by place:"
        kinds=$(for f in $new; do
            case $(basename "$f") in
                crash-*)
                    out=$(YAMIDAMA_FUZZ_DIR=$scratch timeout 60 "$bin_dir/$t" "$f" 2>&1 || true)
                    grep -m1 -oE 'panicked at [^ ]+' <<<"$out" || echo "crash without a panic"
                    ;;
                *) basename "$f" | cut -d- -f1;;
            esac
        done | sort | uniq -c | sed 's/^ */    /')
        line="$line"$'\n'"$kinds"
    elif [ "$rc" -ne 0 ]; then
        found=1
        line="$line; libFuzzer exited with $rc (see the log)"
    fi
    rm -rf "$scratch"
    echo "$line"
    summary+=("$line")
done

echo
echo "== fuzzing summary (${seconds}s per target)"
printf '%s\n' "${summary[@]}"
if [ "$found" -ne 0 ]; then
    echo
    echo "Findings are in fuzz/artifacts/<target>/ (logs in $work/logs). Reproduce one with"
    echo "  $bin_dir/<target> fuzz/artifacts/<target>/<file>"
    echo "then fix it and copy the input to fuzz/regressions/<target>/ under a name that says what"
    echo "it broke: tests/fuzz_regressions.rs runs it in the normal test suite from then on."
    exit 1
fi
