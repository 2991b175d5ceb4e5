#!/bin/bash
# A/B comparison of two lancer builds on the `bench-trace` ray sets, robust to the drift of a
# shared machine: both builds trace at the same time, one thread each, pinned to the two
# cores (swapped every round), so that whatever slows the machine slows both. On the Intel VM
# of the first sessions two runs of the same build agreed within 1 % this way, where runs one
# after the other scattered by 10 to 30 %; on the AMD VM since then its cores drift apart at
# times, and an A/A series has ranged from 0.75 to 1.32 per round.
#
#   bench/trace-ab.sh OLD_BINARY NEW_BINARY ROUNDS [bench-trace arguments...]
#   bench/trace-ab.sh /tmp/lancer-main target/release/lancer 4 --generate-sphere 7
#
# Prints each round's Mrays/s and the ratios NEW / OLD (and whether both built the same tree:
# same BVH bytes and hit counts), then their medians, geometric means and range. Run an A/A
# series (a binary against itself) beside any A/B before believing it.
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 OLD_BINARY NEW_BINARY ROUNDS [bench-trace arguments...]" >&2
  exit 2
fi
old=$1 new=$2 rounds=$3
shift 3
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for i in $(seq "$rounds"); do
  if [ $((i % 2)) = 0 ]; then c_old=0 c_new=1; else c_old=1 c_new=0; fi
  taskset -c $c_old "$old" bench-trace "$@" --threads 1 --repeats 2 > "$out/old.json" &
  taskset -c $c_new "$new" bench-trace "$@" --threads 1 --repeats 2 > "$out/new.json"
  wait
  python3 - "$out/old.json" "$out/new.json" <<'EOF'
import json, sys
a, b = (json.loads(open(f).readline()) for f in sys.argv[1:3])
c, i = "coherent_mrays_per_s", "incoherent_mrays_per_s"
same = (a["bvh_bytes"], a["hits_coherent"], a["hits_incoherent"]) == (b["bvh_bytes"], b["hits_coherent"], b["hits_incoherent"])
print(f"old {a[c]:.3f} {a[i]:.3f}  new {b[c]:.3f} {b[i]:.3f}  ratio coherent {b[c] / a[c]:.3f} incoherent {b[i] / a[i]:.3f}  {'same' if same else 'other'}-tree")
EOF
done | tee "$out/rounds"
python3 - "$out/rounds" <<'EOF'
import math, statistics, sys
rows = [line.split() for line in open(sys.argv[1])]
coh = [float(r[8]) for r in rows]
inc = [float(r[10]) for r in rows]
print(f"median ratio new/old: coherent {statistics.median(coh):.3f}, incoherent {statistics.median(inc):.3f}")
# Rounds swap the cores, so over an even number of rounds the geometric mean cancels a steady
# speed difference between the two cores (the median does not).
gm = lambda xs: math.exp(sum(math.log(x) for x in xs) / len(xs))
print(f"geometric mean new/old: coherent {gm(coh):.3f}, incoherent {gm(inc):.3f}"
      + ("" if len(rows) % 2 == 0 else " (odd number of rounds: one core counts once more)"))
print(f"per-round coherent ratios from {min(coh):.3f} to {max(coh):.3f}")
if all(r[-1] == "same-tree" for r in rows):
    # The same BVH size and hit counts: the builds made the same tree, so any difference is the
    # traversal code's or the machine's (on the 2-core VM its cores drift apart: an A/A series of
    # one binary against itself gave rounds from 0.76 to 1.32).
    print("both builds made the same tree (BVH bytes and hit counts)")
EOF
