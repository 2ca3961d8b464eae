// The liquid surface rendered as water (render/liquid_surface.h), against closed forms. Level sets
// at 1 cm voxels: an analytic box (a slab) and OpenVDB's createLevelSetSphere. Camera rays along an
// axis with a gradient sky (horizon and below one colour, zenith another) separate what is
// reflected (up) from what is transmitted (down): at normal incidence the reflected fraction is
// ((n-1)/(n+1))^2 and the transmitted one (1-F)^2 exp(-sigma d) per channel; off normal the
// reflected fraction follows Fresnel's sine and tangent laws (an independent form of the equations
// the shader uses) and tends to 1 at grazing incidence; a ray through a sphere's centre passes
// straight and an offset one is bent by 2 (theta_i - theta_t) towards the axis, crossing it; a
// collider behind the water is seen through it; frames without a surface grid, or with water off,
// render byte for byte as before; bad grids and keys fail with messages naming the file and key.
#include <gtest/gtest.h>

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "render/camera.h"
#include "render/collider_surface.h"
#include "render/lighting.h"
#include "render/liquid_surface.h"
#include "render/raymarcher.h"
#include "render/render_job.h"
#include "render/render_settings.h"
#include "render/surface_combiner.h"
#include "render/volume_grid.h"
#include "solver/core/errors.h"
#include "render_test_grids.h"
#include "test_render_support.h"

namespace stoke {
namespace {

using stoke_test::ScratchTest;

constexpr float kPi = 3.14159265358979f;
constexpr float kH = 0.01f;  // voxel size, m
constexpr float kIor = 1.33f;
const Vec3 kUp(0.f, 1.f, 0.f);

// Fresnel's laws in their sine and tangent form (Born and Wolf 1.5.2), for cross-checking.
double fresnelSinTan(double thetaI, double n)
{
    if (thetaI < 1e-6) return ((n - 1.0) / (n + 1.0)) * ((n - 1.0) / (n + 1.0));
    const double thetaT = std::asin(std::sin(thetaI) / n);
    const double rs = std::sin(thetaI - thetaT) / std::sin(thetaI + thetaT);
    const double rp = std::tan(thetaI - thetaT) / std::tan(thetaI + thetaT);
    return 0.5 * (rs * rs + rp * rp);
}

using stoke_test::densityBoxes;
using stoke_test::sphereLevelSet;

openvdb::FloatGrid::Ptr boxLevelSet(const Vec3& lo, const Vec3& hi, const std::string& name = "surface")
{
    return stoke_test::boxLevelSet(lo, hi, name);
}

// A sky of one colour at the zenith and another at the horizon and below, no other lights.
RenderSettings skySettings(const Vec3& zenith, const Vec3& horizon, const Vec3& absorption)
{
    RenderSettings s;
    s.lights.environment.zenith = zenith;
    s.lights.environment.horizon = horizon;
    s.water.absorption = absorption;
    s.water.ior = kIor;
    s.volume.albedo = Vec3(0.f, 0.f, 0.f);
    return s;
}

Vec3 total(const PixelValue& p) { return p.beauty() + p.background * (1.f - p.alpha); }

// One frame's surfaces as renderVdbFile builds them, for single rays.
struct WetFrame {
    std::unique_ptr<VolumeGrid> grid;
    std::unique_ptr<ShadingVolume> volume;
    std::unique_ptr<LiquidSurface> liquid;
    std::unique_ptr<ColliderSurface> collider;
    std::unique_ptr<SurfaceCombiner> both;
    const SurfaceShader* surface = nullptr;

    WetFrame(const std::string& file, const RenderSettings& s)
    {
        grid = std::make_unique<VolumeGrid>(file, VolumeGrid::Request{s.grids, false, false, false});
        volume = std::make_unique<ShadingVolume>(buildShadingVolume(*grid, s, kUp));
        liquid = LiquidSurface::load(file, s, *grid, *volume, kUp);
        collider = ColliderSurface::load(file, s, *grid, *volume, kUp);
        if (liquid && collider) {
            liquid->setObstacle(collider.get());
            both = std::make_unique<SurfaceCombiner>(std::vector<const SurfaceShader*>{collider.get(), liquid.get()});
            surface = both.get();
        } else {
            surface = liquid ? static_cast<const SurfaceShader*>(liquid.get()) : collider.get();
        }
    }
    PixelValue trace(const RenderSettings& s, const Ray& ray) const
    {
        const Camera cam(ray.origin, ray.origin + ray.dir, std::fabs(ray.dir.y) > 0.9f ? Vec3(0.f, 0.f, 1.f) : kUp,
                         40.f, 8, 8);
        MarchSettings m;
        m.stepVoxels = s.stepVoxels;
        m.skyUp = kUp;
        const Raymarcher marcher(*grid, *volume, s.lights.environment, cam, m, surface);
        VolumeGrid::SpanMarcher spans = grid->spanMarcher();
        return marcher.traceRay(ray, 0.5f, &spans);
    }
};

class LiquidRenderTest : public ScratchTest {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }

    std::string writeFrame(const std::string& name, const openvdb::GridPtrVec& grids, bool withDensity = true,
                           const std::vector<openvdb::CoordBBox>& smoke = {})
    {
        const std::string p = path(name);
        openvdb::GridPtrVec all = grids;
        if (withDensity) all.insert(all.begin(), densityBoxes(smoke));
        openvdb::io::File file(p);
        file.write(all);
        file.close();
        return p;
    }
};

// The slab: 0.1 m of water between y = 0.2 and 0.3 m, 0.4 m wide.
const Vec3 kSlabLo(0.1f, 0.2f, 0.1f), kSlabHi(0.5f, 0.3f, 0.5f);
constexpr float kSlabDepth = 0.1f;
const Vec3 kAbsorption(2.f, 5.f, 10.f);  // 1/m: strong enough that each channel differs clearly

TEST_F(LiquidRenderTest, SlabAtNormalIncidenceReflectsTwoPercent)
{
    const std::string file = writeFrame("slab.vdb", {boxLevelSet(kSlabLo, kSlabHi)});
    // Only the zenith is bright: the mirror direction (up) sees it, the transmitted one (down) not.
    const RenderSettings s = skySettings(Vec3(1.f, 2.f, 3.f), Vec3(0.f, 0.f, 0.f), kAbsorption);
    const WetFrame scene(file, s);
    ASSERT_TRUE(scene.liquid);
    const Vec3 got = total(scene.trace(s, Ray{Vec3(0.3f, 1.f, 0.3f), Vec3(0.f, -1.f, 0.f)}));
    const double f0 = ((kIor - 1.0) / (kIor + 1.0)) * ((kIor - 1.0) / (kIor + 1.0));
    EXPECT_NEAR(f0, 0.02006, 1e-5);
    // The normal of a flat face is exact; 1e-4 relative covers float arithmetic.
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c] / (c + 1.0), f0, 1e-4 * f0) << "channel " << c;
}

TEST_F(LiquidRenderTest, SlabAtNormalIncidenceTransmitsBeerLambertTimesFresnelSquared)
{
    const std::string file = writeFrame("slab.vdb", {boxLevelSet(kSlabLo, kSlabHi)});
    // Only the horizon and below are bright: what comes through the slab from beneath.
    const Vec3 below(1.f, 1.f, 1.f);
    const RenderSettings s = skySettings(Vec3(0.f, 0.f, 0.f), below, kAbsorption);
    const WetFrame scene(file, s);
    const Vec3 got = total(scene.trace(s, Ray{Vec3(0.3f, 1.f, 0.3f), Vec3(0.f, -1.f, 0.f)}));
    const double f0 = ((kIor - 1.0) / (kIor + 1.0)) * ((kIor - 1.0) / (kIor + 1.0));
    for (int c = 0; c < 3; ++c) {
        const double expected = (1.0 - f0) * (1.0 - f0) * std::exp(-double(kAbsorption[c]) * kSlabDepth);
        // The crossings are found to far below a voxel on the linear distance: 0.1% relative.
        EXPECT_NEAR(got[c] / expected, 1.0, 1e-3) << "channel " << c << ": " << got[c] << " vs " << expected;
    }
}

TEST_F(LiquidRenderTest, ReflectionFollowsFresnelAndTendsToOneAtGrazingIncidence)
{
    // A wide slab, so that grazing rays meet its top face far from its edges.
    const Vec3 lo(0.02f, 0.1f, 0.1f), hi(0.98f, 0.2f, 0.5f);
    const std::string file = writeFrame("wide.vdb", {boxLevelSet(lo, hi)});
    // Sky radiance = dot(dir, up) above the horizon, 0 below: the mirror ray at angle theta from
    // the normal sees cos(theta), the light through the slab (going down) sees 0.
    const RenderSettings s = skySettings(Vec3(1.f, 1.f, 1.f), Vec3(0.f, 0.f, 0.f), kAbsorption);
    const WetFrame scene(file, s);
    double previous = 0.0;
    for (const double deg : {0.0, 30.0, 60.0, 80.0, 85.0, 87.0}) {
        const float th = float(deg * kPi / 180.0);
        const Vec3 dir = normalize(Vec3(std::sin(th), -std::cos(th), 0.f));
        const Vec3 hitPoint(0.3f, hi.y, 0.3f);
        const Ray ray{hitPoint - dir * 0.05f, dir};
        const double reflected = double(total(scene.trace(s, ray)).y) / std::cos(double(th));
        const double expected = fresnelSinTan(double(th), kIor);
        EXPECT_NEAR(reflected / expected, 1.0, 2e-3) << deg << " degrees: " << reflected << " vs " << expected;
        EXPECT_GT(reflected, previous) << "the reflectance grows towards grazing incidence";
        previous = reflected;
    }
    // Towards 90 degrees it tends to 1 (the closed form and the shader's).
    EXPECT_GT(LiquidSurface::fresnelDielectric(std::cos(89.9f * kPi / 180.f), 1.f, kIor), 0.985f);
    EXPECT_NEAR(LiquidSurface::fresnelDielectric(0.f, 1.f, kIor), 1.f, 1e-6f);
    // From inside beyond the critical angle (asin(1/1.33) = 48.75 degrees): total reflection.
    EXPECT_EQ(LiquidSurface::fresnelDielectric(std::cos(50.f * kPi / 180.f), kIor, 1.f), 1.f);
    EXPECT_LT(LiquidSurface::fresnelDielectric(std::cos(47.f * kPi / 180.f), kIor, 1.f), 1.f);
}

TEST_F(LiquidRenderTest, SphereOfWaterPassesTheCentralRayStraightAndBendsTheOthersAcrossTheAxis)
{
    const Vec3 c(0.4f, 0.4f, 0.3f);
    const float r = 0.15f;
    const std::string file = writeFrame("ball.vdb", {sphereLevelSet(c, r, "surface")});
    const RenderSettings s = skySettings(Vec3(1.f, 1.f, 1.f), Vec3(0.f, 0.f, 0.f), Vec3(0.f, 0.f, 0.f));
    const WetFrame scene(file, s);
    auto through = [&](float b) {
        const Ray ray{Vec3(c.x, c.y + b, 2.f), Vec3(0.f, 0.f, -1.f)};
        SurfaceHit hit;
        EXPECT_TRUE(scene.liquid->intersect(ray, std::numeric_limits<float>::infinity(), &hit)) << "offset " << b;
        return scene.liquid->shade(ray, hit);
    };
    const SurfaceResponse centre = through(0.f);
    EXPECT_NEAR(centre.continuation.dir.z, -1.f, 1e-5f);
    EXPECT_NEAR(centre.continuation.origin.z, c.z - r, 0.5f * kH);  // leaves through the far pole
    for (const float b : {0.05f, 0.1f}) {
        const SurfaceResponse out = through(b);
        const double thetaI = std::asin(double(b) / r), thetaT = std::asin(std::sin(thetaI) / kIor);
        const double deflection = 2.0 * (thetaI - thetaT);  // towards the axis
        const Vec3 d = out.continuation.dir;
        EXPECT_NEAR(std::atan2(-double(d.y), -double(d.z)), deflection, 0.01) << "offset " << b;
        EXPECT_LT(d.y, 0.f) << "an upper ray leaves heading down: the image through the ball is inverted";
        EXPECT_GT(out.transmission, 0.8f);
        // The exit point: the chord at theta_t from the entry, on the sphere.
        EXPECT_NEAR(length(out.continuation.origin - c), r, 0.5f * kH);
    }
}

TEST_F(LiquidRenderTest, ColliderBehindTheWaterIsSeenThroughIt)
{
    // A collider ball behind (along -z) a water slab 0.1 m thick in z, lit by one light; black sky.
    const Vec3 ball(0.3f, 0.3f, 0.15f);
    const Vec3 lo(0.1f, 0.1f, 0.4f), hi(0.5f, 0.5f, 0.5f);
    RenderSettings s = skySettings(Vec3(0.f, 0.f, 0.f), Vec3(0.f, 0.f, 0.f), kAbsorption);
    DirectionalLight light;
    light.direction = normalize(Vec3(0.f, 0.f, -1.f));
    light.intensity = 3.f;
    s.lights.directional = {light};
    const std::string alone = writeFrame("alone.vdb", {sphereLevelSet(ball, 0.1f, "collider")});
    const std::string both = writeFrame("both.vdb", {sphereLevelSet(ball, 0.1f, "collider"), boxLevelSet(lo, hi)});
    const WetFrame a(alone, s), b(both, s);
    ASSERT_TRUE(b.both);
    const double f0 = ((kIor - 1.0) / (kIor + 1.0)) * ((kIor - 1.0) / (kIor + 1.0));
    // Through the slab (normal incidence: unbent) and beside it (the collider alone).
    const Ray through{Vec3(ball.x + 0.02f, ball.y + 0.03f, 1.f), Vec3(0.f, 0.f, -1.f)};
    const Vec3 seen = total(b.trace(s, through)), bare = total(a.trace(s, through));
    ASSERT_GT(bare.x, 0.1f);
    for (int ch = 0; ch < 3; ++ch) {
        const double expected = double(bare[ch]) * (1.0 - f0) * (1.0 - f0) * std::exp(-double(kAbsorption[ch]) * 0.1);
        EXPECT_NEAR(seen[ch] / expected, 1.0, 2e-3) << "channel " << ch;
    }
    // A collider in front of the water hides it: the nearest surface wins.
    const Vec3 front(0.3f, 0.3f, 0.7f);
    const std::string before = writeFrame("before.vdb", {sphereLevelSet(front, 0.1f, "collider"), boxLevelSet(lo, hi)});
    const std::string only = writeFrame("only.vdb", {sphereLevelSet(front, 0.1f, "collider")});
    const WetFrame c(before, s), d(only, s);
    const Ray ray{Vec3(front.x, front.y, 2.f), Vec3(0.f, 0.f, -1.f)};
    const Vec3 withWater = total(c.trace(s, ray)), without = total(d.trace(s, ray));
    for (int ch = 0; ch < 3; ++ch) EXPECT_FLOAT_EQ(withWater[ch], without[ch]);
}

bool sameBytes(const Film& a, const Film& b)
{
    const std::vector<float> x = a.exrChannels(1.f), y = b.exrChannels(1.f);
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(float)) == 0;
}

TEST_F(LiquidRenderTest, FramesWithoutASurfaceOrWithWaterOffRenderAsBefore)
{
    const std::vector<openvdb::CoordBBox> smoke{
        openvdb::CoordBBox(openvdb::Coord(10, 10, 10), openvdb::Coord(30, 30, 30))};
    const std::string plain =
        writeFrame("plain.vdb", {sphereLevelSet(Vec3(0.2f, 0.2f, 0.1f), 0.08f, "collider")}, true, smoke);
    const std::string wet = writeFrame(
        "wet.vdb", {sphereLevelSet(Vec3(0.2f, 0.2f, 0.1f), 0.08f, "collider"), boxLevelSet(kSlabLo, kSlabHi)}, true,
        smoke);
    RenderSettings s = defaultRenderSettings();
    s.samples = 1;
    const Camera cam(Vec3(0.2f, 0.3f, 1.5f), Vec3(0.2f, 0.2f, 0.2f), kUp, 40.f, 32, 24);
    // The collider path as it was before liquids: one ColliderSurface handed to the raymarcher.
    const VolumeGrid grid(plain, VolumeGrid::Request{s.grids, false, false, false});
    const ShadingVolume sv = buildShadingVolume(grid, s, kUp);
    const std::unique_ptr<ColliderSurface> collider = ColliderSurface::load(plain, s, grid, sv, kUp);
    MarchSettings m;
    m.samples = s.samples;
    m.stepVoxels = s.stepVoxels;
    m.skyUp = kUp;
    m.frame = 1;
    Film reference(cam.width(), cam.height());
    Raymarcher(grid, sv, s.lights.environment, cam, m, collider.get()).render(&reference);

    EXPECT_TRUE(sameBytes(renderVdbFile(plain, s, cam, 1), reference)) << "no surface grid";
    RenderSettings off = s;
    off.water.enabled = false;
    EXPECT_TRUE(sameBytes(renderVdbFile(wet, off, cam, 1), reference)) << "water disabled";
    EXPECT_FALSE(sameBytes(renderVdbFile(wet, s, cam, 1), reference)) << "the water must show";
}

TEST_F(LiquidRenderTest, LiquidOnlyFrameRendersThroughRenderVdbFile)
{
    // A liquid cache has no density grid: the frame renders the water alone.
    const std::string file = writeFrame("liquid.vdb", {boxLevelSet(kSlabLo, kSlabHi)}, /*withDensity=*/false);
    RenderSettings s = skySettings(Vec3(0.f, 0.f, 0.f), Vec3(1.f, 1.f, 1.f), kAbsorption);
    s.samples = 1;
    const Camera cam(Vec3(0.3f, 1.5f, 0.3f), Vec3(0.3f, 0.f, 0.3f), Vec3(0.f, 0.f, -1.f), 10.f, 9, 9);
    const Film film = renderVdbFile(file, s, cam, 1);
    const Vec3 got = total(film.at(4, 4));
    const double f0 = ((kIor - 1.0) / (kIor + 1.0)) * ((kIor - 1.0) / (kIor + 1.0));
    for (int c = 0; c < 3; ++c) {
        // Within 1%: the pixel's rays are up to 0.6 degrees off the normal.
        const double expected = (1.0 - f0) * (1.0 - f0) * std::exp(-double(kAbsorption[c]) * kSlabDepth);
        EXPECT_NEAR(got[c] / expected, 1.0, 1e-2) << "channel " << c;
    }
}

TEST_F(LiquidRenderTest, BadSurfaceGridsAndKeysFailWithTheFileAndTheKey)
{
    openvdb::FloatGrid::Ptr fog = boxLevelSet(kSlabLo, kSlabHi);
    fog->setGridClass(openvdb::GRID_FOG_VOLUME);
    const std::string file = writeFrame("fog.vdb", {fog});
    const RenderSettings s = defaultRenderSettings();
    try {
        renderVdbFile(file, s, Camera(Vec3(0.3f, 0.3f, 2.f), Vec3(0.3f, 0.3f, 0.f), kUp, 40.f, 4, 4), 1);
        FAIL() << "a fog volume as the surface must be refused";
    } catch (const IoError& e) {
        EXPECT_EQ(std::string(e.what()),
                  file +
                      ": grid 'surface' (render block grids.surface) is a fog volume; a "
                      "liquid surface needs a level set (signed distance in m, negative inside)");
    }
    try {
        parseRenderSettings(R"({"water": {"ior": 0.5}})", "scene.json");
        FAIL() << "an index below 1 must be refused";
    } catch (const SceneError& e) {
        EXPECT_EQ(std::string(e.what()),
                  "scene.json: /render/water/ior: expected a number in [1, 4] (index of refraction), got 0.5");
    }
    try {
        parseRenderSettings(R"({"water": {"absorption": [0.4, -1, 0]}})", "scene.json");
        FAIL() << "a negative absorption must be refused";
    } catch (const SceneError& e) {
        EXPECT_EQ(std::string(e.what()), "scene.json: /render/water/absorption: expected an array of 3 numbers >= 0 "
                                         "(absorption per channel, 1/m), got [0.4,-1,0]");
    }
    const RenderSettings w =
        parseRenderSettings(R"({"water": {"absorption": [0.5, 0.1, 0.05], "ior": 1.5, "enabled": false},
                                                     "grids": {"surface": "ls"}})",
                            "scene.json");
    EXPECT_FALSE(w.water.enabled);
    EXPECT_FLOAT_EQ(w.water.ior, 1.5f);
    EXPECT_FLOAT_EQ(w.water.absorption.z, 0.05f);
    EXPECT_EQ(w.grids.surface, "ls");
}

}  // namespace
}  // namespace stoke
