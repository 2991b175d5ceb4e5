#!/bin/sh
# Renders the three caustic scenes with `path`, `photon` (the scene's own settings) and `sppm`
# for the same wall-clock time each (T seconds, default 10; 2 x T for the Cornell box) into
# docs/caustic-*-{path,photon,sppm}.png, at 192 pixels wide. Run from the repository root after
# `cargo build --release`:   sh bench/photon/equal-time.sh [SCENE...]   (default: all three)
set -e
T=${T:-10}
bin=target/release/lancer
tmp=$(mktemp -d)
cp -r scenes/assets "$tmp/"
# The scene with its [integrator] table (up to the next blank line) replaced by $2.
variant() {
    awk -v block="$2" '
        /^\[integrator\]/ { print "[integrator]"; print block; skip = 1; next }
        skip && /^$/ { skip = 0 }
        !skip { print }' "scenes/$1.toml"
}
for scene in ${@:-caustic-sphere caustic-ring caustic-cornell}; do
    case $scene in
        caustic-sphere) r=0.04; size="--width 192 --height 144"; t=$T ;;
        caustic-ring) r=0.02; size="--width 192 --height 144"; t=$T ;;
        caustic-cornell) r=0.03; size="--width 192 --height 192"; t=$((2 * T)) ;;
    esac
    for integrator in path photon sppm; do
        case $integrator in
            path) variant $scene 'type = "path"
max_depth = 8' > "$tmp/$scene.toml" ;;
            photon) cp "scenes/$scene.toml" "$tmp/$scene.toml" ;;
            sppm) variant $scene "type = \"sppm\"
photons = 200000
initial_radius = $r
max_depth = 8" > "$tmp/$scene.toml" ;;
        esac
        echo "$scene $integrator ($t s):"
        $bin render "$tmp/$scene.toml" $size --time-limit $t -o "docs/$scene-$integrator.png"
    done
done
rm -r "$tmp"
