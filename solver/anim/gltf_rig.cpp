// Reading glTF with tinygltf: accessors are decoded by hand (byte strides, normalised integers,
// sparse substitution) so that every attribute type the spec allows for positions, joints,
// weights and animation outputs is read, and anything else is refused with the file named.
#include "solver/anim/gltf_rig.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <tiny_gltf.h>

#include "solver/anim/mesh_file.h"
#include "solver/core/errors.h"

namespace stoke {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw SceneError(path + ": " + what); }

// One component at `p` as a double; normalised integers map to [0, 1] or [-1, 1] as the spec says.
double readComponent(const unsigned char* p, int type, bool normalized)
{
    switch (type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        float f;
        std::memcpy(&f, p, 4);
        return f;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return normalized ? double(*p) / 255.0 : double(*p);
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
        const double v = double(int8_t(*p));
        return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? double(v) / 65535.0 : double(v);
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
        int16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? std::max(double(v) / 32767.0, -1.0) : double(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        uint32_t v;
        std::memcpy(&v, p, 4);
        return double(v);
    }
    default:
        return std::nan("");
    }
}

// Reads `count` elements of `width` components from a buffer view (bufferView < 0: zeros).
void readElements(const tinygltf::Model& m, const std::string& path, const std::string& what, int bufferView,
                  size_t byteOffset, int componentType, bool normalized, int width, size_t count,
                  size_t strideHint, double* out)
{
    if (bufferView < 0) {
        std::fill(out, out + count * size_t(width), 0.0);
        return;
    }
    if (bufferView >= int(m.bufferViews.size())) fail(path, what + " names a missing bufferView");
    const tinygltf::BufferView& bv = m.bufferViews[size_t(bufferView)];
    if (bv.buffer < 0 || bv.buffer >= int(m.buffers.size())) fail(path, what + " names a missing buffer");
    const std::vector<unsigned char>& data = m.buffers[size_t(bv.buffer)].data;
    const int csize = tinygltf::GetComponentSizeInBytes(uint32_t(componentType));
    if (csize <= 0) fail(path, what + " has an unknown component type " + std::to_string(componentType));
    const size_t elem = size_t(csize) * size_t(width);
    const size_t stride = bv.byteStride > 0 ? bv.byteStride : (strideHint ? strideHint : elem);
    const size_t start = bv.byteOffset + byteOffset;
    if (count > 0 && (start + stride * (count - 1) + elem > bv.byteOffset + bv.byteLength ||
                      bv.byteOffset + bv.byteLength > data.size()))
        fail(path, what + " reads past the end of its buffer");
    for (size_t e = 0; e < count; ++e)
        for (int c = 0; c < width; ++c)
            out[e * size_t(width) + size_t(c)] =
                readComponent(&data[start + e * stride + size_t(c) * size_t(csize)], componentType, normalized);
}

// The whole accessor as doubles, `width` per element; checks its type against `wantType`.
std::vector<double> readAccessor(const tinygltf::Model& m, const std::string& path, int index, int wantType,
                                 const std::string& what)
{
    if (index < 0 || index >= int(m.accessors.size())) fail(path, what + " names a missing accessor");
    const tinygltf::Accessor& a = m.accessors[size_t(index)];
    const std::string name = what + " (accessor " + std::to_string(index) + ")";
    if (a.type != wantType) fail(path, name + " has the wrong type for its use");
    const int width = tinygltf::GetNumComponentsInType(uint32_t(a.type));
    std::vector<double> out(a.count * size_t(width));
    readElements(m, path, name, a.bufferView, a.byteOffset, a.componentType, a.normalized, width, a.count, 0,
                 out.data());
    if (a.sparse.isSparse) {
        const size_t n = size_t(a.sparse.count);
        std::vector<double> idx(n), val(n * size_t(width));
        readElements(m, path, name + " sparse indices", a.sparse.indices.bufferView, a.sparse.indices.byteOffset,
                     a.sparse.indices.componentType, false, 1, n, 0, idx.data());
        readElements(m, path, name + " sparse values", a.sparse.values.bufferView, a.sparse.values.byteOffset,
                     a.componentType, a.normalized, width, n, 0, val.data());
        for (size_t s = 0; s < n; ++s) {
            const size_t e = size_t(idx[s]);
            if (!(idx[s] >= 0.0) || e >= a.count) fail(path, name + " has a sparse index out of range");
            std::copy(&val[s * size_t(width)], &val[s * size_t(width)] + width, &out[e * size_t(width)]);
        }
    }
    for (double v : out)
        if (!std::isfinite(v)) fail(path, name + " holds a value that is not a finite number");
    return out;
}

Mat4 matrixOf(const std::vector<double>& v, size_t at)
{
    Mat4 out;
    std::copy(v.begin() + ptrdiff_t(at), v.begin() + ptrdiff_t(at + 16), out.m);
    return out;
}

Mat4 localMatrix(const RigNode& n)
{
    return n.matrix ? *n.matrix : composeTrs(n.translation, n.rotation, n.scale);
}

bool loadModel(const std::string& path, tinygltf::Model* model, std::string* err, std::string* warn)
{
    tinygltf::TinyGLTF loader;
    // Colliders need geometry only: textures are skipped, so a character with images in missing
    // or unusual formats still loads.
    loader.SetImageLoader(
        [](tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
            return true;
        },
        nullptr);
    const bool binary = meshFileKind(path) == MeshFileKind::Glb;
    return binary ? loader.LoadBinaryFromFile(model, err, warn, path)
                  : loader.LoadASCIIFromFile(model, err, warn, path);
}

}  // namespace

Rig Rig::load(const std::string& path)
{
    tinygltf::Model m;
    std::string err, warn;
    if (!loadModel(path, &m, &err, &warn)) {
        while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
        fail(path, "not a readable glTF 2.0 file (" + (err.empty() ? std::string("unknown error") : err) + ")");
    }
    Rig rig;
    rig.mPath = path;

    // Nodes and their parents.
    rig.mNodes.resize(m.nodes.size());
    for (size_t n = 0; n < m.nodes.size(); ++n) {
        const tinygltf::Node& src = m.nodes[n];
        RigNode& node = rig.mNodes[n];
        node.name = src.name.empty() ? "node" + std::to_string(n) : src.name;
        if (src.matrix.size() == 16) node.matrix = matrixOf(src.matrix, 0);
        if (src.translation.size() == 3)
            node.translation = {src.translation[0], src.translation[1], src.translation[2]};
        if (src.rotation.size() == 4)
            node.rotation = normalize({src.rotation[3], src.rotation[0], src.rotation[1], src.rotation[2]});
        if (src.scale.size() == 3) node.scale = {src.scale[0], src.scale[1], src.scale[2]};
        for (int c : src.children) {
            if (c < 0 || c >= int(m.nodes.size()) || rig.mNodes[size_t(c)].parent >= 0 || size_t(c) == n)
                fail(path, "node " + std::to_string(n) + " has a bad or shared child " + std::to_string(c));
            rig.mNodes[size_t(c)].parent = int(n);
        }
    }
    // The default scene's nodes, parents before children (all root nodes when there is no scene).
    std::vector<int> roots;
    if (!m.scenes.empty()) {
        const int s = m.defaultScene >= 0 && m.defaultScene < int(m.scenes.size()) ? m.defaultScene : 0;
        roots = m.scenes[size_t(s)].nodes;
    } else {
        for (size_t n = 0; n < rig.mNodes.size(); ++n)
            if (rig.mNodes[n].parent < 0) roots.push_back(int(n));
    }
    std::vector<char> seen(m.nodes.size(), 0);
    for (size_t head = 0, r = 0; r < roots.size(); ++r) {
        if (roots[r] < 0 || roots[r] >= int(m.nodes.size()) || seen[size_t(roots[r])])
            fail(path, "the scene names a bad node " + std::to_string(roots[r]));
        rig.mOrder.push_back(roots[r]);
        seen[size_t(roots[r])] = 1;
        for (; head < rig.mOrder.size(); ++head)
            for (int c : m.nodes[size_t(rig.mOrder[head])].children) {
                if (seen[size_t(c)]) fail(path, "the node hierarchy has a cycle at node " + std::to_string(c));
                seen[size_t(c)] = 1;
                rig.mOrder.push_back(c);
            }
    }

    // Skins.
    for (size_t s = 0; s < m.skins.size(); ++s) {
        const tinygltf::Skin& src = m.skins[s];
        RigSkin skin;
        for (int j : src.joints) {
            if (j < 0 || j >= int(m.nodes.size())) fail(path, "skin " + std::to_string(s) + " names a missing joint");
            skin.joints.push_back(j);
        }
        skin.inverseBind.assign(skin.joints.size(), Mat4{});
        if (src.inverseBindMatrices >= 0) {
            const std::vector<double> v = readAccessor(m, path, src.inverseBindMatrices, TINYGLTF_TYPE_MAT4,
                                                       "skin " + std::to_string(s) + " inverseBindMatrices");
            if (v.size() != 16 * skin.joints.size())
                fail(path, "skin " + std::to_string(s) + " has " + std::to_string(v.size() / 16) +
                               " inverse bind matrices for " + std::to_string(skin.joints.size()) + " joints");
            for (size_t j = 0; j < skin.joints.size(); ++j) skin.inverseBind[j] = matrixOf(v, 16 * j);
        }
        rig.mSkins.push_back(std::move(skin));
    }

    // Triangles of every mesh node in the scene.
    for (int n : rig.mOrder) {
        const tinygltf::Node& node = m.nodes[size_t(n)];
        if (node.mesh < 0) continue;
        if (node.mesh >= int(m.meshes.size()))
            fail(path, "node " + rig.mNodes[size_t(n)].name + " names a missing mesh");
        if (node.skin >= int(m.skins.size()))
            fail(path, "node " + rig.mNodes[size_t(n)].name + " names a missing skin");
        RigMeshInstance inst;
        inst.node = n;
        inst.skin = node.skin;
        inst.firstVertex = rig.mLocal.size();
        const tinygltf::Mesh& mesh = m.meshes[size_t(node.mesh)];
        for (size_t p = 0; p < mesh.primitives.size(); ++p) {
            const tinygltf::Primitive& prim = mesh.primitives[p];
            const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
            if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
                mode != TINYGLTF_MODE_TRIANGLE_FAN)
                continue;  // points and lines bound no volume
            const std::string what = "mesh \"" + mesh.name + "\" primitive " + std::to_string(p);
            const auto pos = prim.attributes.find("POSITION");
            if (pos == prim.attributes.end()) fail(path, what + " has no POSITION");
            const std::vector<double> xyz = readAccessor(m, path, pos->second, TINYGLTF_TYPE_VEC3, what + " POSITION");
            const size_t base = rig.mLocal.size(), count = xyz.size() / 3;
            for (size_t v = 0; v < count; ++v) rig.mLocal.push_back({xyz[3 * v], xyz[3 * v + 1], xyz[3 * v + 2]});

            std::vector<double> idx;
            if (prim.indices >= 0) {
                idx = readAccessor(m, path, prim.indices, TINYGLTF_TYPE_SCALAR, what + " indices");
            } else {
                idx.resize(count);
                for (size_t v = 0; v < count; ++v) idx[v] = double(v);
            }
            for (double i : idx)
                if (!(i >= 0.0 && i < double(count))) fail(path, what + " has a vertex index out of range");
            auto tri = [&](size_t a, size_t b, size_t c) {
                const uint32_t ia = uint32_t(base + size_t(idx[a])), ib = uint32_t(base + size_t(idx[b])),
                               ic = uint32_t(base + size_t(idx[c]));
                if (ia != ib && ib != ic && ia != ic) rig.mRest.triangles.push_back({ia, ib, ic});
            };
            if (mode == TINYGLTF_MODE_TRIANGLES)
                for (size_t t = 0; t + 2 < idx.size(); t += 3) tri(t, t + 1, t + 2);
            else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP)
                for (size_t t = 0; t + 2 < idx.size(); ++t) t % 2 ? tri(t + 1, t, t + 2) : tri(t, t + 1, t + 2);
            else
                for (size_t t = 1; t + 1 < idx.size(); ++t) tri(0, t, t + 1);

            // Joint influences: every JOINTS_n / WEIGHTS_n pair, zero weights dropped, the rest
            // normalised so that they sum to 1 as the skinning formula needs.
            std::vector<VertexInfluences> infl(count);
            if (inst.skin >= 0) {
                const size_t joints = rig.mSkins[size_t(inst.skin)].joints.size();
                for (int set = 0; set < kMaxInfluences / 4; ++set) {
                    const auto ja = prim.attributes.find("JOINTS_" + std::to_string(set));
                    const auto wa = prim.attributes.find("WEIGHTS_" + std::to_string(set));
                    if (ja == prim.attributes.end() || wa == prim.attributes.end()) break;
                    const std::vector<double> jv =
                        readAccessor(m, path, ja->second, TINYGLTF_TYPE_VEC4, what + " " + ja->first);
                    const std::vector<double> wv =
                        readAccessor(m, path, wa->second, TINYGLTF_TYPE_VEC4, what + " " + wa->first);
                    if (jv.size() != 4 * count || wv.size() != 4 * count)
                        fail(path, what + " has joints or weights for a different number of vertices");
                    for (size_t v = 0; v < count; ++v)
                        for (int c = 0; c < 4; ++c) {
                            const double w = wv[4 * v + size_t(c)], j = jv[4 * v + size_t(c)];
                            if (w == 0.0) continue;
                            if (w < 0.0 || !(j >= 0.0 && j < double(joints)))
                                fail(path, what + " vertex " + std::to_string(v) + " has a bad joint or weight");
                            VertexInfluences& vi = infl[v];
                            vi.joint[vi.count] = int(j);
                            vi.weight[vi.count] = w;
                            ++vi.count;
                        }
                }
                for (VertexInfluences& vi : infl) {
                    double sum = 0.0;
                    for (int c = 0; c < vi.count; ++c) sum += vi.weight[c];
                    for (int c = 0; c < vi.count; ++c) vi.weight[c] /= sum;
                }
            }
            rig.mInfluences.insert(rig.mInfluences.end(), infl.begin(), infl.end());
        }
        inst.vertexCount = rig.mLocal.size() - inst.firstVertex;
        rig.mInstances.push_back(inst);
    }
    if (rig.mRest.triangles.empty()) fail(path, "the scene holds no triangles");

    // Animation clips on translation, rotation and scale (morph target weights do not move a solid).
    for (size_t a = 0; a < m.animations.size(); ++a) {
        const tinygltf::Animation& src = m.animations[a];
        RigClip clip;
        clip.name = src.name.empty() ? "animation" + std::to_string(a) : src.name;
        clip.startSeconds = std::numeric_limits<double>::infinity();
        clip.endSeconds = -clip.startSeconds;
        for (const tinygltf::AnimationChannel& ch : src.channels) {
            RigChannel rc;
            if (ch.target_path == "translation") rc.path = ChannelPath::Translation;
            else if (ch.target_path == "rotation") rc.path = ChannelPath::Rotation;
            else if (ch.target_path == "scale") rc.path = ChannelPath::Scale;
            else continue;
            const std::string what =
                "animation \"" + clip.name + "\" channel on node " + std::to_string(ch.target_node);
            if (ch.target_node < 0 || ch.target_node >= int(m.nodes.size())) fail(path, what + ": no such node");
            if (ch.sampler < 0 || ch.sampler >= int(src.samplers.size())) fail(path, what + ": no such sampler");
            rc.node = ch.target_node;
            const tinygltf::AnimationSampler& s = src.samplers[size_t(ch.sampler)];
            ClipSampler cs;
            cs.width = rc.path == ChannelPath::Rotation ? 4 : 3;
            if (s.interpolation == "STEP") cs.interpolation = SamplerInterpolation::Step;
            else if (s.interpolation == "CUBICSPLINE") cs.interpolation = SamplerInterpolation::CubicSpline;
            else if (s.interpolation.empty() || s.interpolation == "LINEAR")
                cs.interpolation = SamplerInterpolation::Linear;
            else fail(path, what + ": unknown interpolation \"" + s.interpolation + "\"");
            cs.times = readAccessor(m, path, s.input, TINYGLTF_TYPE_SCALAR, what + " input");
            cs.values = readAccessor(m, path, s.output, cs.width == 4 ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3,
                                     what + " output");
            const size_t per = size_t(cs.width) * (cs.interpolation == SamplerInterpolation::CubicSpline ? 3 : 1);
            if (cs.times.empty() || cs.values.size() != cs.times.size() * per)
                fail(path, what + ": the sampler's input and output counts do not match");
            if (!std::is_sorted(cs.times.begin(), cs.times.end()))
                fail(path, what + ": the key times are not increasing");
            clip.startSeconds = std::min(clip.startSeconds, cs.times.front());
            clip.endSeconds = std::max(clip.endSeconds, cs.times.back());
            rc.sampler = clip.samplers.size();
            clip.samplers.push_back(std::move(cs));
            clip.channels.push_back(rc);
        }
        if (clip.channels.empty()) clip.startSeconds = clip.endSeconds = 0.0;
        rig.mClips.push_back(std::move(clip));
    }

    rig.pose(-1, 0.0, &rig.mRest.positions);
    return rig;
}

int Rig::findClip(const std::string& name) const
{
    for (size_t c = 0; c < mClips.size(); ++c)
        if (mClips[c].name == name) return int(c);
    return -1;
}

std::vector<Mat4> Rig::nodeGlobals(int clip, double t) const
{
    std::vector<RigNode> posed = mNodes;
    if (clip >= 0) {
        const RigClip& c = mClips[size_t(clip)];
        double v[4];
        for (const RigChannel& ch : c.channels) {
            c.samplers[ch.sampler].sample(t, v);
            RigNode& n = posed[size_t(ch.node)];
            if (ch.path == ChannelPath::Translation) n.translation = {v[0], v[1], v[2]};
            else if (ch.path == ChannelPath::Rotation) n.rotation = normalize({v[3], v[0], v[1], v[2]});
            else n.scale = {v[0], v[1], v[2]};
        }
    }
    std::vector<Mat4> globals(mNodes.size());
    for (int n : mOrder) {
        const Mat4 local = localMatrix(posed[size_t(n)]);
        const int p = mNodes[size_t(n)].parent;
        globals[size_t(n)] = p >= 0 ? globals[size_t(p)] * local : local;
    }
    return globals;
}

void Rig::pose(int clip, double t, std::vector<Vec3d>* positions) const
{
    const std::vector<Mat4> globals = nodeGlobals(clip, t);
    positions->resize(mLocal.size());
    for (const RigMeshInstance& inst : mInstances) {
        const Mat4& nodeMatrix = globals[size_t(inst.node)];
        std::vector<Mat4> joints;
        if (inst.skin >= 0) {
            const RigSkin& skin = mSkins[size_t(inst.skin)];
            joints.resize(skin.joints.size());
            for (size_t j = 0; j < joints.size(); ++j)
                joints[j] = globals[size_t(skin.joints[j])] * skin.inverseBind[j];
        }
        for (size_t v = inst.firstVertex, e = v + inst.vertexCount; v < e; ++v) {
            // A skinned vertex without weights follows its node, as an unskinned one does.
            const bool skinned = inst.skin >= 0 && mInfluences[v].count > 0;
            (*positions)[v] =
                skinned ? skinVertex(mLocal[v], mInfluences[v], joints) : nodeMatrix.transformPoint(mLocal[v]);
        }
    }
}

}  // namespace stoke
