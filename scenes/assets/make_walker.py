#!/usr/bin/env python3
"""Writes walker.gltf: a small skinned humanoid (0.8 m, feet at y = 0, Y up, facing +x) with an
8-joint skeleton and a 4 s "Walk" clip, for the character scene of issue 7.

Pure Python 3 standard library, so the asset can be regenerated anywhere:
    python3 scenes/assets/make_walker.py          # writes walker.gltf beside this script, checks it
    python3 scenes/assets/make_walker.py OUT.gltf

The figure is built from eight capped tubes (torso, head, two thighs, two shins, two arms). Each is
its own closed surface; they overlap at the joints, which is what a mesh-to-SDF voxelizer wants (the
union is solid) and what keeps the skin free of cracks when a knee bends. Units are metres and
seconds throughout.
"""

import base64
import json
import math
import os
import struct
import sys

# --- figure dimensions (metres) ------------------------------------------------------------------
# Facing +x with +y up puts the figure's right side at +z (right = forward x up) and its left at -z.
HIP_Y = 0.40            # hips joint height at rest
SPINE_UP = 0.04         # spine joint above the hips
LEG_Z = 0.05            # half the distance between the legs
THIGH_DROP = 0.02       # hip (thigh) joint below the hips joint
THIGH_LEN = 0.18        # hip to knee
SHOULDER_UP = 0.15      # shoulder above the spine joint
SHOULDER_Z = 0.115      # half the distance between the shoulders

SEGMENTS = 24           # vertices around every tube
CAP_RINGS = 6           # rings in each end cap, the one at the cap's equator included

# --- walk cycle -----------------------------------------------------------------------------------
CLIP_NAME = "Walk"
CLIP_SECONDS = 4.0
KEYS_PER_SECOND = 24    # Blender's default rate: one key on every scene frame at 24 fps
STRIDE_PERIOD = 1.0     # seconds for one full cycle (left step and right step)
WALK_SPEED = 0.35       # m/s along +x, on the root node "Walker"
THIGH_SWING_DEG = 30.0
KNEE_BEND_DEG = 50.0
ARM_SWING_DEG = 25.0
HIP_BOB = 0.015         # peak-to-peak drop of the hips (m), twice per cycle

JOINT_NAMES = ["hips", "spine", "thigh_l", "shin_l", "thigh_r", "shin_r", "arm_l", "arm_r"]
J = {name: i for i, name in enumerate(JOINT_NAMES)}

# glTF enums
FLOAT, UNSIGNED_BYTE, UNSIGNED_SHORT = 5126, 5121, 5123
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963
TRIANGLES = 4


# --- small vector helpers -------------------------------------------------------------------------
def sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def add(a, b):
    return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]


def scale(a, s):
    return [a[0] * s, a[1] * s, a[2] * s]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def normalize(a):
    n = math.sqrt(dot(a, a))
    return [a[0] / n, a[1] / n, a[2] / n]


def f32(x):
    """Rounds to the float32 the file will hold, so min/max and checks see the stored values."""
    return struct.unpack("<f", struct.pack("<f", x))[0]


def smoothstep(e0, e1, x):
    t = min(1.0, max(0.0, (x - e0) / (e1 - e0)))
    return t * t * (3.0 - 2.0 * t)


# --- the skeleton ---------------------------------------------------------------------------------
def rest_translations():
    """Each joint's translation relative to its parent; rest rotations are identity."""
    return {
        "hips": [0.0, HIP_Y, 0.0],
        "spine": [0.0, SPINE_UP, 0.0],
        "thigh_l": [0.0, -THIGH_DROP, -LEG_Z],
        "shin_l": [0.0, -THIGH_LEN, 0.0],
        "thigh_r": [0.0, -THIGH_DROP, LEG_Z],
        "shin_r": [0.0, -THIGH_LEN, 0.0],
        "arm_l": [0.0, SHOULDER_UP, -SHOULDER_Z],
        "arm_r": [0.0, SHOULDER_UP, SHOULDER_Z],
    }


PARENT = {"hips": None, "spine": "hips", "thigh_l": "hips", "shin_l": "thigh_l",
          "thigh_r": "hips", "shin_r": "thigh_r", "arm_l": "spine", "arm_r": "spine"}


def rest_global_positions():
    """World position of every joint at rest (the root node "Walker" is at the origin then)."""
    local = rest_translations()
    out = {}
    for name in JOINT_NAMES:  # parents come first in JOINT_NAMES
        p = PARENT[name]
        out[name] = local[name] if p is None else add(out[p], local[name])
    return out


# --- the mesh -------------------------------------------------------------------------------------
class Part:
    """A tube from `start` to `end` with elliptical cross-sections and end caps.

    Radii are (r_a, r_b) along the two directions perpendicular to the axis, at the start and at the
    end (linearly tapered between); each cap is a half-ellipsoid whose axial length is `cap_start`
    / `cap_end`. Skin weights are a function of the signed distance h along the axis from `start`:
    `primary` everywhere, blended smoothly into `start_bone` around h = start_blend[0] (width
    start_blend[1]) and into `end_bone` around h = end_blend[0].
    """

    def __init__(self, name, start, end, r_start, r_end, cap_start, cap_end, primary,
                 start_bone=None, start_blend=None, end_bone=None, end_blend=None, cyl_rings=9):
        self.name = name
        self.start, self.end = start, end
        self.r_start, self.r_end = r_start, r_end
        self.cap_start, self.cap_end = cap_start, cap_end
        self.primary = primary
        self.start_bone, self.start_blend = start_bone, start_blend
        self.end_bone, self.end_blend = end_bone, end_blend
        self.cyl_rings = cyl_rings


def build_parts():
    g = rest_global_positions()
    hip_l, knee_l = g["thigh_l"], g["shin_l"]
    hip_r, knee_r = g["thigh_r"], g["shin_r"]
    sh_l, sh_r = g["arm_l"], g["arm_r"]
    shin_r0, shin_r1 = 0.037, 0.035
    arm_r0, arm_r1 = 0.032, 0.028
    return [
        # Torso: wider across (z) than deep (x); from just below the hips to the neck.
        Part("torso", [0.0, 0.40, 0.0], [0.0, 0.60, 0.0], (0.055, 0.09), (0.05, 0.085),
             0.05, 0.045, J["spine"], start_bone=J["hips"],
             start_blend=(g["spine"][1] - 0.40, 0.04), cyl_rings=12),
        # Head: rides rigidly on the spine; the top of the skull is the figure's top, y = 0.80.
        Part("head", [0.0, 0.695, 0.0], [0.0, 0.725, 0.0], (0.07, 0.065), (0.07, 0.065),
             0.075, 0.075, J["spine"], cyl_rings=3),
        # Thighs: hips/thigh blend at the hip joint, thigh/shin blend at the knee.
        Part("thigh_l", hip_l, knee_l, (0.045, 0.045), (0.038, 0.038), 0.045, 0.038,
             J["thigh_l"], start_bone=J["hips"], start_blend=(0.0, 0.04),
             end_bone=J["shin_l"], end_blend=(THIGH_LEN, 0.03), cyl_rings=12),
        Part("thigh_r", hip_r, knee_r, (0.045, 0.045), (0.038, 0.038), 0.045, 0.038,
             J["thigh_r"], start_bone=J["hips"], start_blend=(0.0, 0.04),
             end_bone=J["shin_r"], end_blend=(THIGH_LEN, 0.03), cyl_rings=12),
        # Shins: from the knee down to the sole; the bottom cap touches y = 0.
        Part("shin_l", knee_l, [knee_l[0], shin_r1, knee_l[2]], (shin_r0, shin_r0),
             (shin_r1, shin_r1), shin_r0, shin_r1, J["shin_l"], start_bone=J["thigh_l"],
             start_blend=(0.0, 0.03), cyl_rings=12),
        Part("shin_r", knee_r, [knee_r[0], shin_r1, knee_r[2]], (shin_r0, shin_r0),
             (shin_r1, shin_r1), shin_r0, shin_r1, J["shin_r"], start_bone=J["thigh_r"],
             start_blend=(0.0, 0.03), cyl_rings=12),
        # Arms: hang from the shoulders, overlapping the torso's sides; spine/arm blend at the
        # shoulder.
        Part("arm_l", sh_l, [sh_l[0], 0.36, sh_l[2]], (arm_r0, arm_r0), (arm_r1, arm_r1),
             arm_r0, arm_r1, J["arm_l"], start_bone=J["spine"], start_blend=(0.0, 0.04),
             cyl_rings=12),
        Part("arm_r", sh_r, [sh_r[0], 0.36, sh_r[2]], (arm_r0, arm_r0), (arm_r1, arm_r1),
             arm_r0, arm_r1, J["arm_r"], start_bone=J["spine"], start_blend=(0.0, 0.04),
             cyl_rings=12),
    ]


def tube_frame(axis):
    """Two unit vectors perpendicular to `axis`: `a` stays in the x-y plane when it can, so the
    first radius of a vertical tube runs along x (depth) and the second along z (width)."""
    ref = [0.0, 0.0, 1.0] if abs(axis[2]) < 0.9 else [1.0, 0.0, 0.0]
    b = normalize(sub(ref, scale(axis, dot(ref, axis))))
    a = normalize(cross(b, axis))
    return a, b


def part_profile(part, length):
    """(h, ra, rb) for each ring from the start pole to the end pole, poles excluded."""
    rings = []
    for k in range(1, CAP_RINGS + 1):  # start cap, towards its equator at h = 0
        alpha = 0.5 * math.pi * k / CAP_RINGS
        s = math.sin(alpha)
        rings.append((-part.cap_start * math.cos(alpha), part.r_start[0] * s, part.r_start[1] * s))
    for j in range(1, part.cyl_rings):  # the tapered cylinder's inner rings
        t = j / part.cyl_rings
        rings.append((length * t, part.r_start[0] + t * (part.r_end[0] - part.r_start[0]),
                      part.r_start[1] + t * (part.r_end[1] - part.r_start[1])))
    for k in range(CAP_RINGS, 0, -1):  # end cap, from its equator at h = length to the pole
        alpha = 0.5 * math.pi * k / CAP_RINGS
        s = math.sin(alpha)
        rings.append((length + part.cap_end * math.cos(alpha), part.r_end[0] * s,
                      part.r_end[1] * s))
    return rings


def part_weights(part, h):
    """Up to two (joint, weight) pairs for a vertex at axial distance h from the part's start."""
    w_start = w_end = 0.0
    if part.start_bone is not None:
        c, width = part.start_blend
        w_start = 1.0 - smoothstep(c - width, c + width, h)
    if part.end_bone is not None:
        c, width = part.end_blend
        w_end = smoothstep(c - width, c + width, h)
    assert w_start == 0.0 or w_end == 0.0, f"{part.name}: blend zones overlap"
    if w_start > 0.0:
        return [(part.start_bone, w_start), (part.primary, 1.0 - w_start)]
    if w_end > 0.0:
        return [(part.end_bone, w_end), (part.primary, 1.0 - w_end)]
    return [(part.primary, 1.0)]


def build_mesh(parts):
    """Positions, normals, joints, weights (per vertex) and triangles for all parts, vertices shared
    within a part (around the seam too) so that each part is one closed, outward-wound surface."""
    pos, nrm, jnt, wgt, tris = [], [], [], [], []
    for part in parts:
        axis_vec = sub(part.end, part.start)
        length = math.sqrt(dot(axis_vec, axis_vec))
        axis = normalize(axis_vec)
        fa, fb = tube_frame(axis)
        base = len(pos)
        rings = part_profile(part, length)
        hs = [-part.cap_start] + [r[0] for r in rings] + [length + part.cap_end]

        local = [add(part.start, scale(axis, -part.cap_start))]  # start pole
        for h, ra, rb in rings:
            c = add(part.start, scale(axis, h))
            for s in range(SEGMENTS):
                phi = 2.0 * math.pi * s / SEGMENTS
                radial = add(scale(fa, ra * math.cos(phi)), scale(fb, rb * math.sin(phi)))
                local.append(add(c, radial))
        local.append(add(part.start, scale(axis, length + part.cap_end)))  # end pole
        n_rings = len(rings)
        last = 1 + n_rings * SEGMENTS

        def ring_vertex(r, s):
            return 1 + r * SEGMENTS + (s % SEGMENTS)

        part_tris = []
        # Winding: (a x b) points along +axis, so going round with phi, then stepping along
        # +axis, gives outward normals for counter-clockwise triangles (glTF's front face).
        for s in range(SEGMENTS):
            part_tris.append((0, ring_vertex(0, s + 1), ring_vertex(0, s)))
        for r in range(n_rings - 1):
            for s in range(SEGMENTS):
                v00, v01 = ring_vertex(r, s), ring_vertex(r, s + 1)
                v10, v11 = ring_vertex(r + 1, s), ring_vertex(r + 1, s + 1)
                part_tris.append((v00, v01, v11))
                part_tris.append((v00, v11, v10))
        for s in range(SEGMENTS):
            part_tris.append((last, ring_vertex(n_rings - 1, s), ring_vertex(n_rings - 1, s + 1)))

        # Area-weighted vertex normals: right for elliptical and tapered sections alike.
        acc = [[0.0, 0.0, 0.0] for _ in local]
        for t in part_tris:
            fn = cross(sub(local[t[1]], local[t[0]]), sub(local[t[2]], local[t[0]]))
            for v in t:
                acc[v] = add(acc[v], fn)

        for i, p in enumerate(local):
            pos.append(p)
            nrm.append(normalize(acc[i]))
            ring = 0 if i == 0 else (n_rings + 1 if i == last else 1 + (i - 1) // SEGMENTS)
            pairs = part_weights(part, hs[ring])
            joints = [p_[0] for p_ in pairs] + [0] * (4 - len(pairs))
            weights = [f32(p_[1]) for p_ in pairs] + [0.0] * (4 - len(pairs))
            # Put the float32 rounding error on the largest weight so the stored sum is 1.
            k = max(range(4), key=lambda q: weights[q])
            weights[k] = f32(1.0 - sum(weights[q] for q in range(4) if q != k))
            jnt.append(joints)
            wgt.append(weights)
        tris.extend((a + base, b + base, c + base) for a, b, c in part_tris)
    return pos, nrm, jnt, wgt, tris


# --- the clip -------------------------------------------------------------------------------------
def quat_z(deg):
    """Unit quaternion (x, y, z, w) for a rotation of `deg` degrees about +z. Facing +x, a positive
    angle swings a downward limb forward (+x)."""
    half = math.radians(deg) * 0.5
    return [0.0, 0.0, math.sin(half), math.cos(half)]


def walk_pose(t):
    """Joint angles (degrees about z) and the hips' height at clip time t (s)."""
    phi = 2.0 * math.pi * t / STRIDE_PERIOD
    s = math.sin(phi)

    def knee(phase):
        # A knee bends (foot goes back: a negative rotation about z) while its thigh swings
        # forward, most just before the thigh passes the vertical (phase = -pi/6), and is nearly
        # straight from heel strike (phase = pi/2, 3 deg) through the stance. Squaring the raised
        # cosine keeps the curve smooth and periodic; its extremes (0 and 50 deg) fall on keys.
        return -KNEE_BEND_DEG * (0.5 * (1.0 + math.cos(phase + math.pi / 6.0))) ** 2

    return {
        "thigh_l": THIGH_SWING_DEG * s,
        "thigh_r": -THIGH_SWING_DEG * s,
        "shin_l": knee(phi),
        "shin_r": knee(phi + math.pi),
        "arm_l": -ARM_SWING_DEG * s,
        "arm_r": ARM_SWING_DEG * s,
        # Highest with the legs under the body, lowest with the legs spread (twice a cycle).
        "hips_y": HIP_Y - 0.5 * HIP_BOB * (1.0 - math.cos(2.0 * phi)),
    }


# --- writing the file -----------------------------------------------------------------------------
class BufferBuilder:
    def __init__(self):
        self.data = bytearray()
        self.views = []
        self.accessors = []

    def add(self, raw, target=None):
        while len(self.data) % 4:  # every view starts 4-byte aligned
            self.data.append(0)
        view = {"buffer": 0, "byteOffset": len(self.data), "byteLength": len(raw)}
        if target is not None:
            view["target"] = target
        self.data.extend(raw)
        self.views.append(view)
        return len(self.views) - 1

    def accessor(self, values, component, type_, target=None, with_bounds=False):
        """values: a list of tuples (or scalars). Returns the accessor index."""
        width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4, "MAT4": 16}[type_]
        fmt = {FLOAT: "f", UNSIGNED_BYTE: "B", UNSIGNED_SHORT: "H"}[component]
        rows = [v if isinstance(v, (list, tuple)) else [v] for v in values]
        assert all(len(r) == width for r in rows)
        flat = [x for r in rows for x in r]
        raw = struct.pack("<%d%s" % (len(flat), fmt), *flat)
        acc = {"bufferView": self.add(raw, target), "componentType": component,
               "count": len(rows), "type": type_}
        if with_bounds:
            stored = [[f32(x) for x in r] if component == FLOAT else list(r) for r in rows]
            acc["min"] = [min(r[i] for r in stored) for i in range(width)]
            acc["max"] = [max(r[i] for r in stored) for i in range(width)]
        self.accessors.append(acc)
        return len(self.accessors) - 1


def build_gltf():
    parts = build_parts()
    pos, nrm, jnt, wgt, tris = build_mesh(parts)
    assert len(pos) < 65536
    buf = BufferBuilder()

    a_pos = buf.accessor(pos, FLOAT, "VEC3", ARRAY_BUFFER, with_bounds=True)
    a_nrm = buf.accessor(nrm, FLOAT, "VEC3", ARRAY_BUFFER)
    a_jnt = buf.accessor(jnt, UNSIGNED_BYTE, "VEC4", ARRAY_BUFFER)
    a_wgt = buf.accessor(wgt, FLOAT, "VEC4", ARRAY_BUFFER)
    a_idx = buf.accessor([i for t in tris for i in t], UNSIGNED_SHORT, "SCALAR",
                         ELEMENT_ARRAY_BUFFER)

    # Nodes: 0 Walker (root), 1 Body (the skinned mesh, no transform), 2.. the joints.
    local = rest_translations()
    joint_node = {name: 2 + i for i, name in enumerate(JOINT_NAMES)}
    nodes = [{"name": "Walker", "children": [1, joint_node["hips"]]},
             {"name": "Body", "mesh": 0, "skin": 0}]
    for name in JOINT_NAMES:
        node = {"name": name, "translation": local[name]}
        kids = [joint_node[c] for c in JOINT_NAMES if PARENT[c] == name]
        if kids:
            node["children"] = kids
        nodes.append(node)

    # Inverse bind matrices: rest globals are pure translations (identity rotations, Walker at the
    # origin), so each inverse is the opposite translation; column-major, translation in 12..14.
    g = rest_global_positions()
    ibms = []
    for name in JOINT_NAMES:
        p = g[name]
        ibms.append([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -p[0], -p[1], -p[2], 1])
    a_ibm = buf.accessor(ibms, FLOAT, "MAT4")

    n_keys = int(round(CLIP_SECONDS * KEYS_PER_SECOND)) + 1
    times = [k / KEYS_PER_SECOND for k in range(n_keys)]
    a_time = buf.accessor(times, FLOAT, "SCALAR", with_bounds=True)
    poses = [walk_pose(t) for t in times]

    samplers, channels = [], []

    def channel(node, path, values, type_):
        out = buf.accessor(values, FLOAT, type_)
        samplers.append({"input": a_time, "interpolation": "LINEAR", "output": out})
        channels.append({"sampler": len(samplers) - 1, "target": {"node": node, "path": path}})

    channel(0, "translation", [[WALK_SPEED * t, 0.0, 0.0] for t in times], "VEC3")
    channel(joint_node["hips"], "translation", [[0.0, p["hips_y"], 0.0] for p in poses], "VEC3")
    for name in ["thigh_l", "shin_l", "thigh_r", "shin_r", "arm_l", "arm_r"]:
        channel(joint_node[name], "rotation", [quat_z(p[name]) for p in poses], "VEC4")

    data = bytes(buf.data)
    while len(data) % 4:
        data += b"\0"
    gltf = {
        "asset": {"version": "2.0", "generator": "stoke scenes/assets/make_walker.py"},
        "scene": 0,
        "scenes": [{"name": "Scene", "nodes": [0]}],
        "nodes": nodes,
        "meshes": [{"name": "Body", "primitives": [{
            "attributes": {"POSITION": a_pos, "NORMAL": a_nrm, "JOINTS_0": a_jnt,
                           "WEIGHTS_0": a_wgt},
            "indices": a_idx, "mode": TRIANGLES, "material": 0}]}],
        "materials": [{"name": "Clay", "pbrMetallicRoughness": {
            "baseColorFactor": [0.62, 0.58, 0.52, 1.0], "metallicFactor": 0.0,
            "roughnessFactor": 0.8}}],
        "skins": [{"name": "WalkerRig", "inverseBindMatrices": a_ibm,
                   "joints": [joint_node[n] for n in JOINT_NAMES],
                   "skeleton": joint_node["hips"]}],
        "animations": [{"name": CLIP_NAME, "samplers": samplers, "channels": channels}],
        "accessors": buf.accessors,
        "bufferViews": buf.views,
        "buffers": [{"byteLength": len(data), "uri": "data:application/octet-stream;base64,"
                     + base64.b64encode(data).decode("ascii")}],
    }
    return gltf, len(tris)


def write_atomically(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)


def main(argv):
    here = os.path.dirname(os.path.abspath(__file__))
    out = argv[1] if len(argv) > 1 else os.path.join(here, "walker.gltf")
    gltf, n_tris = build_gltf()
    # Compact separators keep the file small; the JSON stays readable with any pretty-printer.
    write_atomically(out, json.dumps(gltf, separators=(",", ":")) + "\n")
    print(f"wrote {out}: {n_tris} triangles, {os.path.getsize(out)} bytes")
    sys.path.insert(0, here)
    sys.dont_write_bytecode = True  # no __pycache__ left in scenes/assets
    import check_walker
    return check_walker.check(out)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
