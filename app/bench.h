// `stoke bench`: times the standard smoke and fire steps per stage at given resolutions and reports median
// milliseconds, cells per second and effective bandwidth beside a STREAM triad from the same run.
#pragma once

#include <string>
#include <vector>

#include "solver/sim/scene.h"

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
    // --sparse: the sparse domain's case (bench_sparse.h) instead of the standard steps; with
    // scenePath, that scene on the sparse domain. Without --res, one resolution: 128.
    bool sparse = false;
    double sparseFraction = 0.10;  // grow the sparse case until this fraction of its tiles is active,
    int sparseMaxFrames = 200;     // or for this many frames at most
    // --upres: the up-res case (bench_upres.h) instead. Without --res, one resolution: 128.
    bool upres = false;
    int upresFactor = 2;
    int upresFrames = 24;  // frames the case grows before it is timed
};

// A scene file's step resampled so that its longest axis has `res` cells (its sparse block kept).
Scene resampledScene(const std::string& path, int res);

// The median of a run's timings (0 for none): what every bench table reports.
double median(std::vector<double> v);

// Runs the benchmark, prints a table to stdout and writes the JSON if asked. Returns 0.
int runBench(const BenchOptions& options);

}  // namespace stoke
