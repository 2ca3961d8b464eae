// A glTF 2.0 file (.gltf or .glb, read with tinygltf) as an animated triangle mesh: the default
// scene's node hierarchy, every triangle primitive of its mesh nodes, skins (joints, inverse bind
// matrices, JOINTS_n / WEIGHTS_n) and animation clips on node translation, rotation and scale.
// Posing at a clip time evaluates the clip's channels on the nodes, accumulates the node matrices
// from the roots down (so animating a node above the skeleton moves the character too), and then
// places each vertex: a skinned mesh by linear-blend skinning (skinning.h; the spec says the mesh
// node's own transform is ignored), an unskinned one by its node's accumulated matrix. Positions
// are in glTF's world axes (Y up, meters), which are stoke's.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "solver/anim/clip_sampler.h"
#include "solver/anim/skinning.h"
#include "solver/core/triangle_mesh.h"

namespace stoke {

struct RigNode {
    std::string name;
    int parent = -1;
    Vec3d translation;
    Quaternion rotation;
    Vec3d scale{1.0, 1.0, 1.0};
    std::optional<Mat4> matrix;  // a node given by `matrix` instead of TRS (not animatable)
};

enum class ChannelPath { Translation, Rotation, Scale };

struct RigChannel {
    int node = 0;
    ChannelPath path = ChannelPath::Translation;
    size_t sampler = 0;
};

struct RigClip {
    std::string name;
    std::vector<ClipSampler> samplers;
    std::vector<RigChannel> channels;
    double startSeconds = 0.0, endSeconds = 0.0;  // the earliest and latest key of any channel
};

struct RigSkin {
    std::vector<int> joints;         // node indices
    std::vector<Mat4> inverseBind;   // N_r,i^-1 per joint (identity where the file has none)
};

// The vertices [firstVertex, firstVertex + vertexCount) belong to mesh node `node`.
struct RigMeshInstance {
    int node = 0;
    int skin = -1;  // -1: not skinned
    size_t firstVertex = 0, vertexCount = 0;
};

class Rig {
public:
    // Throws SceneError "FILE: ..." for a file that cannot be read or used.
    static Rig load(const std::string& path);

    const std::string& path() const { return mPath; }
    const std::vector<RigClip>& clips() const { return mClips; }
    const std::vector<RigNode>& nodes() const { return mNodes; }
    const std::vector<RigSkin>& skins() const { return mSkins; }
    const std::vector<RigMeshInstance>& instances() const { return mInstances; }
    // The index of the clip named `name`, or -1.
    int findClip(const std::string& name) const;
    bool skinned() const { return !mSkins.empty(); }

    // The mesh at rest (no clip): triangles and rest-pose world positions.
    const TriangleMesh& restMesh() const { return mRest; }
    // Accumulated node matrices with clip `clip` (-1: none) evaluated at clipSeconds.
    std::vector<Mat4> nodeGlobals(int clip, double clipSeconds) const;
    // World positions of every vertex, in restMesh() order, posed at clipSeconds of clip `clip`.
    void pose(int clip, double clipSeconds, std::vector<Vec3d>* positions) const;

private:
    std::string mPath;
    std::vector<RigNode> mNodes;
    std::vector<int> mOrder;               // nodes of the default scene, parents before children
    std::vector<RigSkin> mSkins;
    std::vector<RigClip> mClips;
    std::vector<RigMeshInstance> mInstances;
    std::vector<Vec3d> mLocal;             // per vertex: its mesh-local position
    std::vector<VertexInfluences> mInfluences;  // per vertex of a skinned instance
    TriangleMesh mRest;
};

}  // namespace stoke
