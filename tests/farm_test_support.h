// Shared by the farm tests: running a command line and reading its output, and the tiny plume
// (scenes/plume.json at 0.25 m voxels, 8x12x8 cells, frames 1-4, 48x32 pixels, 1 sample).
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

namespace stoke_farm_test {

struct CommandResult {
    int status = -1;
    std::string output;  // stdout and stderr together
};

// Runs a shell command line, stdout and stderr together.
inline CommandResult runShell(const std::string& command)
{
    CommandResult r;
    FILE* p = popen((command + " 2>&1").c_str(), "r");
    if (!p) return r;
    std::array<char, 4096> buf;
    size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
    const int st = pclose(p);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return r;
}

inline std::string quoted(const std::string& s) { return "'" + s + "'"; }

inline CommandResult runStoke(const std::string& args) { return runShell(quoted(STOKE_BINARY) + " " + args); }

inline std::string readText(const std::string& path)
{
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// Writes the tiny plume to DIR/tiny.json (output.dir DIR/out) and returns its path.
inline std::string writeTinyPlume(const std::string& dir, int lastFrame = 4)
{
    std::ifstream in(std::string(STOKE_SOURCE_DIR) + "/scenes/plume.json");
    nlohmann::ordered_json s = nlohmann::ordered_json::parse(in);
    s["name"] = "tiny";
    s["domain"]["voxel_size"] = 0.25;
    s["time"]["end_frame"] = lastFrame;
    s["output"]["dir"] = dir + "/out";
    s["render"]["camera"]["resolution"] = {48, 32};
    s["render"]["samples"] = 1;
    const std::string path = dir + "/tiny.json";
    std::ofstream(path) << s.dump(2);
    return path;
}

}  // namespace stoke_farm_test
