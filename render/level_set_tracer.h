// A level-set grid (signed distance in metres, negative inside, a narrow band as OpenVDB's
// level-set tools and stoke's caches make it) read from a VDB file and sphere traced (Hart,
// "Sphere tracing", The Visual Computer 12(10), 1996) with trilinear samples, each zero crossing
// refined by bisection and a secant step. Shared by the opaque collider surface and the liquid's
// dielectric surface: rays can look for the next crossing into the inside (a camera ray meeting
// the surface) or out of it (a refracted ray leaving the liquid). OpenVDB stays in the .cpp.
#pragma once

#include <memory>
#include <string>

#include "render/camera.h"

namespace stoke {

class LevelSetTracer {
public:
    // How a grid's role is named in messages: "grid 'collider' (render block grids.collider)",
    // "a collider", "colliders".
    struct Role {
        std::string what, one, many;
    };

    // Reads the float level set `gridName` from `vdbPath`. Returns null when the file has no grid
    // of that name or its band has no active voxel (nothing to draw). Throws IoError naming the
    // file and the role when it is not a float level set with a positive background and a linear
    // transform of cubic voxels.
    static std::unique_ptr<LevelSetTracer> load(const std::string& vdbPath, const std::string& gridName,
                                                const Role& role);
    // Whether the VDB file lists a grid of that name; false too when it cannot be opened (the
    // caller's own reading then reports why).
    static bool fileHasGrid(const std::string& vdbPath, const std::string& gridName);
    ~LevelSetTracer();
    LevelSetTracer(const LevelSetTracer&) = delete;
    LevelSetTracer& operator=(const LevelSetTracer&) = delete;

    enum class Crossing {
        Entering,  // from positive (outside) to negative (inside)
        Leaving,   // from negative to positive
    };

    // The first crossing of the given kind along the world ray (unit direction) with t in
    // (0, tMax], t in metres; false when there is none before the ray leaves the band's box.
    // `normal` (optional) receives the unit outward normal there (zero where the gradient
    // vanishes).
    bool trace(const Ray& ray, float tMax, Crossing crossing, float* tWorld, Vec3* normal = nullptr) const;

    // The distance along the world ray at which it leaves the box around the band (one voxel
    // beyond its active voxels), m; 0 when it misses the box. Past it the level set is constant.
    float boxExit(const Ray& ray) const;

    // The unit outward normal (the signed distance's gradient, by central differences one voxel
    // wide, carried to world space as a covector) at a world point; zero where it vanishes.
    Vec3 outwardNormal(const Vec3& world) const;

    // The level set's trilinear value at a world point, m (the background outside the band).
    float signedDistance(const Vec3& world) const;

    float voxelSize() const;

    // Rays march the level set by max(0.9 |sdf|, this) voxels: the thinnest sheet that is never
    // stepped over.
    static constexpr float kMinStepVoxels = 0.25f;

private:
    struct Impl;
    explicit LevelSetTracer(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> mImpl;
};

}  // namespace stoke
