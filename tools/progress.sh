# Sourced by the tools' scripts: `progress K N WHAT` puts a line on stderr before step K of N,
# with the time so far and the time left at the pace of the steps done (bash's SECONDS counts
# from the script's start). stdout stays the script's own output (tables other tools read).

# Seconds as "42 s" or, from two minutes, "7 min".
_progress_time() {
    if [ "$1" -lt 120 ]; then echo "$1 s"; else echo "$(($1 / 60)) min"; fi
}

progress() {
    local k=$1 n=$2 left="estimating the time left"
    if [ "$k" -gt 1 ]; then
        left="about $(_progress_time $((SECONDS * (n - k + 1) / (k - 1)))) left"
    fi
    echo "[$k/$n] $3 ($(_progress_time "$SECONDS") elapsed, $left)" >&2
}
