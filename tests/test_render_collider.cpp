// Colliders rendered as opaque Lambertian surfaces (render/collider_surface.h), against closed
// forms: a level-set sphere (OpenVDB's createLevelSetSphere, 1 cm voxels, radius 15 voxels) under
// one directional light and a constant sky has radiance albedo (E cos(theta) / pi + L_sky) where
// the camera ray meets it; its silhouette matches the analytic sphere's outside a one-pixel band;
// a smoke slab in front of it, or between it and the light, scales that radiance by exp(-sigma d);
// a second sphere casts its shadow on it; the sky's irradiance matches a quadrature of the
// gradient sky; frames without a collider grid, or with colliders disabled, render exactly as the
// volume alone; bad collider grids and settings fail with messages naming the file and the key.
#include <gtest/gtest.h>

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Composite.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "render/camera.h"
#include "render/collider_surface.h"
#include "render/lighting.h"
#include "render/raymarcher.h"
#include "render/render_job.h"
#include "render/render_settings.h"
#include "render/volume_grid.h"
#include "solver/core/errors.h"
#include "render_test_grids.h"
#include "test_render_support.h"

namespace stoke {
namespace {

using stoke_test::ScratchTest;

constexpr float kPi = 3.14159265358979f;
constexpr float kH = 0.01f;                    // voxel size, m (voxel centres at i h)
const Vec3 kCentre(0.48f, 0.48f, 0.30f);       // the sphere's centre, m
constexpr float kRadius = 0.15f;               // m
const Vec3 kUp(0.f, 1.f, 0.f);
constexpr float kCameraZ = 2.f;                // camera rays start on the plane z = 2 m, along -z

// Radiance to 0.5% (relative): the normal from central differences on a 15-voxel sphere and the
// bisected hit are far more accurate; the camera rays' march through the slabs is within it too.
constexpr double kRadianceTolerance = 0.005;

using stoke_test::densityBoxes;
using stoke_test::writeGrids;

openvdb::FloatGrid::Ptr sphereLevelSet(const Vec3& centre, float radius)
{
    return stoke_test::sphereLevelSet(centre, radius, "collider");
}

class ColliderRenderTest : public ScratchTest {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }

    // A frame with the density boxes (1 inside) and the collider grid (none when null).
    std::string writeFrame(const std::string& name, const std::vector<openvdb::CoordBBox>& boxes,
                           openvdb::FloatGrid::Ptr collider)
    {
        const std::string p = path(name);
        openvdb::GridPtrVec grids{densityBoxes(boxes)};
        if (collider) grids.push_back(collider);
        writeGrids(p, grids);
        return p;
    }

    // One camera ray's pixel value, through the collider of the file (as renderVdbFile builds it).
    static PixelValue trace(const std::string& file, const RenderSettings& s, const Ray& ray)
    {
        const VolumeGrid grid(file, VolumeGrid::Request{s.grids, false, false, false});
        const ShadingVolume sv = buildShadingVolume(grid, s, kUp);
        const std::unique_ptr<ColliderSurface> surface = ColliderSurface::load(file, s, grid, sv, kUp);
        EXPECT_TRUE(surface) << file << " has no collider";
        const Camera cam(ray.origin, ray.origin + ray.dir, kUp, 40.f, 8, 8);
        MarchSettings m;
        m.stepVoxels = s.stepVoxels;
        m.skyUp = kUp;
        const Raymarcher marcher(grid, sv, s.lights.environment, cam, m, surface.get());
        VolumeGrid::SpanMarcher spans = grid.spanMarcher();
        return marcher.traceRay(ray, 0.5f, &spans);
    }

    // The camera ray along -z that meets the sphere where its normal is (sin a, 0, cos a) (a in
    // the x-z plane) or (0, sin a, cos a) (in the y-z plane).
    static Ray rayToNormalInXz(float a)
    {
        return Ray{Vec3(kCentre.x + kRadius * std::sin(a), kCentre.y, kCameraZ), Vec3(0.f, 0.f, -1.f)};
    }
    static Ray rayToNormalInYz(float a)
    {
        return Ray{Vec3(kCentre.x, kCentre.y + kRadius * std::sin(a), kCameraZ), Vec3(0.f, 0.f, -1.f)};
    }

    static RenderSettings oneLight(const Vec3& toLight, float irradiance, const Vec3& sky)
    {
        RenderSettings s;  // no default lights: only this one and the sky
        DirectionalLight l;
        l.direction = -normalize(toLight);
        l.intensity = irradiance;
        s.lights.directional = {l};
        s.lights.environment.zenith = s.lights.environment.horizon = sky;
        s.colliders.albedo = Vec3(0.6f, 0.5f, 0.4f);
        s.volume.albedo = Vec3(0.f, 0.f, 0.f);  // smoke only absorbs: the slabs add no light of their own
        return s;
    }
};

void expectRadiance(const Vec3& expected, const Vec3& got, const std::string& what)
{
    for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(double(got[c]) / double(expected[c]), 1.0, kRadianceTolerance)
            << what << ", channel " << c << ": " << got[c] << " vs " << expected[c];
}

TEST_F(ColliderRenderTest, SphereUnderADirectionalLightAndConstantSkyIsLambertian)
{
    const std::string file = writeFrame("sphere.vdb", {}, sphereLevelSet(kCentre, kRadius));
    const float lightAngle = 40.f * kPi / 180.f, e = 3.f;
    const Vec3 sky(0.2f, 0.25f, 0.3f);
    const RenderSettings s = oneLight(Vec3(std::sin(lightAngle), 0.f, std::cos(lightAngle)), e, sky);
    // A constant sky L gives irradiance pi L on any normal: radiance albedo L.
    for (float deg : {0.f, 30.f, -30.f, 60.f, -50.f, -70.f}) {
        const float a = deg * kPi / 180.f;
        const PixelValue px = trace(file, s, rayToNormalInXz(a));
        const float cosine = std::max(0.f, std::cos(a - lightAngle));
        Vec3 expected;
        for (int c = 0; c < 3; ++c) expected[c] = s.colliders.albedo[c] * (e * cosine / kPi + sky[c]);
        expectRadiance(expected, px.scatter, "normal at " + std::to_string(deg) + " deg");
        EXPECT_EQ(1.f, px.alpha);
        EXPECT_EQ(0.f, px.emission.x + px.emission.y + px.emission.z);
        // Depth: the distance to the analytic hit along the view axis, to a fiftieth of a voxel
        // along the surface's normal.
        const float hitZ = kCentre.z + kRadius * std::cos(a);
        EXPECT_NEAR(kCameraZ - hitZ, px.depth, 0.02f * kH / std::cos(a)) << deg;
    }
    // A ray beside the sphere sees the sky, with nothing in front.
    const PixelValue miss = trace(file, s, Ray{Vec3(kCentre.x + 1.1f * kRadius, kCentre.y, kCameraZ), Vec3(0, 0, -1)});
    EXPECT_EQ(0.f, miss.alpha);
    EXPECT_EQ(0.f, miss.scatter.x + miss.scatter.y + miss.scatter.z);
    EXPECT_TRUE(std::isinf(miss.depth));
    for (int c = 0; c < 3; ++c) EXPECT_EQ(sky[c], miss.background[c]);
}

TEST_F(ColliderRenderTest, SilhouetteMatchesTheAnalyticSphereOutsideAOnePixelBand)
{
    const std::string file = writeFrame("sphere.vdb", {}, sphereLevelSet(kCentre, kRadius));
    RenderSettings s = parseRenderSettings(R"({"colliders": {"albedo": [0.5, 0.5, 0.5]}, "samples": 1,
        "lights": {"directional": {"direction": [0, 0, -1], "intensity": 2}}})", "collider.json");
    const int w = 160, h = 120;
    const Vec3 eye(kCentre.x, kCentre.y + 0.1f, kCameraZ);
    const Camera cam(eye, kCentre, kUp, 40.f, w, h);
    const Film film = renderVdbFile(file, s, cam, 1);
    // One pixel at the sphere's distance, from the vertical field of view.
    const float pixelM = 2.f * std::tan(20.f * kPi / 180.f) / float(h) * length(kCentre - eye);
    int hits = 0, misses = 0;
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const Ray r = cam.ray(float(x) + 0.5f, float(y) + 0.5f);
            const Vec3 toC = kCentre - r.origin;
            const float distance = length(toC - r.dir * dot(toC, r.dir));  // from the centre to the ray
            if (std::fabs(distance - kRadius) <= pixelM) continue;  // the edge band
            const bool hit = distance < kRadius;
            ASSERT_EQ(hit ? 1.f : 0.f, film.at(x, y).alpha) << "pixel " << x << "," << y;
            (hit ? hits : misses)++;
        }
    }
    EXPECT_GT(hits, 300);
    EXPECT_GT(misses, 10000);
}

TEST_F(ColliderRenderTest, SmokeSlabInFrontAttenuatesTheSurfaceByExpOfMinusSigmaD)
{
    // Density 1 in voxels z 60..75 (16 voxels: the trilinear profile integrates to d = 0.16 m),
    // x 24..56, y all: between the camera and the sphere's pole, but not between the pole and the
    // light, which comes from 45 degrees towards +x.
    const openvdb::CoordBBox slab(openvdb::Coord(24, 0, 60), openvdb::Coord(56, 96, 75));
    const std::string file = writeFrame("front.vdb", {slab}, sphereLevelSet(kCentre, kRadius));
    const float sigma = 5.f, d = 16 * kH;
    RenderSettings s = oneLight(Vec3(1.f, 0.f, 1.f), 3.f, Vec3());
    s.volume.densityScale = 0.f;
    const PixelValue clear = trace(file, s, rayToNormalInXz(0.f));
    s.volume.densityScale = sigma;
    const PixelValue behind = trace(file, s, rayToNormalInXz(0.f));
    const float expected = std::exp(-sigma * d);
    Vec3 lit;
    for (int c = 0; c < 3; ++c) lit[c] = s.colliders.albedo[c] * 3.f * std::cos(kPi / 4.f) / kPi;
    expectRadiance(lit, clear.scatter, "without the slab");
    expectRadiance(lit * expected, behind.scatter, "behind the slab");
    EXPECT_EQ(1.f, behind.alpha);  // the surface is opaque whatever is in front
}

TEST_F(ColliderRenderTest, SmokeSlabBetweenTheLightAndTheSurfaceShadowsItByExpOfMinusSigmaD)
{
    // The light comes straight down through a slab at y 0.70..0.85 (voxels 70..85) over the whole
    // x-z extent; the camera ray to the normal at 45 degrees up stays below it (y = 0.586 m).
    const openvdb::CoordBBox slab(openvdb::Coord(0, 70, 0), openvdb::Coord(96, 85, 96));
    const std::string file = writeFrame("above.vdb", {slab}, sphereLevelSet(kCentre, kRadius));
    const float sigma = 4.f, d = 16 * kH;
    RenderSettings s = oneLight(Vec3(0.f, 1.f, 0.f), 5.f, Vec3());
    const float a = kPi / 4.f;
    s.volume.densityScale = 0.f;
    const PixelValue open = trace(file, s, rayToNormalInYz(a));
    s.volume.densityScale = sigma;
    const PixelValue shadowed = trace(file, s, rayToNormalInYz(a));
    Vec3 lit;
    for (int c = 0; c < 3; ++c) lit[c] = s.colliders.albedo[c] * 5.f * std::sin(a) / kPi;
    expectRadiance(lit, open.scatter, "in the open");
    expectRadiance(lit * std::exp(-sigma * d), shadowed.scatter, "under the slab");
}

TEST_F(ColliderRenderTest, ASecondSphereCastsItsShadowOnTheFirst)
{
    // A sphere of 8 cm 30 cm above the big one's centre hides the overhead light from the point
    // whose normal is 60 degrees up (straight below it, 7.5 cm off its axis): only the sky is left.
    openvdb::FloatGrid::Ptr both = sphereLevelSet(kCentre, kRadius);
    openvdb::FloatGrid::Ptr small = sphereLevelSet(kCentre + Vec3(0.f, 0.30f, 0.f), 0.08f);
    openvdb::tools::csgUnion(*both, *small);
    const std::string two = writeFrame("two.vdb", {}, both);
    const std::string one = writeFrame("one.vdb", {}, sphereLevelSet(kCentre, kRadius));
    const Vec3 sky(0.1f, 0.1f, 0.1f);
    const RenderSettings s = oneLight(Vec3(0.f, 1.f, 0.f), 4.f, sky);
    const float a = 60.f * kPi / 180.f;
    const PixelValue shade = trace(two, s, rayToNormalInYz(a));
    const PixelValue sun = trace(one, s, rayToNormalInYz(a));
    Vec3 skyOnly, lit;
    for (int c = 0; c < 3; ++c) {
        skyOnly[c] = s.colliders.albedo[c] * sky[c];
        lit[c] = s.colliders.albedo[c] * (4.f * std::sin(a) / kPi + sky[c]);
    }
    expectRadiance(skyOnly, shade.scatter, "in the small sphere's shadow");
    expectRadiance(lit, sun.scatter, "without the small sphere");
}

TEST(ColliderSky, IrradianceOfTheGradientSkyMatchesAQuadrature)
{
    EnvironmentSettings env;
    env.zenith = Vec3(0.2f, 0.3f, 0.6f);
    env.horizon = Vec3(0.5f, 0.45f, 0.4f);
    for (float deg : {0.f, 35.f, 90.f, 120.f, 180.f}) {
        const float a = deg * kPi / 180.f;
        const Vec3 n(std::sin(a), std::cos(a), 0.f);
        // Midpoint rule over the hemisphere around n, in its own polar coordinates.
        const Vec3 t1 = normalize(cross(n, std::fabs(n.z) < 0.9f ? Vec3(0, 0, 1) : Vec3(1, 0, 0)));
        const Vec3 t2 = cross(n, t1);
        const int nt = 200, np = 400;
        double e[3] = {0, 0, 0};
        for (int i = 0; i < nt; ++i) {
            const double th = (i + 0.5) * (M_PI / 2) / nt;
            for (int j = 0; j < np; ++j) {
                const double ph = (j + 0.5) * 2 * M_PI / np;
                const Vec3 w = n * float(std::cos(th)) + t1 * float(std::sin(th) * std::cos(ph)) +
                               t2 * float(std::sin(th) * std::sin(ph));
                const Vec3 l = env.radiance(w, kUp);
                const double weight = std::cos(th) * std::sin(th) * (M_PI / 2 / nt) * (2 * M_PI / np);
                for (int c = 0; c < 3; ++c) e[c] += l[c] * weight;
            }
        }
        const Vec3 closed = ColliderSurface::skyIrradiance(env, n, kUp);
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(closed[c] / e[c], 1.0, 1e-4) << deg << " deg, channel " << c;
    }
}

bool sameFilms(const Film& a, const Film& b)
{
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            const PixelValue &p = a.at(x, y), &q = b.at(x, y);
            for (int c = 0; c < 3; ++c)
                if (p.emission[c] != q.emission[c] || p.scatter[c] != q.scatter[c] ||
                    p.background[c] != q.background[c])
                    return false;
            if (p.alpha != q.alpha || !(p.depth == q.depth)) return false;
        }
    return true;
}

TEST_F(ColliderRenderTest, FramesWithoutAColliderOrWithColliderDisabledRenderExactlyTheVolume)
{
    const openvdb::CoordBBox smoke(openvdb::Coord(30, 30, 30), openvdb::Coord(60, 70, 50));
    const std::string plain = writeFrame("plain.vdb", {smoke}, nullptr);
    const std::string with = writeFrame("with.vdb", {smoke}, sphereLevelSet(kCentre, kRadius));
    RenderSettings s = defaultRenderSettings();
    s.samples = 2;
    const Camera cam(Vec3(0.48f, 0.5f, 2.f), Vec3(0.48f, 0.48f, 0.4f), kUp, 40.f, 32, 24);
    const Film volumeAlone = renderVdbFile(plain, s, cam, 3);
    RenderSettings off = s;
    off.colliders.enabled = false;
    EXPECT_TRUE(sameFilms(volumeAlone, renderVdbFile(with, off, cam, 3)));
    EXPECT_TRUE(sameFilms(volumeAlone, renderVdbFile(plain, off, cam, 3)));
    // With the collider drawn, the image differs (the check above could not pass by accident).
    EXPECT_FALSE(sameFilms(volumeAlone, renderVdbFile(with, s, cam, 3)));
}

TEST_F(ColliderRenderTest, BadColliderGridsFailNamingTheFileAndTheGrid)
{
    RenderSettings s;
    const Camera cam(Vec3(0.48f, 0.48f, 2.f), kCentre, kUp, 40.f, 8, 8);
    openvdb::FloatGrid::Ptr fog = densityBoxes({openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(4))});
    fog->setName("collider");
    const std::string fogFile = writeFrame("fog.vdb", {}, fog);
    openvdb::Vec3SGrid::Ptr vectors = openvdb::Vec3SGrid::create();
    vectors->setName("collider");
    vectors->tree().setValue(openvdb::Coord(1, 2, 3), openvdb::Vec3s(1.f, 0.f, 0.f));
    const std::string vecFile = path("vec.vdb");
    writeGrids(vecFile, {densityBoxes({}), vectors});
    auto message = [&](const std::string& file) {
        try {
            renderVdbFile(file, s, cam, 1);
        } catch (const IoError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_EQ(fogFile + ": grid 'collider' (render block grids.collider) is a fog volume; a collider needs a "
                        "level set (signed distance in m, negative inside)",
              message(fogFile));
    EXPECT_EQ(vecFile + ": grid 'collider' (render block grids.collider) holds vec3s values; a collider needs a "
                        "float level set (signed distance in m, negative inside)",
              message(vecFile));
    // Disabled, the same files render (the volume alone).
    s.colliders.enabled = false;
    EXPECT_EQ("no error", message(fogFile));
}

TEST(ColliderSettings, TheRenderBlockReadsAndChecksColliders)
{
    const RenderSettings defaults = parseRenderSettings("", "s.json");
    EXPECT_TRUE(defaults.colliders.enabled);
    EXPECT_EQ(0.6f, defaults.colliders.albedo.y);
    EXPECT_EQ("collider", defaults.grids.collider);
    const RenderSettings s = parseRenderSettings(
        R"({"colliders": {"enabled": false, "albedo": [0.1, 0.2, 0.3]}, "grids": {"collider": "sdf"}})", "s.json");
    EXPECT_FALSE(s.colliders.enabled);
    EXPECT_EQ(0.3f, s.colliders.albedo.z);
    EXPECT_EQ("sdf", s.grids.collider);
    auto message = [](const std::string& text) {
        try {
            parseRenderSettings(text, "s.json");
        } catch (const SceneError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_EQ("s.json: /render/colliders/albedo: expected an array of 3 numbers in [0, 1] (RGB), got [2,0,0]",
              message(R"({"colliders": {"albedo": [2, 0, 0]}})"));
    EXPECT_EQ("s.json: /render/colliders/colour: unknown key (expected one of: albedo, enabled)",
              message(R"({"colliders": {"colour": [1, 1, 1]}})"));
    EXPECT_EQ("s.json: /render/colliders/enabled: expected true or false, got 1",
              message(R"({"colliders": {"enabled": 1}})"));
    EXPECT_EQ("s.json: /render/grids/collider: expected a non-empty grid name, got \"\"",
              message(R"({"grids": {"collider": ""}})"));
}

}  // namespace
}  // namespace stoke
