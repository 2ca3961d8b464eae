#include "app/bench_collider.h"

#include "app/bench.h"

#include <algorithm>
#include <chrono>
#include <vector>

#include "solver/core/cell_flags.h"
#include "solver/core/mac_grid.h"
#include "solver/sim/collider.h"
#include "solver/sim/mesh_collider.h"

namespace stoke {

nlohmann::ordered_json colliderRun(const std::string& meshPath, const std::string& clip, int res, int steps)
{
    using Clock = std::chrono::steady_clock;
    const float size = 1.2f;  // m: the 0.8 m walker covers two thirds of the height
    const GridSpec g{res, res, res, size / float(res), Vec3(-0.3f, 0.f, -0.6f)};
    ColliderSpec spec;
    spec.name = "character";
    spec.meshFile = meshPath;
    spec.clip = ClipSpec{clip, 0.0, 1.0};
    std::vector<std::unique_ptr<Collider>> colliders;
    colliders.push_back(std::make_unique<MeshCollider>(spec, g, 0.5));
    auto* mesh = static_cast<MeshCollider*>(colliders.front().get());
    FlagGrid flags;
    MacVelocity solid;
    const double dt = 1.0 / 48.0;
    double t = 0.5;
    std::vector<double> updateMs, voxelMs;
    size_t solidCells = 0;
    for (int s = 0; s <= steps; ++s) {
        t += dt;
        const auto t0 = Clock::now();
        mesh->update(t, dt);
        const auto t1 = Clock::now();
        solidCells = voxelizeColliders(g, colliders, &flags, &solid);
        const auto t2 = Clock::now();
        if (s == 0) continue;  // warm-up
        updateMs.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
        voxelMs.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
    }
    std::vector<double> total(updateMs.size());
    for (size_t n = 0; n < total.size(); ++n) total[n] = updateMs[n] + voxelMs[n];
    return {{"mesh", meshPath},
            {"clip", clip},
            {"triangles", mesh->posedMesh()->triangles.size()},
            {"vertices", mesh->posedMesh()->positions.size()},
            {"resolution", {res, res, res}},
            {"solid_cells", solidCells},
            {"pose_and_sdf_ms_median", median(updateMs)},
            {"voxelize_ms_median", median(voxelMs)},
            {"substep_ms_median", median(total)}};
}

}  // namespace stoke
