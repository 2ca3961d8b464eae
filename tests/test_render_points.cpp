// Points drawn as small spheres (render/points_surface.h): the analytic motion blur's coverage
// against its closed form (a point crossing a ray at speed v covers it for 2r / (v S) of the
// shutter), the blurred streak's radiance integrated over the image equal to the sharp sphere's
// (within 2%), the blackbody radiance of an ember, the smoke in front attenuating it by
// exp(-sigma d), the smoke behind a faint streak keeping its depth, a white sphere's scattered
// light (the sky's radiance under a constant sky, and Lambert's sphere at full phase under a
// light), cache frames with embers through renderVdbFile (their EXR layer, Z-up and Y-up the same
// image) and the errors for bad grids and keys.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "render/blackbody.h"
#include "render/camera.h"
#include "render/exr_output.h"
#include "render/lighting.h"
#include "render/points_surface.h"
#include "render/raymarcher.h"
#include "render/render_job.h"
#include "render/render_settings.h"
#include "render/volume_grid.h"
#include "solver/core/errors.h"
#include "solver/core/up_axis.h"
#include "solver/io/frame_fields.h"
#include "solver/io/vdb_cache.h"
#include "render_test_grids.h"
#include "render_test_calls.h"
#include "test_render_support.h"

namespace stoke {
namespace {

using stoke_test::ScratchTest;

constexpr float kPi = 3.14159265358979f;
const Vec3 kUp(0.f, 1.f, 0.f);

TEST(PointsCoverage, ASharpSphereCoversTheRaysThroughItsDisk)
{
    const Ray ray{Vec3(0.f, 0.f, 2.f), Vec3(0.f, 0.f, -1.f)};
    float depth = 0.f;
    EXPECT_EQ(1.f, PointsSurface::coverage(ray, Vec3(0.003f, 0.f, 0.f), Vec3(), 0.004f, 0.f, &depth));
    EXPECT_NEAR(2.f - std::sqrt(0.004f * 0.004f - 0.003f * 0.003f), depth, 1e-6f);
    EXPECT_EQ(0.f, PointsSurface::coverage(ray, Vec3(0.0041f, 0.f, 0.f), Vec3(), 0.004f, 0.f, &depth));
}

TEST(PointsCoverage, AMovingPointCoversARayForTwoRadiiOverItsPath)
{
    // Crossing the ray at 2 m/s over a 1/48 s shutter: a path of 4.17 cm, covered for 2r of it.
    const Ray ray{Vec3(0.f, 0.f, 2.f), Vec3(0.f, 0.f, -1.f)};
    const float r = 0.004f, half = 1.f / 96.f, speed = 2.f;
    for (const float x : {0.f, 0.01f, -0.015f}) {
        float depth = 0.f;
        const float f = PointsSurface::coverage(ray, Vec3(x, 0.f, 0.f), Vec3(speed, 0.f, 0.f), r, half, &depth);
        EXPECT_NEAR(2.f * r / (speed * 2.f * half), f, 1e-5f) << "at x = " << x;
        EXPECT_NEAR(2.f - r, depth, 1e-5f);
    }
    // Past the end of its path it does not cover the ray; near the end only partly.
    float depth = 0.f;
    EXPECT_EQ(0.f, PointsSurface::coverage(ray, Vec3(-0.03f, 0.f, 0.f), Vec3(speed, 0.f, 0.f), r, half, &depth));
    const float edge = PointsSurface::coverage(ray, Vec3(-speed * half, 0.f, 0.f), Vec3(speed, 0.f, 0.f), r, half,
                                               &depth);
    EXPECT_NEAR(r / (speed * 2.f * half), edge, 1e-5f);  // half its radius' worth of time
}

TEST(PointsCoverage, LambertsSphereAtFullPhaseIsTwoThirdsOfTheDisk)
{
    EXPECT_NEAR(2.f / (3.f * kPi), PointsSurface::lambertSpherePhase(1.f), 1e-6f);
    EXPECT_NEAR(0.f, PointsSurface::lambertSpherePhase(-1.f), 1e-6f);
    EXPECT_NEAR(2.f / (3.f * kPi) / kPi, PointsSurface::lambertSpherePhase(0.f), 1e-6f);  // a half-lit disk
}

class PointsRenderTest : public ScratchTest {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }

    // A cache frame (1 cm voxels over [0, 0.32] m^3, density `density` inside the box [lo, hi] in
    // voxels) holding the embers at `p`, moving at `v`, at `kelvin`.
    std::string frame(const std::string& name, const std::vector<Vec3>& p, const std::vector<Vec3>& v,
                      const std::vector<float>& kelvin, bool zUp = false, float density = 0.f,
                      const openvdb::CoordBBox& box = openvdb::CoordBBox())
    {
        GridSpec g;
        g.nx = g.ny = g.nz = 32;
        g.dx = 0.01f;
        Array3f d(32, 32, 32, 0.f);
        for (int k = 0; k < 32; ++k)
            for (int j = 0; j < 32; ++j)
                for (int i = 0; i < 32; ++i)
                    if (box.isInside(openvdb::Coord(i, j, k))) d(i, j, k) = density;
        mX.clear();
        mY.clear();
        mZ.clear();
        mVx.clear();
        mVy.clear();
        mVz.clear();
        for (size_t n = 0; n < p.size(); ++n) {
            mX.push_back(p[n].x);
            mY.push_back(p[n].y);
            mZ.push_back(p[n].z);
            mVx.push_back(v[n].x);
            mVy.push_back(v[n].y);
            mVz.push_back(v[n].z);
        }
        mKelvin = kelvin;
        FrameFields f;
        f.grid = g;
        f.zUp = zUp;
        f.scalars.push_back({"density", &d});
        f.vectors.push_back({"vel", &mStill});  // the volume's blur needs one; all zero, so empty
        PointsField e;
        e.name = "embers";
        e.count = p.size();
        e.px = mX.data();
        e.py = mY.data();
        e.pz = mZ.data();
        e.vec3Attributes.push_back({"v", {mVx.data(), mVy.data(), mVz.data()}});
        e.floatAttributes.push_back({"temperature", mKelvin.data()});
        f.points.push_back(e);
        const std::string path = this->path(name);
        writeFrameVdb(path, f, /*half=*/false, Compression::Blosc);
        return path;
    }

    static RenderSettings dark()
    {
        RenderSettings s;  // no lights, a black sky: only the embers' own light
        s.samples = 16;
        return s;
    }

    std::vector<float> mX, mY, mZ, mVx, mVy, mVz, mKelvin;
    Array3<Vec3> mStill{32, 32, 32, Vec3()};
};

// The sum over the image of the points' radiance times each pixel's solid angle (small angles).
double integratedPoints(const Film& film, const Camera& camera)
{
    const double pixel = 2.0 * std::tan(double(camera.fovDeg()) * kPi / 360.0) / double(camera.height());
    double sum = 0.0;
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) sum += double(film.at(x, y).points.x);
    return sum * pixel * pixel;
}

TEST_F(PointsRenderTest, AnEmberGlowsAtItsBlackbodyRadianceInItsOwnLayer)
{
    const Vec3 c(0.16f, 0.16f, 0.16f);
    const std::string file = frame("ember.vdb", {c}, {Vec3()}, {1200.f});
    RenderSettings s = dark();
    s.points[0].intensity = 3.f;
    const Camera camera(Vec3(c.x, c.y, 1.f), c, kUp, 0.001f, 1, 1);
    const Film film = renderVdbFile(file, s, camera, 1);
    EXPECT_TRUE(film.hasPoints());
    const BlackbodyTable& t = BlackbodyTable::instance();
    const Vec3 expected = t.color(1200.f) * (3.f * t.luminanceRatio(1200.f));
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(expected[a], film.at(0, 0).points[a], 1e-5f + 1e-4f * expected[a]);
    EXPECT_EQ(1.f, film.at(0, 0).alpha);
    EXPECT_NEAR(1.f - (c.z + 0.004f), film.at(0, 0).depth, 1e-4f);  // the sphere's front
    EXPECT_EQ(0.f, film.at(0, 0).scatter.x + film.at(0, 0).emission.x);  // nothing else drew it
}

TEST_F(PointsRenderTest, AMotionBlurredStreakKeepsTheSphereIntegratedRadiance)
{
    // An ember crossing the view at 1.5 m/s; shutter half a frame at 24 fps: a streak of 3.1 cm
    // against a sphere of 0.8 cm.
    const Vec3 c(0.16f, 0.16f, 0.16f);
    const std::string file = frame("streak.vdb", {c}, {Vec3(1.5f, 0.f, 0.f)}, {1500.f});
    RenderSettings s = dark();
    const Camera camera(Vec3(c.x, c.y, 1.f), c, kUp, 4.f, 96, 48);
    const Film sharp = renderVdbFile(file, s, camera, 1);
    s.motionBlur.shutter = 0.5f;
    s.motionBlur.frameSeconds = 1.0 / 24.0;
    const Film blurred = renderVdbFile(file, s, camera, 1);
    const double a = integratedPoints(sharp, camera), b = integratedPoints(blurred, camera);
    EXPECT_NEAR(1.0, b / a, 0.02);
    // The disk's solid angle times its radiance (intensity 1 at 1500 K: luminance 1).
    const double disk = kPi * 0.004 * 0.004 / ((1.0 - 0.16) * (1.0 - 0.16));
    EXPECT_NEAR(1.0, a / (disk * BlackbodyTable::instance().color(1500.f).x), 0.03);
    // The streak spans its path: pixels 0.8 cm either side of the centre (whose rays the sphere
    // covers for its whole diameter: the path runs 1.56 cm either side) are lit, dimmer than the
    // sharp sphere's centre by 2r / (v S).
    const Camera& cam = camera;
    const double metresPerPixel = 2.0 * (1.0 - 0.16) * std::tan(4.0 * kPi / 360.0) / cam.height();
    const int off = int(std::lround(0.008 / metresPerPixel));
    const float centre = sharp.at(48, 24).points.x;
    for (const int x : {48 - off, 48 + off}) {
        EXPECT_GT(blurred.at(x, 24).points.x, 0.f) << "pixel " << x;
        EXPECT_NEAR(0.008f / (1.5f / 48.f), blurred.at(x, 24).points.x / centre, 0.05f) << "pixel " << x;
    }
}

TEST_F(PointsRenderTest, SmokeInFrontAttenuatesAnEmberByExpOfMinusSigmaD)
{
    // Density 1 in voxels z 20..27 (the trilinear profile integrates to 8 voxels: d = 0.08 m).
    const Vec3 c(0.16f, 0.16f, 0.10f);
    const openvdb::CoordBBox slab(openvdb::Coord(0, 0, 20), openvdb::Coord(31, 31, 27));
    const std::string clear = frame("clear.vdb", {c}, {Vec3()}, {1500.f});
    const std::string smoky = frame("smoky.vdb", {c}, {Vec3()}, {1500.f}, false, 1.f, slab);
    RenderSettings s = dark();
    s.volume.densityScale = 6.f;
    s.volume.albedo = Vec3(0.f, 0.f, 0.f);
    const Camera camera(Vec3(c.x, c.y, 1.f), c, kUp, 0.001f, 1, 1);
    const float a = renderVdbFile(clear, s, camera, 1).at(0, 0).points.x;
    const float b = renderVdbFile(smoky, s, camera, 1).at(0, 0).points.x;
    EXPECT_NEAR(std::exp(-6.f * 0.08f), b / a, 0.005f);
}

TEST_F(PointsRenderTest, TheSmokeBehindAFaintStreakKeepsItsDepth)
{
    // Smoke in voxels z 8..15 behind an ember at z = 0.2 m crossing the ray at 60 m/s: the streak
    // covers the ray for 0.008 / (60 / 48) = 0.6% of the shutter, less than the 1% that marks Z.
    const Vec3 c(0.16f, 0.16f, 0.2f);
    const openvdb::CoordBBox slab(openvdb::Coord(0, 0, 8), openvdb::Coord(31, 31, 15));
    const std::string alone = frame("alone.vdb", {}, {}, {}, false, 1.f, slab);
    const std::string streak = frame("streak.vdb", {c}, {Vec3(60.f, 0.f, 0.f)}, {1500.f}, false, 1.f, slab);
    RenderSettings s = dark();
    s.samples = 1;
    s.motionBlur.shutter = 0.5f;
    const Camera camera(Vec3(c.x, c.y, 1.f), c, kUp, 0.001f, 1, 1);
    const PixelValue a = renderVdbFile(alone, s, camera, 1).at(0, 0), b = renderVdbFile(streak, s, camera, 1).at(0, 0);
    ASSERT_TRUE(std::isfinite(a.depth));
    EXPECT_GT(b.points.x, 0.f);  // the streak is there
    // Within one march step (0.5 voxels): the march past the streak samples its own lattice.
    EXPECT_NEAR(a.depth, b.depth, 0.005f) << "the depth is the smoke's, measured from the camera";
}

TEST_F(PointsRenderTest, AWhiteSphereScattersTheSkyAndALight)
{
    const Vec3 c(0.16f, 0.16f, 0.16f);
    const std::string file = frame("foam.vdb", {c}, {Vec3()}, {0.f});
    RenderSettings s = dark();
    s.points[0].blackbody = false;
    s.points[0].intensity = 0.f;
    s.points[0].scatter = Vec3(1.f, 1.f, 1.f);
    s.lights.environment.zenith = s.lights.environment.horizon = Vec3(0.3f, 0.3f, 0.3f);
    const Camera camera(Vec3(c.x, c.y, 1.f), c, kUp, 0.001f, 1, 1);
    EXPECT_NEAR(0.3f, renderVdbFile(file, s, camera, 1).at(0, 0).points.x, 1e-5f);
    // A light from behind the camera: full phase, (2/3) E / pi.
    s.lights.environment = EnvironmentSettings{};
    DirectionalLight l;
    l.direction = Vec3(0.f, 0.f, -1.f);
    l.intensity = 2.f;
    s.lights.directional = {l};
    EXPECT_NEAR(2.f * 2.f / (3.f * kPi), renderVdbFile(file, s, camera, 1).at(0, 0).points.x, 1e-5f);
}

TEST_F(PointsRenderTest, AZUpFrameRendersTheEmbersAsItsYUpTwinAndTheExrHasTheirLayer)
{
    std::vector<Vec3> p, v;
    std::vector<float> k;
    for (int n = 0; n < 200; ++n) {
        p.push_back(Vec3(0.05f + 0.001f * float(n), 0.1f + 0.0007f * float(n % 37), 0.12f + 0.0003f * float(n % 11)));
        v.push_back(Vec3(0.2f, 1.f + 0.01f * float(n % 7), 0.f));
        k.push_back(900.f + 3.f * float(n));
    }
    const std::string yUp = frame("y.vdb", p, v, k, false);
    const std::string zUp = frame("z.vdb", p, v, k, true);
    RenderSettings s = dark();
    s.samples = 2;
    s.motionBlur.shutter = 0.5f;
    const Camera camera(Vec3(0.16f, 0.16f, 1.2f), Vec3(0.16f, 0.16f, 0.16f), kUp, 20.f, 64, 48);
    const Film a = renderVdbFile(yUp, s, camera, 1), b = renderVdbFile(zUp, s, camera, 1);
    double lit = 0.0, worst = 0.0;
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x) {
            lit += a.at(x, y).points.x;
            worst = std::max(worst, double(std::fabs(a.at(x, y).points.x - b.at(x, y).points.x)));
        }
    EXPECT_GT(lit, 1.0);
    EXPECT_LT(worst, 1e-4);  // positions turned there and back in float
    const std::string exr = path("embers.exr");
    writeFrameExr(exr, a, camera, ExrMetadata{});
    auto in = OIIO::ImageInput::open(exr);
    ASSERT_TRUE(in);
    const std::vector<std::string> names = in->spec().channelnames;
    ASSERT_EQ(14u, names.size());
    for (const char* layer : {"points.R", "points.G", "points.B"})
        EXPECT_NE(names.end(), std::find(names.begin(), names.end(), layer)) << layer;
}

TEST_F(PointsRenderTest, BadPointsGridsAndKeysAreNamed)
{
    // A float grid under the points' name.
    const std::string file = path("float.vdb");
    openvdb::FloatGrid::Ptr d = stoke_test::densityBoxes({});
    openvdb::FloatGrid::Ptr e = stoke_test::densityBoxes({});
    e->setName("embers");
    stoke_test::writeGrids(file, {d, e});
    const Camera camera(Vec3(0.f, 0.f, 1.f), Vec3(0.f, 0.f, 0.f), kUp, 20.f, 4, 4);
    try {
        renderVdbFile(file, dark(), camera, 1);
        FAIL() << "rendered";
    } catch (const IoError& err) {
        EXPECT_EQ(file + ": grid 'embers' (render block points.embers) holds float values; points need a points grid "
                         "(an OpenVDB PointDataGrid)",
                  std::string(err.what()));
    }
    const auto error = stoke_test::renderBlockError;
    EXPECT_EQ("s.json: /render/points/embers/radius_m: expected a positive number (m), got -1",
              error("{\"points\": {\"embers\": {\"radius_m\": -1}}}"));
    EXPECT_EQ("s.json: /render/points/foam/glow: unknown key (expected one of: blackbody, color, enabled, intensity, "
              "radius_m, scatter)",
              error("{\"points\": {\"foam\": {\"glow\": 1}}}"));
    EXPECT_EQ("s.json: /render/motion_blur/shutter: expected a number in [0, 2] (frames), got 3",
              error("{\"motion_blur\": {\"shutter\": 3}}"));
    const RenderSettings s = parseRenderSettings(
        "{\"points\": {\"embers\": {\"radius_m\": 0.002}, \"foam\": {\"blackbody\": false, \"scatter\": [1, 1, 1]}},"
        " \"motion_blur\": {\"shutter\": 0.5}}",
        "s.json");
    ASSERT_EQ(2u, s.points.size());
    EXPECT_EQ("embers", s.points[0].grid);
    EXPECT_FLOAT_EQ(0.002f, s.points[0].radius);
    EXPECT_EQ("foam", s.points[1].grid);
    EXPECT_TRUE(s.points[1].scatter.has_value());
    EXPECT_FLOAT_EQ(0.5f, s.motionBlur.shutter);
}

}  // namespace
}  // namespace stoke
