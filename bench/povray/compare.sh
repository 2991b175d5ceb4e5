#!/usr/bin/env bash
# Times lancer against POV-Ray 3.7 on the same Whitted-style Cornell box (see README.md here).
#
#   bench/povray/compare.sh            # from anywhere; it runs from the repository root
#
# Settings (environment variables):
#   WIDTH, HEIGHT  image size (400 x 400)
#   SPP            camera samples per pixel (16). It must be a perfect square, because POV-Ray's
#                  antialiasing method 1 takes R*R samples per pixel (+R4 gives 16)
#   THREADS        worker threads for both renderers (nproc)
#   RUNS           timed runs of each render; the best one is reported (3)
#   SKIP_LANCER=1  time POV-Ray only
#
# Output images and POV-Ray's logs go to bench/povray/out/ (ignored by git).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
cd "$root"

WIDTH="${WIDTH:-400}"
HEIGHT="${HEIGHT:-400}"
SPP="${SPP:-16}"
THREADS="${THREADS:-$(nproc)}"
RUNS="${RUNS:-3}"
out="bench/povray/out"
mkdir -p "$out"

aa_depth="$(awk -v s="$SPP" 'BEGIN { r = int(sqrt(s) + 0.5); if (r * r != s || r < 1) exit 1; print r }')" \
    || { echo "SPP=$SPP is not a perfect square (POV-Ray's +AM1 takes R*R samples per pixel)" >&2; exit 2; }

now() { date +%s.%N; }
# best_of CMD...: runs CMD $RUNS times and prints the smallest wall time in seconds. CMD's stdout
# and stderr go to $log (the last run's output is the one kept).
best_of() {
    local best="" t0 t1 t i
    for ((i = 0; i < RUNS; i++)); do
        t0="$(now)"
        "$@" >"$log" 2>&1 || { echo "failed: $* (see $log)" >&2; tail -20 "$log" >&2; return 1; }
        t1="$(now)"
        t="$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }')"
        if [[ -z "$best" ]] || awk -v t="$t" -v b="$best" 'BEGIN { exit !(t < b) }'; then best="$t"; fi
    done
    echo "$best"
}

# ---------------------------------------------------------------------------------------------
# (a) POV-Ray
if ! command -v povray >/dev/null; then
    echo "povray not found: install it with 'apt-get install -y povray' (Debian/Ubuntu)" >&2
    exit 1
fi
pov_version="$(povray --version 2>&1 | grep -m1 -o 'POV-Ray [0-9][^ ]*' || true)"

# The options: antialiasing method 1 with threshold 0.0 supersamples every pixel with an R x R
# jittered grid (+J1.0). POV also traces 1 ray at each pixel centre, plus 1 per pixel of the row and
# column around each render block. -D: no display, -V: no progress. The statistics stay on, for the check below.
pov_render() { # AREA_N -> prints the best wall time (the caller sets $log)
    local n="$1"
    best_of povray +Ibench/povray/cornell.pov +O"$out/pov_area$n.png" +FN \
        +W"$WIDTH" +H"$HEIGHT" +Q9 +A0.0 +AM1 +R"$aa_depth" +J1.0 \
        +WT"$THREADS" -D -V Declare=AREA_N="$n"
}
# stat NAME: the number after "NAME:" in POV-Ray's statistics
pov_stat() { sed -n "s/.*$1: *\([0-9][0-9]*\).*/\1/p" "$log" | head -1; }
pov_report() { # LABEL TIME
    local pixels samples rays shadow px=$((WIDTH * HEIGHT))
    pixels="$(pov_stat Pixels)"; samples="$(pov_stat Samples)"
    rays="$(pov_stat Rays)"; shadow="$(pov_stat 'Shadow Ray Tests')"
    printf '  %-34s %8.3f s   supersamples/px %s   camera rays/px %s   shadow rays %s   other rays %s\n' \
        "$1" "$2" \
        "$(awk -v s="$samples" -v p="$px" 'BEGIN { printf "%.2f", s / p }')" \
        "$(awk -v s="$samples" -v q="$pixels" -v p="$px" 'BEGIN { printf "%.2f", (s + q) / p }')" \
        "$shadow" "$rays"
    if [[ "$samples" != "$((px * SPP))" ]]; then
        echo "  WARNING: POV-Ray took $samples supersamples; the check expected $((px * SPP)) ($SPP per pixel)" >&2
    fi
}

echo "scene: bench/povray/cornell.toml vs bench/povray/cornell.pov, ${WIDTH}x${HEIGHT}, $SPP spp, $THREADS threads, best of $RUNS"
echo "$pov_version:"
log="$out/pov_area2.log"; pov2="$(pov_render 2)"; pov_report "2x2 jittered area light (soft)" "$pov2"
log="$out/pov_area1.log"; pov1="$(pov_render 1)"; pov_report "1x1 area light (1 shadow ray)" "$pov1"
echo "  (other rays = camera + reflected + refracted, shadow rays not counted)"

if [[ "${SKIP_LANCER:-0}" == 1 ]]; then exit 0; fi

# ---------------------------------------------------------------------------------------------
# (b) lancer: build first (not timed), then time only the render
echo "building lancer (cargo build --release) ..."
cargo build --release --quiet
bin="target/release/lancer"
[[ -x "$bin" ]] || { echo "no $bin after the build" >&2; exit 1; }
log="$out/lancer.log"
lancer="$(best_of "$bin" render bench/povray/cornell.toml -o "$out/lancer.png" \
    --spp "$SPP" --width "$WIDTH" --height "$HEIGHT" --threads "$THREADS" --quiet)"
printf 'lancer:\n  %-34s %8.3f s\n' "Whitted, 1 light sample" "$lancer"

# ---------------------------------------------------------------------------------------------
# (c) the ratios
echo "ratios (lancer time / POV-Ray time; below 1 means lancer is faster):"
awk -v l="$lancer" -v p="$pov2" 'BEGIN { printf "  vs POV 2x2 area light: %.2f  (POV/lancer = %.2fx)\n", l / p, p / l }'
awk -v l="$lancer" -v p="$pov1" 'BEGIN { printf "  vs POV 1x1 area light: %.2f  (POV/lancer = %.2fx)\n", l / p, p / l }'
echo "images: $out/lancer.png $out/pov_area2.png $out/pov_area1.png"
