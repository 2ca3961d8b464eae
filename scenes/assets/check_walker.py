#!/usr/bin/env python3
"""Checks walker.gltf from the file alone (pure Python 3 standard library):

    python3 scenes/assets/check_walker.py [scenes/assets/walker.gltf]

It decodes the embedded buffer itself rather than trusting make_walker.py's data, and checks the
layout (views in bounds and 4-byte aligned, accessors inside their views, min/max equal to the
data), the mesh (triangle count, unit normals, weights summing to 1, every part closed and outward
wound), the skeleton (inverse bind matrices times rest globals = identity), the clip, and a
linear-blend skinning of the mesh at t = 0.5 s. Exits non-zero, naming what failed, on any failure.
"""

import base64
import json
import math
import os
import struct
import sys

REQUIRED_JOINTS = ["hips", "spine", "thigh_l", "shin_l", "thigh_r", "shin_r", "arm_l", "arm_r"]
COMPONENT = {5120: ("b", 1), 5121: ("B", 1), 5122: ("h", 2), 5123: ("H", 2), 5125: ("I", 4),
             5126: ("f", 4)}
WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
MAX_FILE_BYTES = 1_500_000


class CheckFailed(Exception):
    pass


def require(cond, message):
    if not cond:
        raise CheckFailed(message)


# --- 4x4 matrices, row-major nested lists ---------------------------------------------------------
def mat_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def mat_identity():
    return [[1.0 if i == j else 0.0 for j in range(4)] for i in range(4)]


def mat_from_column_major(m):
    return [[m[c * 4 + r] for c in range(4)] for r in range(4)]


def mat_trs(t, q, s):
    x, y, z, w = q
    r = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
         [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
         [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    return [[r[0][0] * s[0], r[0][1] * s[1], r[0][2] * s[2], t[0]],
            [r[1][0] * s[0], r[1][1] * s[1], r[1][2] * s[2], t[1]],
            [r[2][0] * s[0], r[2][1] * s[1], r[2][2] * s[2], t[2]],
            [0.0, 0.0, 0.0, 1.0]]


def transform_point(m, p):
    return [m[i][0] * p[0] + m[i][1] * p[1] + m[i][2] * p[2] + m[i][3] for i in range(3)]


def slerp(a, b, u):
    d = sum(x * y for x, y in zip(a, b))
    if d < 0.0:  # shortest arc
        b, d = [-x for x in b], -d
    if d > 0.9995:
        r = [x + u * (y - x) for x, y in zip(a, b)]
    else:
        th = math.acos(d)
        sa, sb = math.sin((1 - u) * th) / math.sin(th), math.sin(u * th) / math.sin(th)
        r = [sa * x + sb * y for x, y in zip(a, b)]
    n = math.sqrt(sum(x * x for x in r))
    return [x / n for x in r]


# --- reading the file -----------------------------------------------------------------------------
class Gltf:
    def __init__(self, path):
        with open(path, "r", encoding="utf-8") as f:
            self.doc = json.load(f)
        require(self.doc.get("asset", {}).get("version") == "2.0", f"{path}: asset.version != 2.0")
        bufs = self.doc["buffers"]
        require(len(bufs) == 1, f"{path}: expected one buffer, found {len(bufs)}")
        prefix = "data:application/octet-stream;base64,"
        uri = bufs[0].get("uri", "")
        require(uri.startswith(prefix), f"{path}: buffer 0 is not an embedded base64 data URI")
        self.data = base64.b64decode(uri[len(prefix):], validate=True)
        require(len(self.data) == bufs[0]["byteLength"],
                f"{path}: buffer 0 byteLength {bufs[0]['byteLength']} != decoded {len(self.data)}")
        self.path = path

    def check_layout(self):
        for i, v in enumerate(self.doc["bufferViews"]):
            off, n = v.get("byteOffset", 0), v["byteLength"]
            require(off % 4 == 0, f"bufferView {i}: byteOffset {off} not 4-byte aligned")
            require(n > 0 and off + n <= len(self.data),
                    f"bufferView {i}: [{off}, {off + n}) outside the {len(self.data)}-byte buffer")
        for i, a in enumerate(self.doc["accessors"]):
            fmt, size = COMPONENT[a["componentType"]]
            elem = size * WIDTH[a["type"]]
            v = self.doc["bufferViews"][a["bufferView"]]
            stride = v.get("byteStride", elem)
            off = a.get("byteOffset", 0)
            require(off % size == 0, f"accessor {i}: byteOffset {off} not a multiple of {size}")
            end = off + (a["count"] - 1) * stride + elem
            require(end <= v["byteLength"],
                    f"accessor {i}: needs {end} bytes, bufferView {a['bufferView']} has "
                    f"{v['byteLength']}")

    def read(self, index):
        """Accessor `index` as a list of tuples (of floats or ints)."""
        a = self.doc["accessors"][index]
        fmt, size = COMPONENT[a["componentType"]]
        w = WIDTH[a["type"]]
        v = self.doc["bufferViews"][a["bufferView"]]
        stride = v.get("byteStride", size * w)
        base = v.get("byteOffset", 0) + a.get("byteOffset", 0)
        return [struct.unpack_from("<%d%s" % (w, fmt), self.data, base + k * stride)
                for k in range(a["count"])]

    def check_bounds(self, index, what):
        a = self.doc["accessors"][index]
        require("min" in a and "max" in a, f"accessor {index} ({what}): min/max missing")
        rows = self.read(index)
        w = WIDTH[a["type"]]
        lo = [min(r[i] for r in rows) for i in range(w)]
        hi = [max(r[i] for r in rows) for i in range(w)]
        require(list(a["min"]) == lo and list(a["max"]) == hi,
                f"accessor {index} ({what}): min/max {a['min']}/{a['max']} != data {lo}/{hi}")


# --- the checks -----------------------------------------------------------------------------------
def closed_components(tris, n_verts):
    """Splits the triangles into connected parts; each must be a closed, consistently wound
    surface (every directed edge exactly once, so every edge in exactly two triangles) with
    positive signed volume (outward normals). Returns the triangle lists of the parts."""
    parent = list(range(n_verts))

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for a, b, c in tris:
        ra, rb, rc = find(a), find(b), find(c)
        parent[rb] = ra
        parent[find(rc)] = ra
    parts = {}
    for t in tris:
        parts.setdefault(find(t[0]), []).append(t)
    return list(parts.values())


def check_closed(i, part, pos):
    directed = {}
    undirected = {}
    for a, b, c in part:
        require(len({a, b, c}) == 3, f"part {i}: degenerate triangle {(a, b, c)}")
        for e in ((a, b), (b, c), (c, a)):
            directed[e] = directed.get(e, 0) + 1
            k = (min(e), max(e))
            undirected[k] = undirected.get(k, 0) + 1
    bad = [e for e, n in undirected.items() if n != 2]
    require(not bad, f"part {i}: {len(bad)} edges not used by exactly two triangles, e.g. {bad[0]}"
            if bad else "")
    bad = [e for e, n in directed.items() if n != 1]
    require(not bad, f"part {i}: inconsistent winding at {len(bad)} edges" if bad else "")
    vol = 0.0
    for a, b, c in part:
        p, q, r = pos[a], pos[b], pos[c]
        vol += (p[0] * (q[1] * r[2] - q[2] * r[1]) - p[1] * (q[0] * r[2] - q[2] * r[0])
                + p[2] * (q[0] * r[1] - q[1] * r[0])) / 6.0
    require(vol > 0.0, f"part {i}: signed volume {vol} <= 0 (inward-facing triangles)")
    return vol


class Rig:
    """The node hierarchy with the animation applied at time t (or the rest pose)."""

    def __init__(self, g, anim):
        self.nodes = g.doc["nodes"]
        self.parent = {}
        for i, n in enumerate(self.nodes):
            for c in n.get("children", []):
                require(c not in self.parent, f"node {c} has two parents")
                self.parent[c] = i
        self.tracks = {}  # (node, path) -> (times, values, interpolation)
        for ch in anim["channels"]:
            s = anim["samplers"][ch["sampler"]]
            key = (ch["target"]["node"], ch["target"]["path"])
            self.tracks[key] = ([r[0] for r in g.read(s["input"])],
                                [list(r) for r in g.read(s["output"])],
                                s.get("interpolation", "LINEAR"))

    def sample(self, node, path, t):
        times, vals, interp = self.tracks[(node, path)]
        require(interp == "LINEAR", f"node {node} {path}: interpolation {interp}, expected LINEAR")
        if t <= times[0]:
            return vals[0]
        if t >= times[-1]:
            return vals[-1]
        k = max(i for i in range(len(times) - 1) if times[i] <= t)
        u = (t - times[k]) / (times[k + 1] - times[k])
        if path == "rotation":
            return slerp(vals[k], vals[k + 1], u)
        return [x + u * (y - x) for x, y in zip(vals[k], vals[k + 1])]

    def local(self, i, t):
        n = self.nodes[i]
        if "matrix" in n:
            return mat_from_column_major(n["matrix"])
        trs = {"translation": n.get("translation", [0.0, 0.0, 0.0]),
               "rotation": n.get("rotation", [0.0, 0.0, 0.0, 1.0]),
               "scale": n.get("scale", [1.0, 1.0, 1.0])}
        if t is not None:
            for path in trs:
                if (i, path) in self.tracks:
                    trs[path] = self.sample(i, path, t)
        return mat_trs(trs["translation"], trs["rotation"], trs["scale"])

    def globals(self, t):
        out = {}

        def g(i):
            if i not in out:
                m = self.local(i, t)
                out[i] = m if i not in self.parent else mat_mul(g(self.parent[i]), m)
            return out[i]

        for i in range(len(self.nodes)):
            g(i)
        return out


def skin_vertices(rig, t, joints_nodes, ibms, pos, jnt, wgt):
    gm = rig.globals(t)
    skin_mats = [mat_mul(gm[n], ibm) for n, ibm in zip(joints_nodes, ibms)]
    out = []
    for p, js, ws in zip(pos, jnt, wgt):
        acc = [0.0, 0.0, 0.0]
        for j, w in zip(js, ws):
            if w != 0.0:
                q = transform_point(skin_mats[j], p)
                acc = [acc[0] + w * q[0], acc[1] + w * q[1], acc[2] + w * q[2]]
        out.append(acc)
    return out


def bbox(points):
    lo = [min(p[i] for p in points) for i in range(3)]
    hi = [max(p[i] for p in points) for i in range(3)]
    return lo, hi


def quat_z_angle_deg(q):
    require(abs(q[0]) < 1e-7 and abs(q[1]) < 1e-7, f"rotation {q} is not about z")
    return math.degrees(2.0 * math.atan2(q[2], q[3]))


def check(path):
    try:
        facts = run_checks(path)
    except CheckFailed as e:
        print(f"check_walker: FAILED: {path}: {e}")
        return 1
    for k, v in facts:
        print(f"  {k}: {v}")
    print(f"check_walker: {path}: all checks passed")
    return 0


def run_checks(path):
    facts = []
    size = os.path.getsize(path)
    require(size < MAX_FILE_BYTES, f"file is {size} bytes, over {MAX_FILE_BYTES}")
    g = Gltf(path)
    g.check_layout()
    doc = g.doc
    names = [n.get("name") for n in doc["nodes"]]

    # Node structure: Walker is the scene root, above Body and the hips joint.
    scene = doc["scenes"][doc.get("scene", 0)]
    require("Walker" in names, "no node named Walker")
    walker = names.index("Walker")
    require(scene["nodes"] == [walker], f"scene roots {scene['nodes']}, expected [Walker]")
    body = names.index("Body")
    hips = names.index("hips")
    require(body in doc["nodes"][walker]["children"] and hips in doc["nodes"][walker]["children"],
            "Walker must be the parent of Body and hips")
    bnode = doc["nodes"][body]
    require(not any(k in bnode for k in ("translation", "rotation", "scale", "matrix")),
            "Body has a transform")
    require(bnode.get("skin") == 0 and "mesh" in bnode, "Body must carry the mesh and skin 0")

    # Skin.
    skin = doc["skins"][0]
    joints_nodes = skin["joints"]
    joint_names = [names[n] for n in joints_nodes]
    require(set(REQUIRED_JOINTS) <= set(joint_names), f"joints {joint_names} miss some of "
            f"{REQUIRED_JOINTS}")
    require(skin.get("skeleton") == hips, "skin.skeleton is not the hips joint")
    facts.append(("joints (skin order)", ", ".join(joint_names)))

    # Mesh.
    prim = doc["meshes"][bnode["mesh"]]["primitives"][0]
    require(prim.get("mode", 4) == 4, "primitive mode is not TRIANGLES")
    attrs = prim["attributes"]
    a_idx = doc["accessors"][prim["indices"]]
    require(a_idx["componentType"] in (5123, 5125) and a_idx["type"] == "SCALAR",
            "indices must be UNSIGNED_SHORT or UNSIGNED_INT scalars")
    a_j = doc["accessors"][attrs["JOINTS_0"]]
    require(a_j["componentType"] in (5121, 5123) and a_j["type"] == "VEC4",
            "JOINTS_0 must be UNSIGNED_BYTE/SHORT VEC4")
    for key in ("POSITION", "NORMAL", "WEIGHTS_0"):
        a = doc["accessors"][attrs[key]]
        require(a["componentType"] == 5126, f"{key} is not float")
    g.check_bounds(attrs["POSITION"], "POSITION")
    pos = [list(p) for p in g.read(attrs["POSITION"])]
    nrm = g.read(attrs["NORMAL"])
    jnt = g.read(attrs["JOINTS_0"])
    wgt = g.read(attrs["WEIGHTS_0"])
    idx = [r[0] for r in g.read(prim["indices"])]
    nv = len(pos)
    require(len(nrm) == nv and len(jnt) == nv and len(wgt) == nv, "attribute counts differ")
    require(len(idx) % 3 == 0 and all(0 <= i < nv for i in idx), "bad index data")
    tris = [tuple(idx[k:k + 3]) for k in range(0, len(idx), 3)]
    require(6000 <= len(tris) <= 12000, f"{len(tris)} triangles, expected 6k-12k")
    facts.append(("vertices", nv))
    facts.append(("triangles", len(tris)))
    facts.append(("file size (bytes)", size))

    worst_w = max(abs(sum(w) - 1.0) for w in wgt)
    require(worst_w <= 1e-6, f"a vertex's weights sum to 1 +- {worst_w}")
    require(all(x >= 0.0 for w in wgt for x in w), "negative weight")
    require(all(j < len(joints_nodes) for js in jnt for j in js), "joint index out of range")
    blended = sum(1 for w in wgt if sum(1 for x in w if x > 0.0) == 2)
    require(all(sum(1 for x in w if x > 0.0) <= 2 for w in wgt), "a vertex has > 2 bones")
    require(blended > 0, "no vertex blends two bones")
    for j in ("hips", "thigh_l", "shin_l", "thigh_r", "shin_r", "spine", "arm_l", "arm_r"):
        ji = joint_names.index(j)
        require(any(ji in js[:2] and 0.0 < w[js.index(ji)] < 1.0 for js, w in zip(jnt, wgt)),
                f"no vertex blends joint {j} with another")
    worst_n = max(abs(math.sqrt(sum(x * x for x in n)) - 1.0) for n in nrm)
    require(worst_n < 1e-5, f"normals not unit length (off by {worst_n})")
    facts.append(("max |sum(weights) - 1|", f"{worst_w:.2e}"))
    facts.append(("vertices blending two bones", blended))

    parts = closed_components(tris, nv)
    vols = [check_closed(i, p, pos) for i, p in enumerate(parts)]
    require(len(parts) >= 8, f"{len(parts)} closed parts, expected at least 8")
    facts.append(("closed parts", f"{len(parts)} (volumes {', '.join('%.2e' % v for v in vols)}"
                  " m^3)"))

    lo, hi = bbox(pos)
    facts.append(("rest bbox (m)", f"{[round(x, 4) for x in lo]} .. {[round(x, 4) for x in hi]}"))
    require(abs(lo[1]) < 1e-6, f"feet at y = {lo[1]}, expected 0")
    require(0.75 <= hi[1] <= 0.85, f"height {hi[1]} m, expected about 0.8")

    # Inverse bind matrices against the rest globals (no animation).
    anims = [a for a in doc["animations"] if a.get("name") == "Walk"]
    require(len(anims) == 1, "no animation named Walk")
    anim = anims[0]
    rig = Rig(g, anim)
    rest = rig.globals(None)
    a_ibm = doc["accessors"][skin["inverseBindMatrices"]]
    require(a_ibm["type"] == "MAT4" and a_ibm["componentType"] == 5126 and
            a_ibm["count"] == len(joints_nodes), "inverseBindMatrices must be float MAT4 per joint")
    ibms = [mat_from_column_major(m) for m in g.read(skin["inverseBindMatrices"])]
    worst_i = 0.0
    for n, ibm in zip(joints_nodes, ibms):
        prod = mat_mul(rest[n], ibm)
        worst_i = max(worst_i, max(abs(prod[r][c] - (1.0 if r == c else 0.0))
                                   for r in range(4) for c in range(4)))
    require(worst_i <= 1e-6, f"inverse bind x rest global differs from identity by {worst_i}")
    facts.append(("max |IBM * rest global - I|", f"{worst_i:.2e}"))
    rest_skinned = skin_vertices(rig, None, joints_nodes, ibms, pos, jnt, wgt)
    worst_r = max(abs(a - b) for p, q in zip(pos, rest_skinned) for a, b in zip(p, q))
    require(worst_r <= 1e-6, f"rest-pose skinning moves a vertex by {worst_r} m")

    # The clip.
    times = None
    for s in anim["samplers"]:
        g.check_bounds(s["input"], "animation input")
        require(s.get("interpolation") == "LINEAR", "sampler is not LINEAR")
        t = [r[0] for r in g.read(s["input"])]
        times = t if times is None else times
        require(t == times, "samplers use different key times")
    require(times[0] == 0.0 and abs(times[-1] - 4.0) < 1e-6, f"clip spans {times[0]}..{times[-1]}")
    require(all(abs((b - a) - 1 / 24) < 1e-6 for a, b in zip(times, times[1:])),
            "keys are not every 1/24 s")
    facts.append(("clip", f"Walk, {times[-1]:.3f} s, {len(times)} keys every 1/24 s, LINEAR"))
    targets = {(names[n], p) for n, p in rig.tracks}
    require(("Walker", "translation") in targets, "no translation channel on Walker")
    for j in ("thigh_l", "shin_l", "thigh_r", "shin_r", "arm_l", "arm_r"):
        require((j, "rotation") in targets, f"no rotation channel on {j}")
    ranges = {}
    for (n, p), (_, vals, _) in rig.tracks.items():
        if p == "rotation":
            worst_q = max(abs(math.sqrt(sum(x * x for x in q)) - 1.0) for q in vals)
            require(worst_q < 1e-6, f"{names[n]}: quaternions off unit length by {worst_q}")
            ang = [quat_z_angle_deg(q) for q in vals]
            ranges[names[n]] = (min(ang), max(ang))
    for j in ("thigh_l", "thigh_r"):
        require(abs(ranges[j][0] + 30) < 0.5 and abs(ranges[j][1] - 30) < 0.5,
                f"{j} swings {ranges[j]}, expected +-30 deg")
    for j in ("shin_l", "shin_r"):
        require(abs(ranges[j][0] + 50) < 0.5 and abs(ranges[j][1]) < 0.5,
                f"{j} bends {ranges[j]}, expected 0..50 deg (negative about z)")
    for j in ("arm_l", "arm_r"):
        require(abs(ranges[j][0] + 25) < 0.5 and abs(ranges[j][1] - 25) < 0.5,
                f"{j} swings {ranges[j]}, expected +-25 deg")
    facts.append(("joint angle ranges about z (deg)",
                  ", ".join(f"{k} {v[0]:.1f}..{v[1]:.1f}" for k, v in sorted(ranges.items()))))
    if ("hips", "translation") in targets:
        hy = [v[1] for v in rig.tracks[(hips, "translation")][1]]
        bob = max(hy) - min(hy)
        require(0.01 <= bob <= 0.02, f"hips bob {bob} m, expected 1-2 cm")
        facts.append(("hips bob (m)", f"{bob:.4f}"))
    for tt, x in ((0.5, 0.175), (4.0, 1.4)):
        wx = rig.sample(walker, "translation", tt)[0]
        require(abs(wx - x) < 1e-6, f"Walker x at {tt} s is {wx}, expected {x}")
    require(rig.sample(walker, "translation", 0.0) == [0.0, 0.0, 0.0], "Walker does not start at 0")

    # Linear-blend skinning at t = 0 and t = 0.5 s (half a cycle: mirror poses, same x extent).
    p0 = skin_vertices(rig, 0.0, joints_nodes, ibms, pos, jnt, wgt)
    p5 = skin_vertices(rig, 0.5, joints_nodes, ibms, pos, jnt, wgt)
    require(all(math.isfinite(x) for p in p5 for x in p), "non-finite skinned vertex at 0.5 s")
    lo0, hi0 = bbox(p0)
    lo5, hi5 = bbox(p5)
    size5 = [hi5[i] - lo5[i] for i in range(3)]
    shift = 0.5 * (lo5[0] + hi5[0]) - 0.5 * (lo0[0] + hi0[0])
    facts.append(("skinned bbox at 0.5 s (m)",
                  f"{[round(x, 4) for x in lo5]} .. {[round(x, 4) for x in hi5]}"))
    facts.append(("bbox centre x shift 0 -> 0.5 s (m)", f"{shift:.5f}"))
    require(0.72 <= size5[1] <= 0.85, f"posed height {size5[1]} m at 0.5 s")
    require(0.1 <= size5[0] <= 0.4 and 0.2 <= size5[2] <= 0.35, f"posed size {size5} at 0.5 s")
    require(-0.01 <= lo5[1] <= 0.02, f"posed feet at y = {lo5[1]} at 0.5 s")
    require(abs(shift - 0.175) < 0.005, f"bbox moved {shift} m in x by 0.5 s, expected 0.175")
    return facts


if __name__ == "__main__":
    here = os.path.dirname(os.path.abspath(__file__))
    sys.exit(check(sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "walker.gltf")))
