// `stoke bench`: times the standard smoke and fire steps per stage at given resolutions and reports median
// milliseconds, cells per second and effective bandwidth beside a STREAM triad from the same run.
#pragma once

#include <string>
#include <vector>

namespace stoke {

struct BenchOptions {
    std::vector<int> resolutions{64, 128};
    std::vector<std::string> backends{"cpu"};
    int device = 0;          // OpenCL device index
    std::vector<std::string> kinds{"smoke", "fire"};  // the standard steps (without --scene)
    size_t particles = 1000000;  // embers in the particle-advance run; 0 skips it
    int steps = 10;
    int warmupSteps = 3;
    std::string scenePath;   // empty: the built-in standard smoke step
    std::string jsonPath;    // empty: no JSON file
    std::string colliderMesh = "scenes/assets/walker.gltf";  // the character of the collider run; empty skips it
    std::string colliderClip = "Walk";
    bool quiet = false;
};

// Runs the benchmark, prints a table to stdout and writes the JSON if asked. Returns 0.
int runBench(const BenchOptions& options);

}  // namespace stoke
