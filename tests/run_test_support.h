// What the whole-run tests share: a fresh output folder per test, and reading back what a run wrote
// (a file's bytes, the lines of stats.jsonl).
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "solver/sim/simulation.h"

namespace stoke::test {

// `options` with `cancel` raised at the first substep of `frame`: the run stops in the middle of
// that frame, as Ctrl-C would. `cancel` must outlive the run.
inline RunOptions stoppingDuringFrame(RunOptions options, int frame, std::atomic<bool>* cancel)
{
    options.cancel = cancel;
    options.onProgress = [cancel, frame](const ProgressEvent& ev) {
        if (ev.frame == frame && ev.kind == ProgressEvent::Kind::Substep) *cancel = true;
    };
    return options;
}

// The two runs of a Ctrl-C test: `options` into `outDir`, stopped in the middle of `frame`, then
// resumed there with the same options.
struct StopAndResume {
    RunResult stopped, resumed;
};
inline StopAndResume stopDuringFrameAndResume(const Scene& scene, RunOptions options, int frame,
                                              const std::string& outDir)
{
    options.outDir = outDir;
    std::atomic<bool> cancel{false};
    StopAndResume r;
    r.stopped = runSimulation(scene, stoppingDuringFrame(options, frame, &cancel));
    options.resume = true;
    r.resumed = runSimulation(scene, options);
    return r;
}

inline std::string readBytes(const std::string& path)
{
    std::ifstream is(path, std::ios::binary);
    std::ostringstream ss;
    ss << is.rdbuf();
    return ss.str();
}

// DIR/stats.jsonl, one object a line.
inline std::vector<nlohmann::json> readStats(const std::string& dir)
{
    std::vector<nlohmann::json> out;
    std::ifstream is(dir + "/stats.jsonl");
    std::string line;
    while (std::getline(is, line)) out.push_back(nlohmann::json::parse(line));
    return out;
}

// Flips the low bit of the byte at `offset`, as a bad disk or a torn copy would.
inline void flipByte(const std::string& path, std::streamoff offset)
{
    std::fstream f(path, std::ios::binary | std::ios::in | std::ios::out);
    f.seekg(offset);
    char c = 0;
    f.get(c);
    f.seekp(offset);
    f.put(char(c ^ 1));
}

// The message of the std::exception `f` throws, or "" when it throws none.
template <typename F>
std::string errorMessage(F&& f)
{
    try {
        f();
    } catch (const std::exception& e) {
        return e.what();
    }
    return {};
}

// A folder of its own for each test (named by process and test), removed afterwards.
class RunDirTest : public ::testing::Test {
protected:
    void SetUp() override
    {
        mRoot = std::filesystem::temp_directory_path() /
                ("stoke_run_test_" + std::to_string(::getpid()) + "_" +
                 ::testing::UnitTest::GetInstance()->current_test_info()->test_suite_name() + "_" +
                 ::testing::UnitTest::GetInstance()->current_test_info()->name());
        std::filesystem::remove_all(mRoot);
        std::filesystem::create_directories(mRoot);
    }
    void TearDown() override { std::filesystem::remove_all(mRoot); }
    std::string dir(const std::string& name) const { return (mRoot / name).string(); }
    std::filesystem::path mRoot;
};

}  // namespace stoke::test
