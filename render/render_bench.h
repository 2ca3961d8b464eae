// The render benchmark of `stoke render-bench [--vdb FILE]`: one frame at 1280x720, one
// sample per pixel, one directional light with shadows, best of three, beside OpenVDB's own
// vdb_render on the same file, camera and step when it is on PATH. Without a file it renders a
// synthetic fire frame (synthetic_volume.h).
#pragma once

#include <string>
#include <vector>

namespace stoke {

struct RenderBenchOptions {
    std::string vdbPath;             // empty: a synthetic fire of syntheticResolution^3
    int syntheticResolution = 128;
    int width = 1280, height = 720;
    float stepVoxels = 1.f;          // vdb_render's default primary step
    int repeats = 3;
    std::string imageDir;            // non-empty: keep both images there (stoke.png, vdb_render.png)
    bool quiet = false;
};

struct RenderBenchResult {
    std::string file;
    int width = 0, height = 0;
    float stepVoxels = 0.f;
    double stokeSeconds = 0.0;       // best of the repeats: load + bake + march
    double loadSeconds = 0.0, bakeSeconds = 0.0, marchSeconds = 0.0;  // of the best run
    double vdbRenderSeconds = -1.0;  // best wall time of the vdb_render process; -1 if not run
    std::string vdbRenderCommand;    // what was run, or why not
};

RenderBenchResult runRenderBench(const RenderBenchOptions& options);

struct RenderRequest;

// `stoke render-bench --scene SCENE.json`: one cache frame of the scene rendered with its render
// block (its lights, surfaces, points, blur), then again with each feature it turns on turned off
// in turn, so that each feature's cost is measured in the same run.
struct SceneBenchOptions {
    std::string cacheDir;            // empty: the request's outputDir
    int frame = -1;                  // -1: the last cache frame found in the scene's range
    int samples = 0;                 // 0: the render block's
    int width = 0, height = 0;       // 0: the render block's
    int repeats = 3;
    bool quiet = false;
};

struct FeatureCost {
    std::string name;                // "points", "motion blur", "ground", "fire light", "colliders", "water"
    double withoutSeconds = 0.0;     // best time with this feature off
};

struct SceneBenchResult {
    std::string file;
    int frame = 0, width = 0, height = 0, samples = 0;
    double seconds = 0.0;            // best of the repeats with every feature on: load + bake + march
    double loadSeconds = 0.0, bakeSeconds = 0.0, marchSeconds = 0.0;
    std::vector<FeatureCost> features;  // the features the render block turns on
};

// Throws IoError when the frame is missing.
SceneBenchResult runSceneRenderBench(const RenderRequest& request, const SceneBenchOptions& options);

}  // namespace stoke
