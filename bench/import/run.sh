#!/usr/bin/env bash
# Parse time and peak memory of a 1M-triangle scene given three ways: a pbrt text
# `trianglemesh`, a pbrt `plymesh` and a lancer TOML mesh (the same binary PLY), each loaded
# by `lancer info` (parse, import, mesh read, BVH build). Usage: bench/import/run.sh [N]
# (N × N grid, 2·(N−1)² triangles; default 708 → 1,000,000 triangles).
set -euo pipefail
N=${1:-708}
L=${LANCER:-target/release/lancer}
D=$(mktemp -d)
trap 'rm -rf "$D"' EXIT
python3 - "$N" "$D" <<'PY'
import math, struct, sys
n, d = int(sys.argv[1]), sys.argv[2]
pts = [(i / (n - 1) * 2 - 1, 0.2 * math.sin(7 * i / n) * math.cos(5 * j / n), j / (n - 1) * 2 - 1)
       for j in range(n) for i in range(n)]
tris = []
for j in range(n - 1):
    for i in range(n - 1):
        a = j * n + i
        tris += [(a, a + n, a + 1), (a + 1, a + n, a + n + 1)]
head = "LookAt 0 3 3  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 40\n" \
       "Film \"rgb\" \"integer xresolution\" 64 \"integer yresolution\" 64\nWorldBegin\n" \
       "LightSource \"distant\" \"point3 to\" [0 -1 0]\n"
with open(f"{d}/text.pbrt", "w") as f:
    f.write(head + "Shape \"trianglemesh\"\n  \"point3 P\" [\n")
    f.write("\n".join(f"{x:.6f} {y:.6f} {z:.6f}" for x, y, z in pts))
    f.write(" ]\n  \"integer indices\" [\n")
    f.write("\n".join(f"{a} {b} {c}" for a, b, c in tris))
    f.write(" ]\n")
with open(f"{d}/grid.ply", "wb") as f:
    f.write(f"ply\nformat binary_little_endian 1.0\nelement vertex {len(pts)}\nproperty float x\n"
            f"property float y\nproperty float z\nelement face {len(tris)}\n"
            "property list uchar int vertex_indices\nend_header\n".encode())
    f.write(b"".join(struct.pack("<3f", *p) for p in pts))
    f.write(b"".join(struct.pack("<B3i", 3, *t) for t in tris))
with open(f"{d}/ply.pbrt", "w") as f:
    f.write(head + "Shape \"plymesh\" \"string filename\" \"grid.ply\"\n")
with open(f"{d}/ply.toml", "w") as f:
    f.write("[camera]\ntype = \"perspective\"\norigin = [0.0, 3.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\n"
            "fov = 40.0\n[film]\nwidth = 64\nheight = 64\n[[lights]]\ntype = \"directional\"\n"
            "direction = [0.0, -1.0, 0.0]\n[[shapes]]\ntype = \"mesh\"\nfile = \"grid.ply\"\n")
print(f"{len(tris)} triangles, {len(pts)} vertices")
PY
ls -l "$D" | awk 'NR > 1 { printf "%-10s %8.1f MB\n", $9, $5 / 1e6 }'
for s in text.pbrt ply.pbrt ply.toml; do
    /usr/bin/time -f "$s: %e s wall, %M KB peak RSS" "$L" info "$D/$s" > /dev/null
done
