// Image regression tests: small scenes rendered by `stoke render` and compared with the golden
// EXRs committed under tests/golden/ through `stoke compare`. The caches are synthetic frames
// (render/synthetic_volume.h) written here, and the Blender 3.4 fire frame of the shared assets,
// so that the images depend on the renderer alone, not on the solver as it is tuned.
//
// Thresholds (every channel: RGBA, Z, emission.RGB, scatter.RGB, linear values of order 1):
// a pixel fails when a channel differs by more than kFail = 0.01 and the comparison fails when
// more than kFailPercent = 0.2% of the pixels fail; differences over kWarn = 0.002 are reported.
// The renderer is deterministic, so on one machine the difference is exactly 0; the margin is for
// other compilers and libm versions (a half-float step near 1 is 0.001).
//
// Regenerate the goldens, on purpose only, after a deliberate change to the renderer:
//     cmake --build build --target render_goldens
// (it runs this binary with STOKE_REGENERATE_GOLDENS=1, which writes tests/golden/*.exr instead
// of comparing; review the new PNG previews it prints before committing them).
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "render/synthetic_volume.h"
#include "solver/io/vdb_cache.h"
#include "test_render_support.h"

namespace stoke {
namespace {

using stoke_test::CommandResult;
using stoke_test::goldenPath;
using stoke_test::runStoke;
using stoke_test::scenePath;
using stoke_test::ScratchTest;
namespace fs = std::filesystem;

constexpr const char* kFail = "0.01";
constexpr const char* kWarn = "0.002";
constexpr const char* kFailPercent = "0.2";

bool regenerating()
{
    const char* v = std::getenv("STOKE_REGENERATE_GOLDENS");
    return v && std::string(v) == "1";
}

std::string compareArgs(const std::string& a, const std::string& b)
{
    return "compare '" + a + "' '" + b + "' --fail " + kFail + " --warn " + kWarn + " --failpercent " + kFailPercent;
}

class GoldenTest : public ScratchTest {
protected:
    // Writes synthetic frames first..last of `kind` into DIR/cache/<scene>.000N.vdb (a fire with
    // `motion` has its velocity and embers).
    void writeCache(const std::string& scene, bool fire, int first, int last, int n, bool motion = false)
    {
        fs::create_directories(mDir / "cache");
        for (int f = first; f <= last; ++f) {
            const std::string p = cacheFramePath(mDir.string(), scene, f);
            if (fire)
                writeSyntheticFireFrame(p, n, f, /*zUp=*/false, motion);
            else
                writeSyntheticSmokeFrame(p, n, f);
        }
    }
    // Compares DIR/render/<stem>.exr with tests/golden/<stem>.exr (or replaces the golden).
    void checkAgainstGolden(const std::string& stem)
    {
        const std::string rendered = path("render/" + stem + ".exr"), golden = goldenPath(stem + ".exr");
        ASSERT_TRUE(fs::exists(rendered)) << rendered;
        if (regenerating()) {
            fs::copy_file(rendered, golden, fs::copy_options::overwrite_existing);
            const std::string preview = path("preview/" + stem + ".png");
            const std::string kept = (fs::temp_directory_path() / ("stoke_golden_" + stem + ".png")).string();
            fs::copy_file(preview, kept, fs::copy_options::overwrite_existing);
            std::printf("regenerated %s (preview: %s)\n", golden.c_str(), kept.c_str());
            return;
        }
        ASSERT_TRUE(fs::exists(golden)) << golden << " is missing: run `cmake --build build --target render_goldens`";
        const CommandResult r = runStoke(compareArgs(rendered, golden));
        EXPECT_EQ(0, r.status) << r.output;
        EXPECT_NE(std::string::npos, r.output.find("PASS")) << r.output;
    }
};

TEST_F(GoldenTest, SmokeFramesMatchTheGoldens)
{
    writeCache("render_smoke", false, 1, 3, 40);
    const CommandResult r = runStoke("render '" + scenePath("render_smoke.json") + "' --cache '" + mDir.string() +
                                     "' -q");
    ASSERT_EQ(0, r.status) << r.output;
    for (const char* stem : {"render_smoke.0001", "render_smoke.0002", "render_smoke.0003"}) checkAgainstGolden(stem);
}

TEST_F(GoldenTest, FireFramesMatchTheGoldens)
{
    writeCache("render_fire", true, 1, 2, 48);
    const CommandResult r = runStoke("render '" + scenePath("render_fire.json") + "' --cache '" + mDir.string() +
                                     "' -q");
    ASSERT_EQ(0, r.status) << r.output;
    for (const char* stem : {"render_fire.0001", "render_fire.0002"}) checkAgainstGolden(stem);
}

// Embers (motion-blurred points), the volume's motion blur, a checkered ground and the fire's light,
// all in one frame.
TEST_F(GoldenTest, FeatureFrameMatchesItsGolden)
{
    writeCache("render_features", true, 1, 1, 48, /*motion=*/true);
    const CommandResult r = runStoke("render '" + scenePath("render_features.json") + "' --cache '" +
                                     mDir.string() + "' -q");
    ASSERT_EQ(0, r.status) << r.output;
    checkAgainstGolden("render_features.0001");
}

TEST_F(GoldenTest, BlenderFireFrameMatchesItsGolden)
{
    const std::string vdb = stoke_test::blenderFirePath();
    ASSERT_TRUE(fs::exists(vdb)) << vdb << " (Blender 3.4's fire bake, committed test data)";
    const CommandResult r = runStoke("render '" + scenePath("render_blender.json") + "' --vdb '" + vdb + "' --out '" +
                                     mDir.string() + "' -q");
    ASSERT_EQ(0, r.status) << r.output;
    checkAgainstGolden("blender_fire.0024");
}

// The thresholds can fail: 10% more extinction in the smoke, or a 10% brighter key light, is
// caught against the same golden.
TEST_F(GoldenTest, ThresholdsCatchASmallChangeOfTheVolumeOrTheLight)
{
    if (regenerating()) GTEST_SKIP() << "regenerating the goldens";
    writeCache("render_smoke", false, 2, 2, 40);
    const std::string scene = stoke_test::readText(scenePath("render_smoke.json"));
    auto replaced = [](std::string text, const std::string& from, const std::string& to) {
        const size_t at = text.find(from);
        EXPECT_NE(std::string::npos, at) << from;
        return at == std::string::npos ? text : text.replace(at, from.size(), to);
    };
    write("denser.json", replaced(scene, "\"density_scale\": 14", "\"density_scale\": 15.4"));
    write("brighter.json", replaced(scene, "\"intensity\": 8}", "\"intensity\": 8.8}"));
    for (const char* variant : {"denser", "brighter"}) {
        const std::string out = path(std::string("out_") + variant);
        const CommandResult r = runStoke("render '" + path(std::string(variant) + ".json") + "' --cache '" +
                                         mDir.string() + "' --out '" + out + "' --frames 2 -q");
        ASSERT_EQ(0, r.status) << r.output;
        const CommandResult c = runStoke(compareArgs(out + "/render/render_smoke.0002.exr",
                                                     goldenPath("render_smoke.0002.exr")));
        EXPECT_EQ(2, c.status) << variant << ": " << c.output;
        EXPECT_NE(std::string::npos, c.output.find("FAILURE")) << c.output;
    }
}

// Same inputs, same bytes: one thread and two give pixel-identical frames (per-pixel seeds,
// deterministic bakes), compared with no tolerance at all.
TEST_F(GoldenTest, OneThreadAndTwoGiveIdenticalPixels)
{
    if (regenerating()) GTEST_SKIP() << "regenerating the goldens";
    // The fire, and the frame with every feature (embers, motion blur's sample times, the ground,
    // the fire's light).
    writeCache("render_fire", true, 1, 1, 48);
    writeCache("render_features", true, 1, 1, 48, /*motion=*/true);
    for (const char* name : {"render_fire", "render_features"}) {
        const std::string scene = scenePath(std::string(name) + ".json");
        for (const char* threads : {"1", "2"}) {
            const CommandResult r = runStoke("render '" + scene + "' --cache '" + mDir.string() + "' --out '" +
                                             path(std::string("t") + threads) + "' --threads " + threads + " -q");
            ASSERT_EQ(0, r.status) << r.output;
        }
        const std::string exr = std::string("/render/") + name + ".0001.exr";
        const CommandResult c = runStoke("compare '" + path("t1") + exr + "' '" + path("t2") + exr +
                                         "' --fail 0 --warn 0");
        EXPECT_EQ(0, c.status) << name << ": " << c.output;
        EXPECT_NE(std::string::npos, c.output.find("max error 0 ")) << name << ": " << c.output;
    }
}

}  // namespace
}  // namespace stoke
