#!/usr/bin/env python3
# Writes corpus/gltf/skinned_quad.gltf: the smallest rig that reaches every part of the glTF loader
# (a mesh node with a skin of two joints, weights, inverse bind matrices, and a clip with
# translation, rotation and scale channels), with its buffer embedded as a base64 data URI.
import base64, json, struct, os

pos = [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0]
idx = [0, 1, 2, 0, 2, 3]
joints = [0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0]
weights = [1, 0, 0, 0, 0.5, 0.5, 0, 0, 0.5, 0.5, 0, 0, 1, 0, 0, 0]
ibm = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1] * 2
times = [0.0, 1.0]
trans = [0, 0, 0, 0, 0.5, 0]
rot = [0, 0, 0, 1, 0, 0, 0.7071068, 0.7071068]
scale = [1, 1, 1, 1.5, 1.5, 1.5]
parts = [struct.pack('<12f', *pos), struct.pack('<6H', *idx) + b'\0\0', struct.pack('<16B', *joints),
         struct.pack('<16f', *weights), struct.pack('<32f', *ibm), struct.pack('<2f', *times),
         struct.pack('<6f', *trans), struct.pack('<8f', *rot), struct.pack('<6f', *scale)]
views, offset = [], 0
for p in parts:
    views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(p)})
    offset += len(p)
data = b''.join(parts)
acc = [
    {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
    {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"},
    {"bufferView": 2, "componentType": 5121, "count": 4, "type": "VEC4"},
    {"bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC4"},
    {"bufferView": 4, "componentType": 5126, "count": 2, "type": "MAT4"},
    {"bufferView": 5, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [1]},
    {"bufferView": 6, "componentType": 5126, "count": 2, "type": "VEC3"},
    {"bufferView": 7, "componentType": 5126, "count": 2, "type": "VEC4"},
    {"bufferView": 8, "componentType": 5126, "count": 2, "type": "VEC3"},
]
gltf = {
    "asset": {"version": "2.0", "generator": "stoke tests/fuzz/make_gltf_seed.py"},
    "scene": 0, "scenes": [{"nodes": [0, 1]}],
    "nodes": [{"name": "quad", "mesh": 0, "skin": 0}, {"name": "root", "children": [2]},
              {"name": "tip", "translation": [0, 1, 0]}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "JOINTS_0": 2, "WEIGHTS_0": 3}, "indices": 1}]}],
    "skins": [{"joints": [1, 2], "inverseBindMatrices": 4}],
    "animations": [{"name": "bend", "samplers": [
        {"input": 5, "output": 6, "interpolation": "LINEAR"},
        {"input": 5, "output": 7, "interpolation": "LINEAR"},
        {"input": 5, "output": 8, "interpolation": "STEP"}],
        "channels": [{"sampler": 0, "target": {"node": 1, "path": "translation"}},
                     {"sampler": 1, "target": {"node": 2, "path": "rotation"}},
                     {"sampler": 2, "target": {"node": 2, "path": "scale"}}]}],
    "accessors": acc, "bufferViews": views,
    "buffers": [{"byteLength": len(data),
                 "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}],
}
out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus", "gltf", "skinned_quad.gltf")
with open(out, "w") as f:
    json.dump(gltf, f, indent=1)
    f.write("\n")
