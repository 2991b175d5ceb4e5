#!/bin/bash
# A/B comparison of two lancer builds on the `bench-trace` ray sets, robust to the drift of a
# shared machine: both builds trace at the same time, one thread each, pinned to the two
# cores (swapped every round), so that whatever slows the machine slows both. On the 2-core
# development VM, two runs of the same build agree within 1 % this way, where runs one after
# the other scatter by 10 to 30 %.
#
#   bench/trace-ab.sh OLD_BINARY NEW_BINARY ROUNDS [bench-trace arguments...]
#   bench/trace-ab.sh /tmp/lancer-main target/release/lancer 4 --generate-sphere 7
#
# Prints each round's Mrays/s and the ratios NEW / OLD, then their medians.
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
print(f"old {a[c]:.3f} {a[i]:.3f}  new {b[c]:.3f} {b[i]:.3f}  ratio coherent {b[c] / a[c]:.3f} incoherent {b[i] / a[i]:.3f}")
EOF
done | tee "$out/rounds"
python3 - "$out/rounds" <<'EOF'
import statistics, sys
rows = [line.split() for line in open(sys.argv[1])]
coh = [float(r[8]) for r in rows]
inc = [float(r[10]) for r in rows]
print(f"median ratio new/old: coherent {statistics.median(coh):.3f}, incoherent {statistics.median(inc):.3f}")
EOF
