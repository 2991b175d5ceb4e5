#!/usr/bin/env bash
# Times lancer's implicit surfaces (type = "implicit") against POV-Ray 3.7's isosurface on the same
# functions, bounds, camera, light and image, with equal samples per pixel (see README.md here).
#
#   bench/povray-isosurface/compare.sh          # from anywhere; it runs from the repository root
#
# Settings (environment variables):
#   LANCER         the lancer binary (default target/release/lancer: run `cargo build --release`
#                  first; this script does not build)
#   WIDTH, HEIGHT  image size (400 x 400)
#   SPP            camera samples per pixel (16). It must be a perfect square, because POV-Ray's
#                  antialiasing method 1 takes R*R samples per pixel (+R4 gives 16)
#   THREADS        worker threads for both renderers (1: least noise on a shared machine)
#   RUNS           timed runs of each render; the best one is reported (3)
#   SCENES         which scenes (default "sphere iso_sphere iso_torus iso_blobs")
#   HOLES=0        skip the last, untimed part (a too-low gradient bound in both renderers)
#
# Each scene NAME has NAME.pov and NAME.toml (lipschitz given = POV's max_gradient); the iso_*
# scenes also have NAME_auto.toml (lipschitz left out: lancer bounds the gradient itself).
# Output images and logs go to bench/povray-isosurface/out/ (ignored by git).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
cd "$root"

LANCER="${LANCER:-target/release/lancer}"
WIDTH="${WIDTH:-400}"
HEIGHT="${HEIGHT:-400}"
SPP="${SPP:-16}"
THREADS="${THREADS:-1}"
RUNS="${RUNS:-3}"
SCENES="${SCENES:-sphere iso_sphere iso_torus iso_blobs}"
HOLES="${HOLES:-1}"
dir="bench/povray-isosurface"
out="$dir/out"
mkdir -p "$out"

[[ -x "$LANCER" ]] || { echo "no lancer binary at $LANCER: run 'cargo build --release' or set LANCER=path" >&2; exit 1; }
command -v povray >/dev/null || { echo "povray not found: install it with 'apt-get install -y povray' (Debian/Ubuntu)" >&2; exit 1; }
aa_depth="$(awk -v s="$SPP" 'BEGIN { r = int(sqrt(s) + 0.5); if (r * r != s || r < 1) exit 1; print r }')" \
    || { echo "SPP=$SPP is not a perfect square (POV-Ray's +AM1 takes R*R samples per pixel)" >&2; exit 2; }

# best_of CMD...: runs CMD $RUNS times; prints "WALL CPU", the smallest wall time and the smallest
# CPU time (user + sys of the process) in seconds, each the minimum over the runs on its own.
# CMD's stdout and stderr go to $log (the last run's output is kept); each run is appended to
# $out/times.tsv.
best_of() {
    local bw="" bc="" i w u s c t
    for ((i = 0; i < RUNS; i++)); do
        t="$( { TIMEFORMAT='%3R %3U %3S'; time "$@" >"$log" 2>&1; } 2>&1 )" \
            || { echo "failed: $* (see $log)" >&2; tail -20 "$log" >&2; return 1; }
        read -r w u s <<<"$t"
        c="$(awk -v u="$u" -v s="$s" 'BEGIN { printf "%.3f", u + s }')"
        printf '%s\t%s\t%s\t%s\t%s\n' "$(basename "$log" .log)" "$((i + 1))" "$w" "$c" \
            "$(cut -d' ' -f1 /proc/loadavg 2>/dev/null || echo ?)" >>"$out/times.tsv"
        if [[ -z "$bw" ]] || awk -v a="$w" -v b="$bw" 'BEGIN { exit !(a < b) }'; then bw="$w"; fi
        if [[ -z "$bc" ]] || awk -v a="$c" -v b="$bc" 'BEGIN { exit !(a < b) }'; then bc="$c"; fi
    done
    echo "$bw $bc"
}

# POV-Ray: antialiasing method 1 with threshold 0.0 supersamples every pixel on an R x R jittered
# grid (+J1.0), as in bench/povray/compare.sh. +L: common.inc is found next to the scenes.
pov() { # SCENE.pov OUTPUT.png [Declare=...]
    povray +I"$1" +L"$dir" +O"$2" +FN +W"$WIDTH" +H"$HEIGHT" +Q9 +A0.0 +AM1 +R"$aa_depth" +J1.0 \
        +WT"$THREADS" -D -V "${@:3}"
}
lancer() { # SCENE.toml OUTPUT.png [more options]
    "$LANCER" render "$1" -o "$2" --spp "$SPP" --width "$WIDTH" --height "$HEIGHT" --threads "$THREADS" "${@:3}"
}
# pov_check LOG: POV's sample count and its max_gradient warnings, if any
pov_check() {
    local samples px=$((WIDTH * HEIGHT))
    samples="$(sed -n 's/.*Samples: *\([0-9][0-9]*\).*/\1/p' "$1" | head -1)"
    [[ "$samples" == "$((px * SPP))" ]] ||
        echo "  WARNING: POV-Ray took ${samples:-?} supersamples; expected $((px * SPP)) ($SPP per pixel)" >&2
    # "The maximum gradient found was 3.421, but max_gradient of the isosurface was set to 4.200. ..."
    tr '\n' ' ' <"$1" | sed 's/  */ /g' |
        grep -o 'The maximum gradient found was [0-9.]*, but max_gradient of the isosurface was set to [0-9.]*\.\( The isosurface may contain holes!\)\?' |
        sed 's/^/  POV warns: /' || true
}
lancer_check() { grep -i 'warning' "$1" | sed 's/^/  lancer: /' || true; }

echo "lancer implicit vs POV-Ray isosurface: ${WIDTH}x${HEIGHT}, $SPP spp, $THREADS thread(s), best of $RUNS"
echo "  $(povray --version 2>&1 | grep -m1 -o 'POV-Ray [0-9][^ ]*' || echo 'POV-Ray ?'); lancer: $LANCER ($("$LANCER" --version 2>/dev/null || echo '?'))"
echo "  $(uname -m), $(nproc) cores; load before: $(uptime | sed 's/.*load average: //')"
echo

# Every timed run, for a look at the spread: render, run, wall s, CPU s, 1-minute load average.
printf 'render\trun\twall_s\tcpu_s\tload1\n' >"$out/times.tsv"
declare -A PW PC LW LC AW AC
for s in $SCENES; do
    log="$out/pov_$s.log"; read -r PW[$s] PC[$s] <<<"$(best_of pov "$dir/$s.pov" "$out/pov_$s.png")"
    pov_check "$log"
    log="$out/lancer_$s.log"; read -r LW[$s] LC[$s] <<<"$(best_of lancer "$dir/$s.toml" "$out/lancer_$s.png")"
    lancer_check "$log"
    if [[ -f "$dir/${s}_auto.toml" ]]; then
        log="$out/lancer_${s}_auto.log"
        read -r AW[$s] AC[$s] <<<"$(best_of lancer "$dir/${s}_auto.toml" "$out/lancer_${s}_auto.png")"
        lancer_check "$log"
    else
        AW[$s]="${LW[$s]}"; AC[$s]="${LC[$s]}" # the analytic sphere has no bound to give
    fi
done

r() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", a / b }'; }
echo
echo "seconds, best of $RUNS: wall (CPU = user + sys). lancer L: lipschitz given (= POV's max_gradient);"
echo "lancer auto: lipschitz left out. POV/x: POV-Ray's time over lancer's (above 1: lancer is faster)."
printf '%-11s | %-16s | %-16s %-12s | %-16s %-12s\n' scene POV-Ray "lancer L" "POV/L" "lancer auto" "POV/auto"
printf '%-11s | %-16s | %-16s %-12s | %-16s %-12s\n' "" "wall (cpu)" "wall (cpu)" "wall (cpu)" "wall (cpu)" "wall (cpu)"
for s in $SCENES; do
    printf '%-11s | %-16s | %-16s %-12s | %-16s %-12s\n' "$s" \
        "${PW[$s]} (${PC[$s]})" \
        "${LW[$s]} (${LC[$s]})" "$(r "${PW[$s]}" "${LW[$s]}") ($(r "${PC[$s]}" "${LC[$s]}"))" \
        "${AW[$s]} (${AC[$s]})" "$(r "${PW[$s]}" "${AW[$s]}") ($(r "${PC[$s]}" "${AC[$s]}"))"
done
if [[ -n "${PW[sphere]:-}" ]]; then
    echo
    echo "cost over the analytic sphere (wall (cpu)): POV-Ray | lancer L | lancer auto"
    for s in $SCENES; do
        [[ "$s" == sphere ]] && continue
        printf '  %-11s %-13s | %-13s | %-13s\n' "$s" \
            "$(r "${PW[$s]}" "${PW[sphere]}") ($(r "${PC[$s]}" "${PC[sphere]}"))" \
            "$(r "${LW[$s]}" "${LW[sphere]}") ($(r "${LC[$s]}" "${LC[sphere]}"))" \
            "$(r "${AW[$s]}" "${LW[sphere]}") ($(r "${AC[$s]}" "${LC[sphere]}"))"
    done
fi
echo "  load after: $(uptime | sed 's/.*load average: //')"
echo "images: $out/pov_*.png, $out/lancer_*.png"

# ---------------------------------------------------------------------------------------------
# Untimed: the unit sphere with a gradient bound far below the true one (4.16) in both renderers.
# POV-Ray marches with the bound it is given and loses the surface (holes, or nothing at all);
# lancer's Lipschitz march only steps further, and a step that lands inside is a sign change.
if [[ "$HOLES" == 1 ]]; then
    echo
    echo "too-low bounds (untimed, 1 run each): iso_sphere with max_gradient / lipschitz = 1.5 and 0.5"
    for g in 1.5 0.5; do
        log="$out/pov_low$g.log"
        pov "$dir/iso_sphere.pov" "$out/pov_iso_sphere_low$g.png" Declare=MAXGRAD="$g" >"$log" 2>&1
        pov_check "$log"
        sed "s/^lipschitz = .*/lipschitz = $g/" "$dir/iso_sphere.toml" >"$out/iso_sphere_low$g.toml"
        log="$out/lancer_low$g.log"
        lancer "$out/iso_sphere_low$g.toml" "$out/lancer_iso_sphere_low$g.png" >"$log" 2>&1
        lancer_check "$log"
    done
    echo "images: $out/pov_iso_sphere_low*.png, $out/lancer_iso_sphere_low*.png"
fi
