#!/bin/bash
# lancer's BVH against Intel Embree 3 on the ray sets of `lancer bench-trace`, the way the
# README's figures were taken: RUNS runs of `bench-trace --backend embree` per mesh and thread
# count (each run builds both BVHs and traces every ray set three times, lancer's and Embree's
# passes interleaved), then per configuration the medians of the per-run ratios lancer / Embree
# and the best figures of each kernel.
#
#   cargo build --release --features embree        # needs libembree-dev
#   bench/embree/compare.sh [MESH.ply ...]          # default: the generated sphere, level 8
#   RUNS=10 LANCER=target/release/lancer bench/embree/compare.sh /path/to/dragon_vrip.ply
#
# Mesh files are traced with --fit. Raw JSON lines go to $OUT (default: a temporary file).
# Each median comes with its 95 % bootstrap interval (this machine's runs scatter by ±10 %).
# POOL="raw1 raw2 ..." summarizes earlier raw outputs together instead of running anything
# (the README's traversal figures pool four runs of the same code this way).
set -euo pipefail
lancer=${LANCER:-target/release/lancer}
runs=${RUNS:-10}
out=${OUT:-$(mktemp)}
meshes=("$@")
if [ -n "${POOL:-}" ]; then
  out=$(mktemp)
  # shellcheck disable=SC2086
  cat $POOL > "$out"
  runs=0
else
  : > "$out"
fi
for run in $(seq "$runs"); do
  for t in 1 2; do
    echo "# sphere-8 $t" >> "$out"
    "$lancer" bench-trace --generate-sphere 8 --backend embree --threads "$t" >> "$out"
    for m in "${meshes[@]}"; do
      echo "# $(basename "$m") $t" >> "$out"
      "$lancer" bench-trace "$m" --fit --backend embree --threads "$t" >> "$out"
    done
  done
done
python3 - "$out" <<'PY'
import collections, json, random, statistics, sys
runs = collections.defaultdict(list)
key, cur = None, {}
for line in open(sys.argv[1]):
    if line.startswith("#"):
        key, cur = tuple(line[2:].split()), {}
    elif line.startswith("{"):
        d = json.loads(line)
        cur[d["backend"]] = d
        if len(cur) == 2:
            runs[key].append(cur)
print("mesh threads runs | coherent: median ratio [95 % interval], best lancer/embree | incoherent: same | build s: same | MB lancer/embree | mismatches")
for (mesh, t), rs in sorted(runs.items()):
    def med(f):
        ratios = [r["lancer"][f] / r["embree"][f] for r in rs]
        rng = random.Random(1)
        boot = sorted(statistics.median(rng.choices(ratios, k=len(ratios))) for _ in range(4000))
        return f"{statistics.median(ratios):.3f} [{boot[100]:.3f}-{boot[3899]:.3f}]"
    def best(f, pick):
        return pick(r["lancer"][f] for r in rs), pick(r["embree"][f] for r in rs)
    c, i = best("coherent_mrays_per_s", max), best("incoherent_mrays_per_s", max)
    b = best("build_seconds", min)
    e = rs[0]["embree"]
    print(f"{mesh} {t} {len(rs)} | {med('coherent_mrays_per_s')}, {c[0]:.2f}/{c[1]:.2f} "
          f"| {med('incoherent_mrays_per_s')}, {i[0]:.2f}/{i[1]:.2f} "
          f"| {med('build_seconds')}, {b[0]:.3f}/{b[1]:.3f} "
          f"| {rs[0]['lancer']['bvh_bytes'] / 1e6:.0f}/{e['bvh_bytes'] / 1e6:.0f} "
          f"| {e['mismatches_coherent']}/{e['mismatches_incoherent']}")
PY
