// stoke farm against a real one-node Slurm (Debian's slurm-wlm and munge) that the suite starts
// for itself with tests/farm/start_slurm.sh and stops by process id with stop_slurm.sh. A render
// job array of two tasks must give every frame, equal to a local `stoke render` of it through
// `stoke compare`; a task that fails (a cache frame missing) is reported with its log by `stoke
// farm status` and `stoke farm retry` resubmits only it, without redoing the frame it had finished;
// a two-variant wedge simulates and renders to the end, its values in the VDB metadata, and a failed
// variant is resimulated and rendered by retry. When Slurm cannot start, every test fails and says
// why: nothing passes silently.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <regex>

#include "farm_test_support.h"
#include "solver/io/vdb_cache.h"

namespace {
namespace fs = std::filesystem;
using namespace stoke_farm_test;

class FarmSlurmTest : public ::testing::Test {
protected:
    static void SetUpTestSuite()
    {
        sRoot = fs::temp_directory_path() / ("stoke_farm_slurm_" + std::to_string(::getpid()));
        fs::remove_all(sRoot);
        fs::create_directories(sRoot);
        const CommandResult r = runShell(quoted(std::string(STOKE_SOURCE_DIR) + "/tests/farm/start_slurm.sh") + " " +
                                         quoted((sRoot / "slurm").string()) + " stoke");
        sStarted = r.status == 0;
        sStartLog = r.output;
        ::setenv("SLURM_CONF", (sRoot / "slurm/slurm.conf").c_str(), 1);
        ::setenv("STOKE_FARM_JOBS", (sRoot / "registry").c_str(), 1);
    }
    static void TearDownTestSuite()
    {
        // The daemons' process ids, read before they are stopped: none may be left running.
        std::vector<std::pair<std::string, pid_t>> daemons;
        for (const char* d : {"slurmd", "slurmctld", "munged"}) {
            std::ifstream in(sRoot / "slurm/run" / (std::string(d) + ".pid"));
            pid_t pid = 0;
            if (in >> pid && pid > 0) daemons.push_back({d, pid});
        }
        const CommandResult stop = runShell(quoted(std::string(STOKE_SOURCE_DIR) + "/tests/farm/stop_slurm.sh") + " " +
                                            quoted((sRoot / "slurm").string()));
        EXPECT_EQ(stop.status, 0) << stop.output;
        for (const auto& [name, pid] : daemons)
            EXPECT_NE(::kill(pid, 0), 0) << name << " (pid " << pid << ") is still running after stop_slurm.sh";
        fs::remove_all(sRoot);
    }
    void SetUp() override { ASSERT_TRUE(sStarted) << "Slurm could not be started for this test:\n" << sStartLog; }

    static std::string path(const std::string& name) { return (sRoot / name).string(); }

    // The job ids `-q` printed, one a line.
    static std::vector<std::string> ids(const CommandResult& r)
    {
        std::vector<std::string> out;
        std::stringstream s(r.output);
        std::string line;
        while (std::getline(s, line))
            if (!line.empty()) out.push_back(line);
        return out;
    }
    // Waits (at most 120 s) for the job; returns `stoke farm status JOB` once it is finished.
    static CommandResult waitFor(const std::string& job)
    {
        return runStoke("farm status " + job + " --wait --poll 0.3 --timeout 120");
    }

    static fs::path sRoot;
    static bool sStarted;
    static std::string sStartLog;
};
fs::path FarmSlurmTest::sRoot;
bool FarmSlurmTest::sStarted = false;
std::string FarmSlurmTest::sStartLog;

std::string frameName(const std::string& name, int frame)
{
    char buf[16];
    std::snprintf(buf, sizeof buf, ".%04d", frame);
    return name + buf;
}

TEST_F(FarmSlurmTest, RenderArrayEqualsLocalRenderAndRetryRedoesOnlyTheFailedTask)
{
    fs::create_directories(path("render"));
    const std::string scene = writeTinyPlume(path("render"));
    const std::string cache = path("render/out");
    CommandResult r = runStoke("sim " + quoted(scene) + " -q");
    ASSERT_EQ(r.status, 0) << r.output;

    // Frame 3's cache is taken away, so task 2 (frames 3-4) fails on it and still renders frame 4.
    const std::string frame3 = cache + "/cache/" + frameName("tiny", 3) + ".vdb";
    fs::rename(frame3, path("render/held.vdb"));
    r = runStoke("farm render " + quoted(scene) + " --chunk 2 --partition stoke -q");
    ASSERT_EQ(r.status, 0) << r.output;
    ASSERT_EQ(ids(r).size(), 1u) << r.output;
    const std::string job = ids(r)[0];
    r = waitFor(job);
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_NE(r.output.find("2 tasks: 0 pending, 0 running, 1 done, 1 failed"), std::string::npos) << r.output;
    const std::string log2 = cache + "/farm/logs/" + job + "_2.log";
    EXPECT_NE(r.output.find("task 2 (frames 3-4): failed (exit status 1), log " + log2), std::string::npos) << r.output;
    EXPECT_NE(readText(log2).find(frame3 + ": missing cache frame 3"), std::string::npos) << readText(log2);
    const std::string exr4 = cache + "/render/" + frameName("tiny", 4) + ".exr";
    ASSERT_TRUE(fs::exists(exr4));
    const auto frame4Time = fs::last_write_time(exr4);

    // Retry: only task 2 again, frame 4 skipped (its file untouched), frame 3 rendered.
    fs::rename(path("render/held.vdb"), frame3);
    r = runStoke("farm retry " + job + " -q");
    ASSERT_EQ(r.status, 0) << r.output;
    ASSERT_EQ(ids(r).size(), 1u) << r.output;
    const std::string again = ids(r)[0];
    r = waitFor(again);
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("1 task: 0 pending, 0 running, 1 done, 0 failed"), std::string::npos) << r.output;
    const std::string retryLog = readText(cache + "/farm/logs/" + again + "_2.log");
    EXPECT_NE(retryLog.find("frame 4 (2/2) skipped"), std::string::npos) << retryLog;
    EXPECT_EQ(retryLog.find("_1.log"), std::string::npos);
    EXPECT_FALSE(fs::exists(cache + "/farm/logs/" + again + "_1.log")) << "task 1 was resubmitted too";
    EXPECT_EQ(fs::last_write_time(exr4), frame4Time);
    // The first job now says where its failure went, and a second retry has nothing to do.
    r = runStoke("farm status " + job);
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("resubmitted as job " + again), std::string::npos) << r.output;
    r = runStoke("farm retry " + job);
    EXPECT_NE(r.output.find("no failed tasks left to resubmit"), std::string::npos) << r.output;

    // Every frame equals a local render of it.
    r = runStoke("render " + quoted(scene) + " --cache " + quoted(cache) + " --out " + quoted(path("render/local")) +
                 " --no-flipbook -q");
    ASSERT_EQ(r.status, 0) << r.output;
    for (int f = 1; f <= 4; ++f) {
        const std::string farmExr = cache + "/render/" + frameName("tiny", f) + ".exr";
        ASSERT_TRUE(fs::exists(farmExr)) << farmExr;
        r = runStoke("compare " + quoted(farmExr) + " " +
                     quoted(path("render/local/render/" + frameName("tiny", f) + ".exr")));
        EXPECT_EQ(r.status, 0) << r.output;
        EXPECT_NE(r.output.find("max error 0 "), std::string::npos) << "frame " << f << ":\n" << r.output;
    }
}

TEST_F(FarmSlurmTest, WedgeSimulatesAndRendersEachVariantAndRetriesAFailedOne)
{
    fs::create_directories(path("wedge"));
    const std::string scene = writeTinyPlume(path("wedge"), 3);
    const std::string out = path("wedge/out");
    const std::vector<std::string> names = {"tiny_gas.vorticity-0.1", "tiny_gas.vorticity-0.6"};
    // The second variant cannot write its cache: a file stands where its cache folder goes.
    fs::create_directories(out + "/wedge/" + names[1]);
    std::ofstream(out + "/wedge/" + names[1] + "/cache") << "in the way";
    CommandResult r = runStoke("farm wedge " + quoted(scene) + " --set gas.vorticity=0.1,0.6 --then-render -q");
    ASSERT_EQ(r.status, 0) << r.output;
    ASSERT_EQ(ids(r).size(), 2u) << r.output;
    const std::string sim = ids(r)[0], render = ids(r)[1];
    r = waitFor(sim);
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_NE(r.output.find("task 2 (" + names[1] + ": gas.vorticity=0.6): failed (exit status 1), log " + out +
                            "/farm/logs/" + sim + "_2.log"),
              std::string::npos)
        << r.output;
    r = waitFor(render);
    EXPECT_NE(r.output.find("1 done, 0 failed, 1 blocked"), std::string::npos) << r.output;

    fs::remove(out + "/wedge/" + names[1] + "/cache");
    r = runStoke("farm retry " + sim + " -q");
    ASSERT_EQ(r.status, 0) << r.output;
    ASSERT_EQ(ids(r).size(), 2u) << r.output;
    const std::string sim2 = ids(r)[0], render2 = ids(r)[1];
    r = waitFor(render2);
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("1 task: 0 pending, 0 running, 1 done, 0 failed"), std::string::npos) << r.output;
    EXPECT_EQ(waitFor(sim2).status, 0);

    const double vorticity[2] = {0.1, 0.6};
    for (int v = 0; v < 2; ++v) {
        for (int f = 1; f <= 3; ++f) {
            const std::string vdb = out + "/wedge/" + names[v] + "/cache/" + frameName(names[v], f) + ".vdb";
            ASSERT_TRUE(fs::exists(vdb)) << vdb;
            EXPECT_TRUE(fs::exists(out + "/wedge/" + names[v] + "/render/" + frameName(names[v], f) + ".exr"));
            const auto meta = stoke::readVdbMetadata(vdb);
            EXPECT_EQ(meta.at("scene"), names[v]);
            const auto settings = nlohmann::json::parse(meta.at("stoke_settings"));
            EXPECT_NEAR(settings["gas"]["vorticity"].get<double>(), vorticity[v], 1e-6) << vdb;
        }
    }
}

}  // namespace
