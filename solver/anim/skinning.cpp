#include "solver/anim/skinning.h"

namespace stoke {

Vec3d skinVertex(const Vec3d& rest, const VertexInfluences& influences, const std::vector<Mat4>& jointMatrices)
{
    // Blending the transformed points is the same as transforming by the blended matrix (the
    // formula is linear in the matrices) and needs no 4x4 sum per vertex.
    Vec3d out;
    for (int n = 0; n < influences.count; ++n) {
        const double w = influences.weight[n];
        const Vec3d p = jointMatrices[size_t(influences.joint[n])].transformPoint(rest);
        out.x += w * p.x;
        out.y += w * p.y;
        out.z += w * p.z;
    }
    return out;
}

}  // namespace stoke
