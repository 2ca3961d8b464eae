// stoke farm without a cluster: the batch scripts it generates (run by bash as a Slurm task would
// run them, with a stand-in stoke that prints its arguments), --set parsing and validation, and the
// command line's refusals before anything is submitted. The runs on a real Slurm are in
// test_farm_slurm.cpp.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "app/farm/batch_script.h"
#include "app/farm/job_record.h"
#include "app/farm/slurm.h"
#include "app/farm/wedge.h"
#include "farm_test_support.h"
#include "solver/core/errors.h"

namespace {
namespace fs = std::filesystem;
using namespace stoke::farm;
using namespace stoke_farm_test;
using Json = nlohmann::ordered_json;

class FarmTest : public ::testing::Test {
protected:
    void SetUp() override
    {
        mDir = fs::temp_directory_path() / ("stoke_farm_unit_" + std::to_string(::getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(mDir);
        fs::create_directories(mDir);
    }
    void TearDown() override { fs::remove_all(mDir); }
    std::string path(const std::string& name) const { return (mDir / name).string(); }

    // An executable that prints each argument on its own line into DIR/<name>.args.
    std::string fakeProgram(const std::string& name)
    {
        const std::string p = path(name);
        std::ofstream(p) << "#!/bin/bash\nfor a in \"$@\"; do printf '%s\\n' \"$a\"; done > "
                         << quoted(path(name + ".args")) << "\n";
        ::chmod(p.c_str(), 0755);
        return p;
    }
    fs::path mDir;
};

TEST_F(FarmTest, ChunksCoverTheRangeOnce)
{
    EXPECT_EQ(chunkCount(1, 48, 10), 5);
    EXPECT_EQ(chunkCount(1001, 1001, 4), 1);
    EXPECT_EQ(chunkFrames(1, 48, 10, 5), std::make_pair(41, 48));
    int next = 7;
    for (int t = 1; t <= chunkCount(7, 30, 4); ++t) {
        const auto [a, b] = chunkFrames(7, 30, 4, t);
        EXPECT_EQ(a, next);
        EXPECT_LE(b - a, 3);
        next = b + 1;
    }
    EXPECT_EQ(next, 31);
    EXPECT_EQ(arraySpec({5, 3, 4, 9, 1, 3}), "1,3-5,9");
}

TEST_F(FarmTest, ScriptHasTheArrayPartitionAndLogDirectives)
{
    ArrayScript s;
    s.title = "test";
    s.slurm.partition = "fx";
    s.slurm.jobName = "stoke-render-plume";
    s.slurm.cpusPerTask = 4;
    s.slurm.timeLimit = "2:00:00";
    s.slurm.sbatchArgs = {"--mem=16G"};
    s.slurm.setup = {"module load stoke"};
    s.taskCount = 5;
    s.logPattern = "/farm dir/logs/%A_%a.log";
    s.stateDir = "/farm dir/state";
    s.body = "cmd=(true)\n";
    const std::string text = batchScriptText(s);
    EXPECT_EQ(text.rfind("#!/bin/bash\n", 0), 0u);
    for (const char* line : {"#SBATCH --array=1-5\n", "#SBATCH --partition=fx\n", "#SBATCH --cpus-per-task=4\n",
                             "#SBATCH --time=2:00:00\n", "#SBATCH --job-name=stoke-render-plume\n",
                             "#SBATCH --output=\"/farm dir/logs/%A_%a.log\"\n", "#SBATCH --mem=16G\n",
                             "\nmodule load stoke\n"})
        EXPECT_NE(text.find(line), std::string::npos) << line << " missing from:\n" << text;
    // Every directive comes before the first command, or sbatch ignores it.
    EXPECT_LT(text.rfind("#SBATCH"), text.find("set -u"));
}

TEST_F(FarmTest, ShellQuotingSurvivesBash)
{
    const std::string odd = "it's a \"scene\" $HOME `x` \\ ; *.json";
    const CommandResult r = runShell("printf '%s' " + shellQuote(odd));
    EXPECT_EQ(r.output, odd);
    EXPECT_EQ(shellQuote("/plain/path-1.json"), "/plain/path-1.json");
}

// The render script run by bash as Slurm would run task 3: frames 5-6 of 1-7 in chunks of 2, and
// the exit status recorded in the state folder.
TEST_F(FarmTest, RenderTaskRendersItsChunkAndRecordsItsExit)
{
    const std::string fake = fakeProgram("stoke");
    ArrayScript s;
    s.title = "test";
    s.taskCount = chunkCount(1, 7, 2);
    s.logPattern = path("logs/%A_%a.log");
    s.stateDir = path("state");
    s.body = renderTaskBody(fake, "/scenes/my plume.json", {"--cache", "/c", "--spp", "4"}, 1, 7, 2);
    std::ofstream(path("job.sh")) << batchScriptText(s);
    EXPECT_EQ(s.taskCount, 4);
    CommandResult r =
        runShell("SLURM_ARRAY_JOB_ID=77 SLURM_ARRAY_TASK_ID=3 SLURM_CPUS_PER_TASK=2 bash " + quoted(path("job.sh")));
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_EQ(readText(path("stoke.args")),
              "render\n/scenes/my "
              "plume.json\n--cache\n/c\n--spp\n4\n--frames\n5-6\n--skip-existing\n--no-flipbook\n--share-out\n"
              "--threads\n2\n");
    EXPECT_EQ(readText(path("state/77_3.exit")), "0\n");
    // The last chunk is cut at the range's end; a task outside the array is refused.
    r = runShell("SLURM_ARRAY_JOB_ID=77 SLURM_ARRAY_TASK_ID=4 bash " + quoted(path("job.sh")));
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(readText(path("stoke.args")).find("--frames\n7-7\n"), std::string::npos);
    r = runShell("SLURM_ARRAY_JOB_ID=77 SLURM_ARRAY_TASK_ID=5 bash " + quoted(path("job.sh")));
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.output.find("stoke farm: this job has tasks 1 to 4, not 5"), std::string::npos) << r.output;
}

TEST_F(FarmTest, FailedTaskRecordsItsExitStatus)
{
    ArrayScript s;
    s.title = "test";
    s.taskCount = 1;
    s.logPattern = path("logs/%A_%a.log");
    s.stateDir = path("state");
    s.body = "cmd=(bash -c 'exit 3')\n";
    std::ofstream(path("job.sh")) << batchScriptText(s);
    const CommandResult r = runShell("SLURM_ARRAY_JOB_ID=9 SLURM_ARRAY_TASK_ID=1 bash " + quoted(path("job.sh")));
    EXPECT_EQ(r.status, 3);
    EXPECT_EQ(readText(path("state/9_1.exit")), "3\n");
}

// A wedge simulation task resumes when its checkpoint exists, so a retry keeps finished frames.
TEST_F(FarmTest, WedgeSimTaskPicksItsVariantAndResumes)
{
    const std::string fake = fakeProgram("stoke");
    ArrayScript s;
    s.title = "test";
    s.taskCount = 2;
    s.logPattern = path("logs/%A_%a.log");
    s.stateDir = path("state");
    s.body = wedgeTaskBody(fake, "sim", {"/w/a.json", "/w/b.json"}, "--out", {path("a"), path("b")}, {}, {"a", "b"});
    std::ofstream(path("job.sh")) << batchScriptText(s);
    CommandResult r = runShell("SLURM_ARRAY_JOB_ID=5 SLURM_ARRAY_TASK_ID=2 bash " + quoted(path("job.sh")));
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_EQ(readText(path("stoke.args")), "sim\n/w/b.json\n--out\n" + path("b") + "\n--threads\n1\n");
    fs::create_directories(path("b/checkpoint"));
    std::ofstream(path("b/checkpoint/b.ckpt")) << "x";
    r = runShell("SLURM_ARRAY_JOB_ID=5 SLURM_ARRAY_TASK_ID=2 bash " + quoted(path("job.sh")));
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_EQ(readText(path("stoke.args")), "sim\n/w/b.json\n--out\n" + path("b") + "\n--threads\n1\n--resume\n");
}

TEST_F(FarmTest, SetOptionParsing)
{
    const WedgeAxis a = parseSetOption("gas.vorticity=0.1,0.3,0.6");
    EXPECT_EQ(a.key, "gas.vorticity");
    EXPECT_EQ(a.values, (std::vector<std::string>{"0.1", "0.3", "0.6"}));
    auto message = [](const std::string& text) {
        try {
            parseSetOption(text);
        } catch (const stoke::UsageError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_EQ(message("gas.vorticity"), "--set gas.vorticity: expected KEY=V1[,V2...] (e.g. gas.vorticity=0.1,0.3)");
    EXPECT_EQ(message("gas.vorticity=0.1,,0.3"), "--set gas.vorticity=0.1,,0.3: empty value in the list");
    EXPECT_EQ(message("a=1,1"), "--set a=1,1: the value 1 is listed twice");
}

TEST_F(FarmTest, WedgeMakesEveryCombinationWithTypedValues)
{
    const std::string scene = writeTinyPlume(mDir.string());
    const Json base = Json::parse(readText(scene));
    const std::vector<WedgeVariant> v =
        planWedge(base, scene,
                  {parseSetOption("gas.vorticity=0.1,0.6"), parseSetOption("sources.0.noise.seed=1,2,3"),
                   parseSetOption("gas.advection=semi-lagrangian")},
                  path("out/wedge"));
    ASSERT_EQ(v.size(), 6u);
    EXPECT_EQ(v[0].name, "tiny_gas.vorticity-0.1_sources.0.noise.seed-1_gas.advection-semi-lagrangian");
    EXPECT_EQ(v[5].name, "tiny_gas.vorticity-0.6_sources.0.noise.seed-3_gas.advection-semi-lagrangian");
    EXPECT_EQ(v[4].scenePath, path("out/wedge/" + v[4].name + ".json"));
    EXPECT_EQ(v[4].scene["name"], v[4].name);
    EXPECT_EQ(v[4].scene["output"]["dir"], path("out/wedge/" + v[4].name));
    EXPECT_DOUBLE_EQ(v[4].scene["gas"]["vorticity"].get<double>(), 0.6);
    EXPECT_TRUE(v[4].scene["sources"][0]["noise"]["seed"].is_number_integer());
    EXPECT_EQ(v[4].scene["sources"][0]["noise"]["seed"], 2);
    EXPECT_EQ(v[4].labels, (std::vector<std::string>{"gas.vorticity=0.6", "sources.0.noise.seed=2",
                                                     "gas.advection=semi-lagrangian"}));
    writeWedgeScenes(v);
    EXPECT_EQ(Json::parse(readText(v[4].scenePath)), v[4].scene);
}

TEST_F(FarmTest, WedgeRefusesUnknownKeysAndWrongTypesNamingTheKey)
{
    const std::string scene = writeTinyPlume(mDir.string());
    const Json base = Json::parse(readText(scene));
    auto message = [&](const std::string& set) {
        try {
            planWedge(base, scene, {parseSetOption(set)}, path("w"));
        } catch (const std::exception& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_EQ(message("gas.vortcity=0.1"),
              "--set gas.vortcity: unknown key: " + scene +
                  " has no \"vortcity\" in gas (it has the keys advection, ambient_temperature, buoyancy, vorticity, "
                  "viscosity, dissipation); the key must be written in the scene");
    EXPECT_EQ(message("sources.2.density=1"), "--set sources.2.density: unknown key: sources in " + scene +
                                                  " is an array of 1 (indices 0 to 0), not \"2\"");
    EXPECT_EQ(message("gas.vorticity=strong"),
              "--set gas.vorticity=strong: wrong type: expected a number (the scene has 0.3), got \"strong\"");
    EXPECT_EQ(message("time.end_frame=2.5"),
              "--set time.end_frame=2.5: wrong type: expected an integer (the scene has 4), got \"2.5\"");
    EXPECT_EQ(message("output.half=true"),
              "--set output.half: the wedge sets the name and output of each variant itself");
    EXPECT_EQ(message("gas.buoyancy=1"),
              "--set gas.buoyancy: the scene's value is an object; --set takes keys that hold a number, a boolean or a "
              "string");
    // A value of the right type that the scene loader refuses is reported by the loader, with the
    // variant's file and the JSON pointer.
    EXPECT_NE(message("gas.vorticity=-1").find("tiny_gas.vorticity--1.json: /gas/vorticity: expected a number >= 0"),
              std::string::npos)
        << message("gas.vorticity=-1");
}

// The command line: --dry-run prints the script and writes nothing; bad --set values and a missing
// sbatch are refused before anything is submitted (a stand-in sbatch records any call).
TEST_F(FarmTest, CommandLineRefusesBeforeSubmitting)
{
    const std::string scene = writeTinyPlume(mDir.string());
    const CommandResult dry =
        runStoke("farm render " + quoted(scene) + " --frames 1-4 --chunk 2 --partition fx --dry-run");
    ASSERT_EQ(dry.status, 0) << dry.output;
    EXPECT_NE(dry.output.find("#SBATCH --array=1-2\n#SBATCH --partition=fx\n"), std::string::npos) << dry.output;
    EXPECT_NE(dry.output.find("#SBATCH --output=" + path("out/farm/logs/%A_%a.log")), std::string::npos) << dry.output;
    EXPECT_FALSE(fs::exists(path("out/farm")));

    fs::create_directories(path("bin"));
    const std::string sbatch = fakeProgram("bin/sbatch");
    const std::string withFake = "PATH=" + quoted(path("bin") + ":/usr/bin:/bin") + " ";
    CommandResult r = runShell(withFake + quoted(STOKE_BINARY) + " farm wedge " + quoted(scene) +
                               " --set gas.vorticity=0.1 --set gas.vortcity=0.2");
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.output.find("stoke: error: --set gas.vortcity: unknown key:"), std::string::npos) << r.output;
    r = runShell(withFake + quoted(STOKE_BINARY) + " farm wedge " + quoted(scene) + " --set gas.vorticity=0.1,lots");
    EXPECT_NE(r.output.find("stoke: error: --set gas.vorticity=lots: wrong type: expected a number"), std::string::npos)
        << r.output;
    EXPECT_FALSE(fs::exists(path("bin/sbatch.args"))) << "sbatch was called";
    EXPECT_FALSE(fs::exists(path("out/wedge")));

    r = runShell("PATH=" + quoted(path("nowhere")) + " " + quoted(STOKE_BINARY) + " farm render " + quoted(scene) +
                 " --frames 1-2");
    EXPECT_EQ(r.status, 1);
    EXPECT_EQ(r.output, "stoke: error: sbatch not found on PATH: is this a Slurm submit host?\n");
    r = runShell("STOKE_FARM_JOBS=" + quoted(path("jobs")) + " " + quoted(STOKE_BINARY) + " farm status 4242");
    EXPECT_EQ(r.output, "stoke: error: no stoke farm record of job 4242 (looked for " + path("jobs") +
                            "/4242.json; pass --dir with the job's output folder, or set STOKE_FARM_JOBS)\n");
}

// What a retried render task relies on: --skip-existing leaves whole frames alone and renders the
// missing one, and --no-flipbook makes no mp4.
TEST_F(FarmTest, RenderSkipsFramesAlreadyRendered)
{
    const std::string scene = writeTinyPlume(mDir.string(), 2);
    CommandResult r = runStoke("sim " + quoted(scene) + " -q");
    ASSERT_EQ(r.status, 0) << r.output;
    r = runStoke("render " + quoted(scene) + " --no-flipbook");
    ASSERT_EQ(r.status, 0) << r.output;
    const std::string exr1 = path("out/render/tiny.0001.exr"), exr2 = path("out/render/tiny.0002.exr");
    const auto time1 = fs::last_write_time(exr1);
    const std::string bytes1 = readText(exr1);
    fs::remove(exr2);
    r = runStoke("render " + quoted(scene) + " --skip-existing --no-flipbook");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("frame 1 (1/2) skipped: " + exr1 + " exists"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("stoke: skipped 1 frame already rendered (--skip-existing)"), std::string::npos)
        << r.output;
    EXPECT_EQ(fs::last_write_time(exr1), time1);
    EXPECT_EQ(readText(exr1), bytes1);
    EXPECT_TRUE(fs::exists(exr2));
    EXPECT_FALSE(fs::exists(path("out/preview/tiny.mp4")));
}

TEST_F(FarmTest, HelpListsEveryFlag)
{
    const CommandResult render = runStoke("farm render --help");
    for (const char* flag : {"--cache", "--out", "--frames", "--chunk", "--partition", "--cpus-per-task", "--time",
                             "--job-name", "--sbatch-arg", "--setup", "--stoke", "--spp", "--resolution", "--dry-run"})
        EXPECT_NE(render.output.find(flag), std::string::npos) << flag;
    const CommandResult wedge = runStoke("farm wedge --help");
    for (const char* flag : {"--set", "--then-render", "--frames", "--out", "--dry-run"})
        EXPECT_NE(wedge.output.find(flag), std::string::npos) << flag;
    const CommandResult status = runStoke("farm status --help");
    for (const char* flag : {"--wait", "--poll", "--timeout", "--json", "--dir"})
        EXPECT_NE(status.output.find(flag), std::string::npos) << flag;
    EXPECT_NE(runStoke("farm retry --help").output.find("--dry-run"), std::string::npos);
}

TEST_F(FarmTest, JobRecordRoundTrips)
{
    ::setenv("STOKE_FARM_JOBS", path("registry").c_str(), 1);
    JobRecord r;
    r.jobId = "123";
    r.kind = "render";
    r.title = "render tiny frames 1-4, 2 per task";
    r.scriptPath = path("farm/jobs/x.sh");
    r.farmDir = path("farm");
    r.logPattern = path("farm/logs/%A_%a.log");
    r.tasks = {1, 2};
    r.taskLabels = {"frames 1-2", "frames 3-4"};
    r.retriedIn = {{2, "130"}};
    saveJobRecord(r);
    const JobRecord a = loadJobRecord("123", ""), b = loadJobRecord("123", mDir.string());
    for (const JobRecord& x : {a, b}) {
        EXPECT_EQ(x.tasks, r.tasks);
        EXPECT_EQ(x.taskLabels, r.taskLabels);
        EXPECT_EQ(x.retriedIn, r.retriedIn);
        EXPECT_EQ(taskLogPath(x, 2), path("farm/logs/123_2.log"));
        EXPECT_EQ(taskExitPath(x, 2), path("farm/state/123_2.exit"));
    }
    ::unsetenv("STOKE_FARM_JOBS");
}

}  // namespace
