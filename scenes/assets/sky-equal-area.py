# Writes scenes/assets/sky-equal-area.png: an 8 × 8 sky in the equal-area octahedral mapping
# (lancer's `mapping = "equal_area"`, pbrt-v4's square maps). With u', v' = 2(x + ½)/8 − 1 and
# 2(y + ½)/8 − 1, the inner diamond |u'| + |v'| < 1 is the upper hemisphere: sky blue, with a
# white 2 × 2 sun at the centre (straight up); outside it, brown ground; texels on the diamond
# (the horizon) average the two. Colours are linear, written as sRGB.
import struct, zlib
N = 8
SUN, SKY, GROUND = (1.0, 1.0, 1.0), (0.25, 0.45, 0.9), (0.3, 0.18, 0.08)
def srgb(c):
    c = max(0.0, min(1.0, c))
    s = c * 12.92 if c <= 0.0031308 else 1.055 * c ** (1 / 2.4) - 0.055
    return int(round(s * 255))
rows = []
for y in range(N):
    row = bytearray([0])
    for x in range(N):
        u, v = 2 * (x + 0.5) / N - 1, 2 * (y + 0.5) / N - 1
        d = abs(u) + abs(v)
        if x in (3, 4) and y in (3, 4):
            c = SUN
        elif d < 1 - 1e-9:
            c = SKY
        elif d > 1 + 1e-9:
            c = GROUND
        else:
            c = tuple((a + b) / 2 for a, b in zip(SKY, GROUND))
        row += bytes(srgb(ch) for ch in c)
    rows.append(bytes(row))
raw = b"".join(rows)
def chunk(t, d):
    c = struct.pack(">I", len(d)) + t + d
    return c + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", N, N, 8, 2, 0, 0, 0))
png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
open("scenes/assets/sky-equal-area.png", "wb").write(png)
