// A points grid of the frame (the embers; foam and spray) drawn as small spheres of one radius,
// each emitting (a blackbody at its `temperature` attribute, kelvin = value x temperature_scale +
// temperature_offset of the volume's emission, with the volume's brightness law: intensity x the
// blackbody's luminance relative to 1500 K; or a flat colour) and, with a scatter albedo, lit by the
// lights and the sky as a Lambertian sphere seen whole (its disk-averaged radiance, below).
//
// Motion blur is analytic rather than sampled: over a shutter of S seconds centred on the frame's
// time a point moves from p - v S/2 to p + v S/2 (v its `v` attribute), and a camera ray is covered
// by it for the fraction of the shutter during which the point passes within its radius of the ray
// (the roots of a quadratic in time). The sphere adds that fraction of its radiance and passes the
// rest of the light behind it, so a fast ember draws a smooth streak at any sample count instead
// of a dotted one. Without blur the fraction is 0 or 1 (a sharp sphere, antialiased by the pixel's
// samples). The smoke in front attenuates a point like any surface; a lit point's light is
// shadowed by the smoke towards each light. Points are found along a ray through a uniform grid of
// bins over their swept boxes (Amanatides and Woo's traversal, "A Fast Voxel Traversal Algorithm
// for Ray Tracing", Eurographics 1987). OpenVDB's points API stays in the .cpp.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "render/lighting.h"
#include "render/render_settings.h"
#include "render/surface_shader.h"

namespace stoke {

class VolumeGrid;

class PointsSurface : public SurfaceShader {
public:
    // Reads the PointDataGrid `points.grid` of `vdbPath` (positions and `v` in the solver's Y-up
    // world, solver/io/vdb_up_axis.h). Returns null when the file has no grid of that name (an empty
    // grid gives a surface of no points: the frame still has the points' layer). Throws IoError
    // naming the file and the grid when it is not a points grid or lacks the float `temperature`
    // attribute that `blackbody` needs. `grid` and `volume` (the
    // frame's, for the smoke's shadows) must outlive the surface.
    static std::unique_ptr<PointsSurface> load(const std::string& vdbPath, const PointsSettings& points,
                                               const RenderSettings& settings, const VolumeGrid& grid,
                                               const ShadingVolume& volume, const Vec3& skyUp);

    // Points given directly (world positions, velocities m/s, kelvin; velocities and kelvin may be
    // empty: at rest, and 0 K), for tests.
    PointsSurface(std::vector<Vec3> positions, std::vector<Vec3> velocities, std::vector<float> kelvin,
                  const PointsSettings& points, const RenderSettings& settings, const VolumeGrid& grid,
                  const ShadingVolume& volume, const Vec3& skyUp);
    ~PointsSurface() override;
    PointsSurface(const PointsSurface&) = delete;
    PointsSurface& operator=(const PointsSurface&) = delete;

    size_t size() const;

    bool intersect(const Ray& ray, float tMax, SurfaceHit* hit) const override;
    SurfaceResponse shade(const Ray& ray, const SurfaceHit& hit) const override;

    // The fraction of the shutter [-halfShutter, halfShutter] (s) during which the point at p with
    // velocity v passes within `radius` of the ray's line, and in `depth` the distance along the ray
    // to its sphere's front at the middle of that time (m). 0 when it never does.
    static float coverage(const Ray& ray, const Vec3& p, const Vec3& v, float radius, float halfShutter,
                          float* depth);

    // A Lambertian sphere's disk-averaged radiance per unit albedo and irradiance at phase angle
    // alpha (between the directions to the light and to the viewer): (2/3) / pi x Lambert's phase
    // law (sin a + (pi - a) cos a) / pi.
    static float lambertSpherePhase(float cosAlpha);

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

}  // namespace stoke
