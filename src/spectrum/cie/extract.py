# Extracts CIE 1931 2deg CMFs (1 nm, 360-830) and CIE D65 (5 nm, 300-830) from colour-science 0.4.7
# (BSD-3-Clause) dataset sources and prints Rust const arrays with shortest round-trip f32 literals.
import re, struct, sys
root = sys.argv[1]
def block(path, key):
    txt = open(path).read()
    i = txt.index('"%s": {' % key)
    j = txt.index('}', i + len(key) + 5)
    return txt[i:j]
def f32(v):
    t = struct.unpack('f', struct.pack('f', v))[0]
    for p in range(1, 12):
        s = '%.*e' % (p, t)
        if struct.unpack('f', struct.pack('f', float(s)))[0] == t:
            m, e = s.split('e')
            e = int(e)
            # prefer plain decimal when reasonable
            d = repr(float(s))
            if 'e' not in d:
                return d
            return '%se%d' % (m, e)
    raise Exception
cm = block(root + '/cmfs.py', 'CIE 1931 2 Degree Standard Observer')
rows = re.findall(r'(\d+): \(([-\d.e]+), ([-\d.e]+), ([-\d.e]+)\)', cm)
assert len(rows) == 471 and rows[0][0] == '360' and rows[-1][0] == '830'
d = block(root + '/illuminants/sds.py', 'D65')
drows = re.findall(r'(\d+): ([-\d.e]+),', d)
assert len(drows) == 97 and drows[0][0] == '300' and drows[-1][0] == '780', len(drows)
# colour-science stops at 780 nm; 785-830 nm from the CIE's own file CIE_std_illum_D65.csv
# (CIE 2019, DOI 10.25039/CIE.DS.hjfjmt59, CC BY-SA 4.0), whose 300-780 nm 5 nm rows equal colour-science's.
tail = [63.8434, 64.304, 61.8779, 59.4519, 55.7054, 51.959, 54.6998, 57.4406, 58.8765, 60.3125]
drows = drows + [(str(785 + 5 * k), str(v)) for k, v in enumerate(tail)]
def arr(name, vals, per=8):
    out = ['const %s: [f32; %d] = [' % (name, len(vals))]
    for k in range(0, len(vals), per):
        out.append('    ' + ' '.join(f32(v) + ',' for v in vals[k:k + per]))
    out.append('];')
    return '\n'.join(out)
x = [float(r[1]) for r in rows]; y = [float(r[2]) for r in rows]; z = [float(r[3]) for r in rows]
dv = [float(r[1]) for r in drows]
print(arr('CIE_X', x)); print(arr('CIE_Y', y)); print(arr('CIE_Z', z)); print(arr('D65_RAW', dv))
# Normalisation, computed the same way as the Rust code: f32 tables, f64 sums, 1 nm, linear interp of D65.
fy = [struct.unpack('f', struct.pack('f', v))[0] for v in y]
fd = [struct.unpack('f', struct.pack('f', v))[0] for v in dv]
yint = sum(fy)
def d65(l):
    t = (l - 300) / 5.0; i = min(int(t), 105); f = t - i
    return fd[i] * (1 - f) + fd[i + 1] * f
lum = sum(d65(360 + k) * fy[k] for k in range(471)) / yint
print('// Y integral', repr(yint), 'D65 raw luminance', repr(lum))
# sRGB matrices from primaries and white point
xy = [(0.64, 0.33), (0.30, 0.60), (0.15, 0.06)]; w = (0.3127, 0.3290)
P = [[p[0] / p[1] for p in xy], [1.0] * 3, [(1 - p[0] - p[1]) / p[1] for p in xy]]
W = [w[0] / w[1], 1.0, (1 - w[0] - w[1]) / w[1]]
def inv(m):
    a,b,c = m[0]; d,e,f = m[1]; g,h,i = m[2]
    det = a*(e*i-f*h) - b*(d*i-f*g) + c*(d*h-e*g)
    return [[(e*i-f*h)/det, (c*h-b*i)/det, (b*f-c*e)/det], [(f*g-d*i)/det, (a*i-c*g)/det, (c*d-a*f)/det], [(d*h-e*g)/det, (b*g-a*h)/det, (a*e-b*d)/det]]
Pi = inv(P)
S = [sum(Pi[r][k] * W[k] for k in range(3)) for r in range(3)]
M = [[P[r][c] * S[c] for c in range(3)] for r in range(3)]
print('// RGB->XYZ', M); print('// XYZ->RGB', inv(M))
