#!/usr/bin/env python3
"""Writes the binary and generated test meshes of tests/mesh_loading.rs (run once; the
outputs are committed). Text files written by hand (OBJ, MTL, ASCII PLY) are not touched."""
import base64, json, os, struct

HERE = os.path.dirname(os.path.abspath(__file__))
BROKEN = os.path.join(HERE, "broken")

CUBE_V = [(x, y, z) for z in (-1, 1) for y in (-1, 1) for x in (-1, 1)]
# Quads, counter-clockwise seen from outside: -z, +z, -y, +y, -x, +x.
CUBE_F = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]


def write(path, data):
    with open(path, "wb") as f:
        f.write(data)


def ply_header(fmt, nv, nf, xyz="float", count="uchar", index="int", name="vertex_indices"):
    h = f"ply\nformat {fmt} 1.0\ncomment lancer test cube\nelement vertex {nv}\n"
    h += "".join(f"property {xyz} {c}\n" for c in "xyz")
    h += f"element face {nf}\nproperty list {count} {index} {name}\nend_header\n"
    return h.encode()


def cube_ply(endian, xyz, count, index, name):
    fx = {"float": "f", "double": "d"}[xyz]
    fc = {"uchar": "B", "ushort": "H"}[count]
    fi = {"int": "i", "uint": "I", "uchar": "B", "short": "h"}[index]
    fmt = "binary_little_endian" if endian == "<" else "binary_big_endian"
    body = b"".join(struct.pack(endian + fx * 3, *v) for v in CUBE_V)
    body += b"".join(struct.pack(endian + fc + fi * 4, 4, *f) for f in CUBE_F)
    return ply_header(fmt, 8, 6, xyz, count, index, name) + body


def gltf_quads(uri_mode, matrix=False):
    """Two primitives (red quad at z=0 with u16 indices, green quad at z=1 without indices)
    under node 0 (translate (10,0,0), scale 2) -> node 1 (translate (0,1,0))."""
    q0 = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
    q1 = [(0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 0, 1), (1, 1, 1), (0, 1, 1)]
    parts, views, accessors = [], [], []

    def add(data, count, ctype, kind, mn=None, mx=None):
        off = sum(len(p) for p in parts)
        parts.append(data + b"\0" * (-len(data) % 4))
        views.append({"buffer": 0, "byteOffset": off, "byteLength": len(data)})
        a = {"bufferView": len(views) - 1, "componentType": ctype, "count": count, "type": kind}
        if mn is not None:
            a["min"], a["max"] = mn, mx
        accessors.append(a)
        return len(accessors) - 1

    def prim(verts, uvs, indices, material):
        pos = add(b"".join(struct.pack("<3f", *v) for v in verts), len(verts), 5126, "VEC3",
                  [min(v[k] for v in verts) for k in range(3)], [max(v[k] for v in verts) for k in range(3)])
        nrm = add(struct.pack("<3f", 0, 0, 1) * len(verts), len(verts), 5126, "VEC3")
        uv = add(b"".join(struct.pack("<2f", *t) for t in uvs), len(verts), 5126, "VEC2")
        p = {"attributes": {"POSITION": pos, "NORMAL": nrm, "TEXCOORD_0": uv}, "material": material}
        if indices is not None:
            p["indices"] = add(struct.pack(f"<{len(indices)}H", *indices), len(indices), 5123, "SCALAR")
        return p

    p0 = prim(q0, [(v[0], v[1]) for v in q0], [0, 1, 2, 0, 2, 3], 0)
    p1 = prim(q1, [(v[0], v[1]) for v in q1], None, 1)
    blob = b"".join(parts)
    node0 = {"children": [1]}
    if matrix:
        node0["matrix"] = [2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 10, 0, 0, 1]
    else:
        node0["translation"], node0["scale"] = [10, 0, 0], [2, 2, 2]
    buffer = {"byteLength": len(blob)}
    if uri_mode == "file":
        buffer["uri"] = "two_quads.bin"
    elif uri_mode == "data":
        buffer["uri"] = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
    doc = {
        "asset": {"version": "2.0", "generator": "lancer make_test_files.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [node0, {"translation": [0, 1, 0], "mesh": 0}],
        "meshes": [{"name": "quads", "primitives": [p0, p1]}],
        "materials": [
            {"name": "red", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.1, 0.1, 1.0]}},
            {"name": "green", "pbrMetallicRoughness": {"baseColorFactor": [0.1, 0.7, 0.2, 1.0]}},
        ],
        "buffers": [buffer],
        "bufferViews": views,
        "accessors": accessors,
    }
    return doc, blob


def glb(doc, blob, json_pad=b" "):
    j = json.dumps(doc, separators=(",", ":")).encode()
    j += json_pad * (-len(j) % 4)
    b = blob + b"\0" * (-len(blob) % 4)
    chunks = struct.pack("<I4s", len(j), b"JSON") + j + struct.pack("<I4s", len(b), b"BIN\0") + b
    return struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks


def triangle_gltf(**edit):
    """One triangle in a data: URI buffer; `edit` overrides parts of the document."""
    verts = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
    nrm = struct.pack("<9f", 0, 0, 1, 0, 0, 1, 0, 0, 1)
    idx = struct.pack("<3H", 0, 1, 2) + b"\0\0"
    blob = verts + nrm + idx
    doc = {
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2}]}],
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                        {"buffer": 0, "byteOffset": 36, "byteLength": 36},
                        {"buffer": 0, "byteOffset": 72, "byteLength": 6}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0, 0, 0], "max": [1, 1, 0]},
                      {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"},
                      {"bufferView": 2, "componentType": 5123, "count": 3, "type": "SCALAR"}],
    }
    for path, value in edit.items():
        target = doc
        keys = path.split(".")
        for k in keys[:-1]:
            target = target[int(k)] if k.isdigit() else target[k]
        last = keys[-1]
        if value is None:
            del target[last]
        else:
            target[int(last) if last.isdigit() else last] = value
    return json.dumps(doc, indent=1).encode() + b"\n"


def main():
    # Good files.
    write(os.path.join(HERE, "cube_le.ply"), cube_ply("<", "float", "uchar", "int", "vertex_indices"))
    write(os.path.join(HERE, "cube_be.ply"), cube_ply(">", "double", "ushort", "uint", "vertex_index"))
    doc, blob = gltf_quads("file")
    write(os.path.join(HERE, "two_quads.gltf"), json.dumps(doc, indent=1).encode() + b"\n")
    write(os.path.join(HERE, "two_quads.bin"), blob)
    doc, blob = gltf_quads("glb")
    write(os.path.join(HERE, "two_quads.glb"), glb(doc, blob))
    doc, _ = gltf_quads("data", matrix=True)
    write(os.path.join(HERE, "two_quads_data_uri.gltf"), json.dumps(doc, indent=1).encode() + b"\n")
    write(os.path.join(HERE, "mirrored.gltf"), triangle_gltf(**{"nodes.0.scale": [-1, 1, 1]}))
    write(os.path.join(HERE, "no_position_bounds.gltf"), triangle_gltf(**{"accessors.0.min": None, "accessors.0.max": None}))

    # Broken files.
    le = cube_ply("<", "float", "uchar", "int", "vertex_indices")
    write(os.path.join(BROKEN, "truncated_binary.ply"), le[: len(ply_header("binary_little_endian", 8, 6)) + 50])
    bad = bytearray(cube_ply("<", "float", "uchar", "int", "vertex_indices"))
    start = len(ply_header("binary_little_endian", 8, 6))
    bad[start + 12 : start + 16] = struct.pack("<f", float("nan"))
    write(os.path.join(BROKEN, "binary_nan.ply"), bytes(bad))
    neg = bytearray(le)
    face0 = start + 8 * 12 + 1
    neg[face0 : face0 + 4] = struct.pack("<i", -1)
    write(os.path.join(BROKEN, "negative_index_binary.ply"), bytes(neg))
    write(os.path.join(BROKEN, "non_utf8_header.ply"),
          b"ply\nformat ascii 1.0\ncomment caf\xe9 \xff\xfe\nelement vertex 3\nproperty float x\n"
          b"property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
          b"end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    write(os.path.join(BROKEN, "obj_non_utf8.obj"), b"v 0 0 0\nv 1 0 0\nv 0 1 0\ng caf\xe9\nf 1 2 3\n")
    doc, blob = gltf_quads("glb")
    g = glb(doc, blob)
    write(os.path.join(BROKEN, "glb_bad_magic.glb"), b"glTX" + g[4:])
    trunc = bytearray(g[:-20])
    trunc[8:12] = struct.pack("<I", len(trunc))  # header length consistent, BIN chunk too short
    write(os.path.join(BROKEN, "glb_truncated_chunk.glb"), bytes(trunc))
    write(os.path.join(BROKEN, "glb_truncated_header.glb"), g[:7])
    j = json.dumps(doc).encode()
    write(os.path.join(BROKEN, "glb_huge_length.glb"), struct.pack("<4sII", b"glTF", 2, 0xFFFFFFF0) + j)
    write(os.path.join(BROKEN, "glb_version_1.glb"), struct.pack("<4sII", b"glTF", 1, 12))
    write(os.path.join(BROKEN, "gltf_missing_buffer.gltf"),
          triangle_gltf(**{"buffers.0.uri": "missing.bin"}))
    write(os.path.join(BROKEN, "gltf_accessor_out_of_bounds.gltf"), triangle_gltf(**{"accessors.1.count": 300}))
    write(os.path.join(BROKEN, "gltf_position_accessor_missing.gltf"),
          triangle_gltf(**{"meshes.0.primitives.0.attributes": {"POSITION": 7}}))
    write(os.path.join(BROKEN, "gltf_node_cycle.gltf"),
          triangle_gltf(nodes=[{"children": [1]}, {"children": [0], "mesh": 0}]))
    write(os.path.join(BROKEN, "gltf_index_out_of_range.gltf"),
          triangle_gltf(**{"accessors.2.count": 3, "bufferViews.2.byteLength": 6,
                           "buffers.0.uri": "data:application/octet-stream;base64,"
                           + base64.b64encode(struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) * 2
                                              + struct.pack("<3H", 0, 1, 9) + b"\0\0").decode()}))
    write(os.path.join(BROKEN, "gltf_position_type.gltf"), triangle_gltf(**{"accessors.0.componentType": 5121}))
    write(os.path.join(BROKEN, "gltf_view_outside_buffer.gltf"), triangle_gltf(**{"bufferViews.2.byteOffset": 4000}))
    write(os.path.join(BROKEN, "gltf_stride_too_small.gltf"), triangle_gltf(**{"bufferViews.0.byteStride": 4}))
    write(os.path.join(BROKEN, "gltf_bad_base64.gltf"),
          triangle_gltf(**{"buffers.0.uri": "data:application/octet-stream;base64,@@@@"}))
    write(os.path.join(BROKEN, "gltf_http_buffer.gltf"),
          triangle_gltf(**{"buffers.0.uri": "https://example.com/mesh.bin"}))
    write(os.path.join(BROKEN, "gltf_invalid_json.gltf"), triangle_gltf()[:200])
    write(os.path.join(BROKEN, "gltf_invalid_mode.gltf"), triangle_gltf(**{"meshes.0.primitives.0.mode": 9}))
    write(os.path.join(BROKEN, "gltf_view_index_missing.gltf"), triangle_gltf(**{"accessors.1.bufferView": 5}))


if __name__ == "__main__":
    main()
