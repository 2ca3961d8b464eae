// Linear-blend skinning (Gortler, Foundations of 3D Computer Graphics, ch. 23; the glTF 2.0 spec,
// "Skins"): a vertex with rest position c, bound to joints i with weights w_i summing to 1, moves
// to sum_i w_i N_n,i N_r,i^-1 c, where N_r,i^-1 is joint i's inverse bind matrix (the inverse of
// its accumulated rest-pose matrix) and N_n,i its accumulated matrix in the current pose.
#pragma once

#include <vector>

#include "solver/anim/mat4.h"

namespace stoke {

// Up to this many joint influences per vertex (glTF's JOINTS_0..JOINTS_3).
constexpr int kMaxInfluences = 16;

struct VertexInfluences {
    int count = 0;
    int joint[kMaxInfluences] = {};     // index into the skin's joint list
    double weight[kMaxInfluences] = {}; // normalised to sum to 1 by the loader
};

// jointMatrices[i] = N_n,i * N_r,i^-1 (the skinning matrix of joint i).
Vec3d skinVertex(const Vec3d& rest, const VertexInfluences& influences, const std::vector<Mat4>& jointMatrices);

}  // namespace stoke
