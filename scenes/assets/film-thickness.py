# Writes scenes/assets/film-thickness.png: a grey map for a film's thickness over a sphere's uv
# (u around, v from pole to pole): thicker towards v = 1 (a draining soap film), with swirls.
import math, struct, zlib, sys
W, H = 256, 128
rows = []
for y in range(H):
    v = 1.0 - (y + 0.5) / H   # image row 0 is v = 1
    row = bytearray([0])
    for x in range(W):
        u = (x + 0.5) / W
        t = 0.25 + 0.55 * v
        t += 0.12 * math.sin(2 * math.pi * (3 * u + 2.0 * v) + 3.0 * math.sin(2 * math.pi * 2 * v))
        t += 0.06 * math.sin(2 * math.pi * (7 * u - 5 * v))
        g = max(0, min(255, int(round(255 * max(0.0, min(1.0, t))))))
        row.append(g)
    rows.append(bytes(row))
raw = b"".join(rows)
def chunk(t, d):
    c = struct.pack(">I", len(d)) + t + d
    return c + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", W, H, 8, 0, 0, 0, 0)) + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
open(sys.argv[1], "wb").write(png)
