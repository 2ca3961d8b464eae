// The renderer's physics against closed forms: Beer-Lambert transmittance through a homogeneous
// slab (camera rays and every kind of baked light), an empty cache giving exactly the background,
// blackbody chromaticities on the Planckian locus, the Henyey-Greenstein phase function's
// normalisation and mean cosine, and the pinhole camera's centre ray through look_at.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "render/blackbody.h"
#include "render/camera.h"
#include "render/lighting.h"
#include "render/phase.h"
#include "render/raymarcher.h"
#include "render/render_job.h"
#include "render/render_settings.h"
#include "render/volume_grid.h"
#include "solver/io/vdb_cache.h"
#include "test_render_support.h"

namespace stoke {
namespace {

using stoke_test::ScratchTest;

// A 48^3 grid of 2 cm voxels (0.96 m) whose voxels k in [kSlabFirst, kSlabLast] hold density 1:
// a slab normal to z, 16 voxels = 0.32 m thick, wall to wall in x and y.
constexpr int kN = 48, kSlabFirst = 16, kSlabLast = 31;
constexpr float kDx = 0.02f;
constexpr float kThicknessM = (kSlabLast - kSlabFirst + 1) * kDx;

void writeSlab(const std::string& path)
{
    GridSpec g{kN, kN, kN, kDx, Vec3(0.f, 0.f, 0.f)};
    Array3f density(kN, kN, kN, 0.f);
    for (int k = kSlabFirst; k <= kSlabLast; ++k)
        for (int j = 0; j < kN; ++j)
            for (int i = 0; i < kN; ++i) density(i, j, k) = 1.f;
    FrameFields f;
    f.grid = g;
    f.scalars = {{"density", &density, 0.f, 0.f}};
    writeFrameVdb(path, f, false, Compression::None);
}

// Settings with nothing but extinction: no lights, a black sky.
RenderSettings extinctionOnly(float sigmaPerM)
{
    RenderSettings s;
    s.volume.densityScale = sigmaPerM;
    s.stepVoxels = 0.5f;
    return s;
}

class SlabTest : public ScratchTest {
protected:
    void SetUp() override
    {
        ScratchTest::SetUp();
        mPath = path("slab.vdb");
        writeSlab(mPath);
    }
    // The transmittance of one camera ray with the given jitter.
    float rayTransmittance(const RenderSettings& s, const Ray& ray, float jitter) const
    {
        const VolumeGrid grid(mPath, VolumeGrid::Request{s.grids, false, false, false});
        const ShadingVolume sv = buildShadingVolume(grid, s, Vec3(0.f, 1.f, 0.f));
        const Camera cam(ray.origin, ray.origin + ray.dir, Vec3(0.f, 1.f, 0.f), 40.f, 8, 8);
        MarchSettings m;
        m.stepVoxels = s.stepVoxels;
        const Raymarcher marcher(grid, sv, s.lights.environment, cam, m);
        VolumeGrid::SpanMarcher spans = grid.spanMarcher();
        return 1.f - marcher.traceRay(ray, jitter, &spans).alpha;
    }
    std::string mPath;
};

// Beer-Lambert: T = exp(-sigma d). Tolerance 0.5% (relative), as the issue asks.
constexpr double kTransmittanceTolerance = 0.005;

TEST_F(SlabTest, CameraRayAlongTheNormalSeesExpOfMinusSigmaD)
{
    const float sigma = 5.f;  // 1/m: optical depth 1.6, T = 0.2019
    const double expected = std::exp(-double(sigma) * kThicknessM);
    const Ray ray{Vec3(0.4713f, 0.5371f, -1.f), Vec3(0.f, 0.f, 1.f)};
    for (float jitter : {0.f, 0.25f, 0.5f, 0.9f}) {
        const double t = rayTransmittance(extinctionOnly(sigma), ray, jitter);
        EXPECT_NEAR(t / expected, 1.0, kTransmittanceTolerance) << "jitter " << jitter << ": T " << t;
    }
}

TEST_F(SlabTest, ObliqueCameraRayAveragedOverJitterSeesExpOfMinusSigmaDOverCos)
{
    // 30 degrees off the normal: the path is d / cos 30. One jitter alone samples the slab's
    // one-voxel ramps unevenly (up to 0.6% here); the jittered samples of a pixel average that out.
    const float sigma = 5.f;
    const float c = std::cos(float(M_PI) / 6.f), s = std::sin(float(M_PI) / 6.f);
    const double expected = std::exp(-double(sigma) * kThicknessM / c);
    const Vec3 dir(s, 0.f, c);
    const Vec3 mid(0.48f, 0.4813f, 0.48f);
    const Ray ray{mid - dir * (1.48f / c), dir};
    double mean = 0.0;
    const int n = 32;
    for (int q = 0; q < n; ++q) mean += rayTransmittance(extinctionOnly(sigma), ray, (q + 0.5f) / n) / n;
    EXPECT_NEAR(mean / expected, 1.0, kTransmittanceTolerance) << "T " << mean;
}

TEST_F(SlabTest, BakedLightsBehindTheSlabAreAttenuatedByExpOfMinusSigmaD)
{
    const float sigma = 5.f;
    RenderSettings s = extinctionOnly(sigma);
    DirectionalLight overhead;  // travels -z: the slab shades the voxels below it
    overhead.direction = Vec3(0.f, 0.f, -1.f);
    const float c = std::cos(float(M_PI) / 6.f), sn = std::sin(float(M_PI) / 6.f);
    DirectionalLight slanted;   // 30 degrees off the normal
    slanted.direction = Vec3(-sn, 0.f, -c);
    PointLight point;           // straight above voxel column (24, 24)
    point.position = Vec3((24 + 0.5f) * kDx, (24 + 0.5f) * kDx, 3.f);
    s.lights.directional = {overhead, slanted};
    s.lights.point = {point};
    const VolumeGrid grid(mPath, VolumeGrid::Request{s.grids, false, false, false});
    const ShadingVolume sv = buildShadingVolume(grid, s, Vec3(0.f, 1.f, 0.f));
    ASSERT_EQ(3u, sv.lights.size());

    // A voxel below the slab (inside the blocks: the topology is dilated to whole 8^3 leaves).
    const float* below = sv.blocks.voxel(24, 24, kSlabFirst - 4);
    const float* above = sv.blocks.voxel(24, 24, kSlabLast + 4);
    const double straight = std::exp(-double(sigma) * kThicknessM);
    const double oblique = std::exp(-double(sigma) * kThicknessM / c);
    EXPECT_NEAR(below[sv.lights[0].channel] / straight, 1.0, kTransmittanceTolerance);
    EXPECT_NEAR(below[sv.lights[1].channel] / oblique, 1.0, kTransmittanceTolerance);
    EXPECT_NEAR(below[sv.lights[2].channel] / straight, 1.0, kTransmittanceTolerance);
    // Above the slab every light arrives whole.
    for (const ShadingLight& l : sv.lights) EXPECT_NEAR(1.f, above[l.channel], 1e-6f);
}

TEST_F(ScratchTest, EmptyCacheRendersExactlyTheBackground)
{
    const std::string file = path("empty.vdb");
    GridSpec g{16, 16, 16, 0.05f, Vec3(0.f, 0.f, 0.f)};
    Array3f density(16, 16, 16, 0.f), temperature(16, 16, 16, 293.15f);
    FrameFields f;
    f.grid = g;
    f.scalars = {{"density", &density, 0.f, 0.f}, {"temperature", &temperature, 293.15f, 0.5f}};
    writeFrameVdb(file, f, false, Compression::Blosc);

    RenderSettings s = defaultRenderSettings();  // a key light, and emission on top
    s.lights.environment.zenith = s.lights.environment.horizon = Vec3(0.31f, 0.47f, 0.73f);
    s.volume.emission.enabled = true;
    s.samples = 3;
    const VolumeGrid grid(file, VolumeGrid::Request{s.grids, true, false, true});
    EXPECT_TRUE(grid.empty());
    const Camera cam(Vec3(0.4f, 0.4f, 2.f), Vec3(0.4f, 0.4f, 0.4f), Vec3(0.f, 1.f, 0.f), 40.f, 24, 16);
    const Film film = renderVdbFile(file, s, cam, 1);
    const std::vector<float> exr = film.exrChannels(1.f);
    const std::vector<unsigned char> png = film.previewSrgb(1.f);
    const unsigned char bg[3] = {(unsigned char)std::lround(255.f * srgbEncode(0.31f)),
                                 (unsigned char)std::lround(255.f * srgbEncode(0.47f)),
                                 (unsigned char)std::lround(255.f * srgbEncode(0.73f))};
    for (int y = 0; y < film.height(); ++y) {
        for (int x = 0; x < film.width(); ++x) {
            const size_t n = size_t(x + film.width() * y);
            const PixelValue& p = film.at(x, y);
            ASSERT_EQ(0.f, p.alpha) << x << "," << y;
            ASSERT_TRUE(std::isinf(p.depth));
            for (int c = 0; c < Film::kExrChannels; ++c)
                if (c != 4) {
                    ASSERT_EQ(0.f, exr[n * Film::kExrChannels + size_t(c)]) << "channel " << c;
                }
            for (int c = 0; c < 3; ++c) {
                ASSERT_EQ(s.lights.environment.zenith[c], p.background[c]);
                ASSERT_EQ(bg[c], png[3 * n + size_t(c)]);
            }
        }
    }
}

// Krystek's rational fit of the Planckian locus in CIE 1960 uv (J. Opt. Soc. Am. A 2(9), 1985),
// good to about 1e-4 from 1000 K to 15000 K: an independent reference for the renderer's Planck x
// CIE 1931 integral.
void krystekXy(double t, double* x, double* y)
{
    const double u = (0.860117757 + 1.54118254e-4 * t + 1.28641212e-7 * t * t) /
                     (1.0 + 8.42420235e-4 * t + 7.08145163e-7 * t * t);
    const double v = (0.317398726 + 4.22806245e-5 * t + 4.20481691e-8 * t * t) /
                     (1.0 - 2.89741816e-5 * t + 1.61456053e-7 * t * t);
    const double d = 2.0 * u - 8.0 * v + 4.0;
    *x = 3.0 * u / d;
    *y = 2.0 * v / d;
}

TEST(Blackbody, ChromaticityLiesOnThePlanckianLocusFrom1000To10000K)
{
    for (double t = 1000.0; t <= 10000.0; t += 100.0) {
        double x = 0, y = 0, rx = 0, ry = 0;
        xyChromaticity(blackbodyXyz(t), &x, &y);
        krystekXy(t, &rx, &ry);
        EXPECT_LT(std::hypot(x - rx, y - ry), 0.002)
            << t << " K: (" << x << ", " << y << ") vs (" << rx << ", " << ry << ")";
    }
}

TEST(Blackbody, FifteenHundredKelvinIsDeepOrangeAndSixtyFiveHundredNearWhite)
{
    const BlackbodyTable& table = BlackbodyTable::instance();
    const Vec3 c1500 = table.color(1500.f), c6500 = table.color(6500.f);
    // Deep orange: red dominates, green well below it, almost no blue.
    EXPECT_GT(c1500.x, 2.f * c1500.y);
    EXPECT_LT(c1500.z, 0.05f * c1500.x);
    // Near white: the channels within 10% of each other.
    const float hi = std::max(c6500.x, std::max(c6500.y, c6500.z)), lo = std::min(c6500.x, std::min(c6500.y, c6500.z));
    EXPECT_LT((hi - lo) / hi, 0.1f) << c6500.x << " " << c6500.y << " " << c6500.z;
    // Unit luminance (Rec.709 Y weights) where no channel was clipped.
    EXPECT_NEAR(1.0, 0.2126 * c6500.x + 0.7152 * c6500.y + 0.0722 * c6500.z, 1e-3);
    // Brighter when hotter: 2000 K against the 1500 K reference, by Planck's law at 555 nm within 25%.
    const double planckRatio = planckRadiance(555.0, 2000.0) / planckRadiance(555.0, 1500.0);
    EXPECT_NEAR(table.luminanceRatio(2000.f) / planckRatio, 1.0, 0.25);
    EXPECT_FLOAT_EQ(1.f, table.luminanceRatio(1500.f));
    EXPECT_EQ(0.f, table.luminanceRatio(0.f));
}

TEST(HenyeyGreenstein, IntegratesToOneOverTheSphereWithMeanCosineG)
{
    for (float g : {-0.9f, -0.5f, 0.f, 0.3f, 0.8f, 0.95f}) {
        // 2 pi times the integral over cos theta in [-1, 1], midpoint rule on 200000 intervals.
        const int n = 200000;
        double total = 0.0, meanCos = 0.0;
        for (int q = 0; q < n; ++q) {
            const double mu = -1.0 + (q + 0.5) * 2.0 / n;
            const double p = henyeyGreenstein(float(mu), g) * 2.0 / n * 2.0 * M_PI;
            total += p;
            meanCos += p * mu;
        }
        EXPECT_NEAR(1.0, total, 1e-4) << "g " << g;
        EXPECT_NEAR(double(g), meanCos, 1e-3) << "g " << g;
    }
}

// The distance from `p` to the ray's line, relative to the distance along it.
double missRatio(const Ray& r, const Vec3& p)
{
    const Vec3 d = p - r.origin;
    return double(length(cross(d, r.dir))) / double(length(d));
}

TEST(Camera, TheImageCentresRayHitsLookAt)
{
    struct Case {
        Vec3 position, lookAt, up;
        float fov;
        int w, h;
    };
    const Case cases[] = {
        {{0.5f, 0.5f, 3.f}, {0.5f, 0.5f, 0.5f}, {0.f, 1.f, 0.f}, 40.f, 96, 72},
        {{-3.f, 2.f, 7.f}, {0.2f, 0.9f, -0.4f}, {0.f, 1.f, 0.f}, 25.f, 97, 73},
        {{1.f, -4.f, 1.5f}, {1.f, 1.f, 1.f}, {0.f, 0.f, 1.f}, 60.f, 1280, 720},   // Blender's Z up
        {{100.f, 40.f, -250.f}, {0.f, 0.f, 0.f}, {0.1f, 1.f, 0.f}, 10.f, 31, 200},
    };
    for (const Case& c : cases) {
        const Camera cam(c.position, c.lookAt, c.up, c.fov, c.w, c.h);
        const Ray r = cam.ray(0.5f * c.w, 0.5f * c.h);
        EXPECT_LT(missRatio(r, c.lookAt), 1e-6) << c.w << "x" << c.h;
        EXPECT_GT(dot(r.dir, c.lookAt - c.position), 0.f);
        EXPECT_NEAR(1.f, length(r.dir), 1e-6f);
        // The top edge's centre ray makes half the vertical field of view with the view axis.
        const Ray top = cam.ray(0.5f * c.w, 0.f);
        EXPECT_NEAR(0.5 * c.fov, std::acos(double(dot(top.dir, cam.forward()))) * 180.0 / M_PI, 1e-3);
    }
    // A render block that gives only look_at keeps the framing distance and still aims there.
    CameraSettings only;
    only.lookAt = Vec3(0.3f, 0.8f, 0.1f);
    const Camera framed = makeCamera(only, Vec3(0.f, 0.f, 0.f), Vec3(1.f, 2.f, 1.f), "scene.json");
    EXPECT_LT(missRatio(framed.ray(0.5f * framed.width(), 0.5f * framed.height()), *only.lookAt), 1e-6);
    // Without either, the camera frames the box from +z and aims at its centre.
    const Camera box = makeCamera(CameraSettings{}, Vec3(0.f, 0.f, 0.f), Vec3(1.f, 2.f, 1.f), "scene.json");
    EXPECT_LT(missRatio(box.ray(0.5f * box.width(), 0.5f * box.height()), Vec3(0.5f, 1.f, 0.5f)), 1e-6);
    EXPECT_GT(box.position().z, 1.f);
}

}  // namespace
}  // namespace stoke
