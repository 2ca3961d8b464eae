// A collider made of a triangle mesh: a static OBJ or glTF, a glTF character posed by a skinning
// clip, either of them moved by rigid keys on top. Each substep the posed mesh becomes a
// narrow-band signed distance field on the simulation grid with the closest triangle of each cell
// (mesh_sdf.h); the solid's velocity at a point is that of the
// closest point on its closest triangle, interpolated from the vertex velocities the poses at the
// substep's start and end give.
#pragma once

#include <memory>

#include "solver/core/triangle_mesh.h"
#include "solver/sim/collider.h"

namespace stoke {

class MeshCollider : public Collider {
public:
    // Loads spec.meshFile (throws SceneError naming it) and poses it at timeSeconds, at rest.
    MeshCollider(const ColliderSpec& spec, const GridSpec& grid, double timeSeconds);
    ~MeshCollider() override;

    float signedDistance(const Vec3& world) const override;
    Vec3 velocityAt(const Vec3& world) const override;
    void update(double timeSeconds, double dtSeconds) override;
    bool moves() const override;
    float maxSpeed(double t0Seconds, double t1Seconds) const override;
    void cellBounds(const GridSpec& grid, int lo[3], int hi[3]) const override;
    const TriangleMesh* posedMesh() const override;

    // The world vertex positions at timeSeconds (the clip and the rigid keys applied).
    void poseAt(double timeSeconds, std::vector<Vec3d>* positions) const;

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

}  // namespace stoke
