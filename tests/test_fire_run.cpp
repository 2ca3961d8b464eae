// Whole fire runs: the shipped campfire, coarsened, burns, makes embers, gives the same bytes twice,
// and a run cut in the middle of a frame and resumed equals the straight run, embers included.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "solver/io/vdb_cache.h"
#include "solver/sim/checkpoint.h"
#include "solver/sim/scene_loader.h"
#include "solver/sim/simulation.h"
#include "tests/run_test_support.h"
#include "tests/sim_test_scenes.h"

namespace fs = std::filesystem;

namespace stoke {
namespace {

using test::readBytes;
using test::readStats;

using test::coarseCampfire;

using FireRun = test::RunDirTest;

TEST_F(FireRun, CampfireBurnsMakesEmbersAndGivesTheSameBytesTwice)
{
    const Scene sc = coarseCampfire();
    RunOptions o;
    o.lastFrame = 6;
    o.outDir = dir("a");
    runSimulation(sc, o);
    o.outDir = dir("b");
    runSimulation(sc, o);
    for (int f = 1; f <= 6; ++f) {
        const std::string a = readBytes(cacheFramePath(dir("a"), sc.name, f));
        ASSERT_FALSE(a.empty());
        EXPECT_EQ(a, readBytes(cacheFramePath(dir("b"), sc.name, f))) << "frame " << f;
    }
    const auto stats = readStats(dir("a"));
    ASSERT_EQ(6u, stats.size());
    // The logs burn from the first frames on, and what burns throws embers.
    EXPECT_GT(stats.back()["fuel_burned"].get<double>(), 0.0);
    EXPECT_GT(stats.back()["ember_count"].get<size_t>(), 10u);
    EXPECT_GT(stats.back()["total_density"].get<double>(), stats.front()["total_density"].get<double>());
    // Projection still leaves only the prescribed (expansion) divergence, to the solver's tolerance.
    for (const auto& s : stats) EXPECT_LT(s["divergence_max"].get<double>(), 0.05) << s["frame"];
}

TEST_F(FireRun, InterruptedAndResumedCampfireEqualsStraightRun)
{
    Scene sc = coarseCampfire();
    sc.time.cfl = 0.5f;  // several substeps a frame, so that the cut falls inside frame 4
    RunOptions straight;
    straight.outDir = dir("straight");
    straight.lastFrame = 5;
    runSimulation(sc, straight);

    const test::StopAndResume runs = test::stopDuringFrameAndResume(sc, straight, 4, dir("resumed"));
    EXPECT_TRUE(runs.stopped.cancelled);
    EXPECT_EQ(5, runs.resumed.lastCompleteFrame);
    for (int f = 1; f <= 5; ++f)
        EXPECT_EQ(readBytes(cacheFramePath(dir("straight"), sc.name, f)),
                  readBytes(cacheFramePath(dir("resumed"), sc.name, f)))
            << "frame " << f;
    const auto a = readStats(dir("straight")), b = readStats(dir("resumed"));
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(a.back()["ember_count"], b.back()["ember_count"]);
    EXPECT_GT(a.back()["ember_count"].get<size_t>(), 0u);
}

}  // namespace
}  // namespace stoke
