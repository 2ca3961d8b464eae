// The render benchmark (see render_bench.h). Both renderers get the same file, camera (vdb_render
// takes a horizontal field of view, ours is vertical: converted), light direction and primary step
// in voxels; vdb_render keeps its own shadow step (3 voxels) and single-scattering model. Its time
// is the wall time of the whole process (file read, render, image write); ours is read + bake +
// march, without the image write.
#include "render/render_bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <fcntl.h>

#include "render/camera.h"
#include "render/exr_output.h"
#include "render/level_set_tracer.h"
#include "render/render_job.h"
#include "render/synthetic_volume.h"
#include "render/volume_grid.h"
#include "solver/core/errors.h"
#include "solver/io/atomic_file.h"
#include "solver/io/vdb_cache.h"

extern char** environ;

namespace stoke {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

// Runs argv, output discarded; returns the wall time in seconds, or -1 when it failed.
double timeProcess(const std::vector<std::string>& args)
{
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
    const auto t0 = Clock::now();
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, args[0].c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    int status = 0;
    if (rc != 0 || waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return -1.0;
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string joined(const Vec3& v)
{
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.6g,%.6g,%.6g", v.x, v.y, v.z);
    return buf;
}

}  // namespace

RenderBenchResult runRenderBench(const RenderBenchOptions& o)
{
    RenderBenchResult r;
    r.width = o.width;
    r.height = o.height;
    r.stepVoxels = o.stepVoxels;
    std::string file = o.vdbPath;
    fs::path tmpDir;
    if (file.empty()) {
        tmpDir = fs::temp_directory_path() / ("stoke_render_bench_" + std::to_string(::getpid()));
        fs::create_directories(tmpDir);
        file = (tmpDir / "synthetic_fire.0001.vdb").string();
        if (!o.quiet)
            std::fprintf(stderr, "bench render: writing a %d^3 synthetic fire frame\n", o.syntheticResolution);
        writeSyntheticFireFrame(file, o.syntheticResolution);
    }
    r.file = o.vdbPath.empty() ? "synthetic fire, " + std::to_string(o.syntheticResolution) + "^3" : file;

    bool hasFlame = false;
    for (const VdbGridInfo& info : listVdbGrids(file))
        hasFlame = hasFlame || (info.name == "flame" && info.valueType == "float");

    RenderSettings s;
    s.samples = 1;
    s.stepVoxels = o.stepVoxels;
    s.camera.width = o.width;
    s.camera.height = o.height;
    s.camera.fovDeg = 40.f;
    DirectionalLight key;
    key.direction = normalize(Vec3(-0.5f, -1.f, -0.35f));
    key.intensity = 16.f;
    s.lights.directional = {key};
    if (hasFlame) {
        s.volume.emission.enabled = true;
        s.volume.emission.field = EmissionField::Flame;
        s.volume.emission.blackbody = false;
        s.volume.emission.intensity = 20.f;
    }
    Vec3 lo, hi;
    {
        VolumeGrid probe(file, VolumeGrid::Request{s.grids, false, hasFlame, false});
        if (!probe.worldBounds(&lo, &hi)) throw IoError(file + ": the density grid is empty; nothing to benchmark");
    }
    const Camera camera = makeCamera(s.camera, lo, hi, "<render benchmark>");

    r.stokeSeconds = 1e30;
    for (int rep = 0; rep < o.repeats; ++rep) {
        FrameTimes t;
        const auto t0 = Clock::now();
        const Film film = renderVdbFile(file, s, camera, 1, &t);
        const double total = std::chrono::duration<double>(Clock::now() - t0).count();
        if (rep == 0 && !o.imageDir.empty()) {
            makeDirectories(o.imageDir);
            writePreviewPng(o.imageDir + "/stoke.png", film, 0.f);
        }
        if (!o.quiet) std::fprintf(stderr, "bench render: stoke run %d/%d %.3f s\n", rep + 1, o.repeats, total);
        if (total < r.stokeSeconds) {
            r.stokeSeconds = total;
            r.loadSeconds = t.loadSeconds;
            r.bakeSeconds = t.bakeSeconds;
            r.marchSeconds = t.marchSeconds;
        }
    }

    const std::string vdbRender = findOnPath("vdb_render");
    if (vdbRender.empty()) {
        r.vdbRenderCommand = "vdb_render is not on PATH";
    } else {
        if (tmpDir.empty()) {
            tmpDir = fs::temp_directory_path() / ("stoke_render_bench_" + std::to_string(::getpid()));
            fs::create_directories(tmpDir);
        }
        const double tanV = std::tan(double(camera.fovDeg()) * M_PI / 360.0);
        const double fovH = 2.0 * std::atan(tanV * double(o.width) / double(o.height)) * 180.0 / M_PI;
        char fov[32], step[32], res[32];
        std::snprintf(fov, sizeof fov, "%.6g", fovH);
        std::snprintf(step, sizeof step, "%.6g", double(o.stepVoxels));
        std::snprintf(res, sizeof res, "%dx%d", o.width, o.height);
        const std::vector<std::string> args = {
            vdbRender,
            file,
            o.imageDir.empty() ? (tmpDir / "vdb_render.png").string() : o.imageDir + "/vdb_render.png",
            "-name",
            s.grids.density,
            "-res",
            res,
            "-translate",
            joined(camera.position()),
            "-lookat",
            joined(camera.lookAt()),
            "-up",
            joined(s.camera.up),
            "-fov",
            fov,
            "-step",
            step,
            "-light",
            joined(-key.direction) + ",1,1,1"};
        for (const std::string& a : args) r.vdbRenderCommand += (r.vdbRenderCommand.empty() ? "" : " ") + a;
        for (int rep = 0; rep < o.repeats; ++rep) {
            const double t = timeProcess(args);
            if (t < 0.0) {
                r.vdbRenderSeconds = -1.0;
                r.vdbRenderCommand += " (failed)";
                break;
            }
            if (!o.quiet) std::fprintf(stderr, "bench render: vdb_render run %d/%d %.3f s\n", rep + 1, o.repeats, t);
            r.vdbRenderSeconds = rep == 0 ? t : std::min(r.vdbRenderSeconds, t);
        }
    }
    if (!tmpDir.empty()) {
        std::error_code ec;
        fs::remove_all(tmpDir, ec);
    }
    return r;
}

SceneBenchResult runSceneRenderBench(const RenderRequest& request, const SceneBenchOptions& o)
{
    SceneBenchResult r;
    const std::string cacheDir = o.cacheDir.empty() ? request.outputDir : o.cacheDir;
    r.frame = o.frame;
    if (r.frame < 0)
        for (int f = request.endFrame; f >= request.startFrame && r.frame < 0; --f)
            if (fs::exists(cacheFramePath(cacheDir, request.name, f))) r.frame = f;
    if (r.frame < 0)
        throw IoError("no cache frames of scene '" + request.name + "' in " + cacheDir +
                      "/cache; run `stoke sim` first or pass --cache");
    r.file = cacheFramePath(cacheDir, request.name, r.frame);
    if (!fs::exists(r.file)) throw IoError(r.file + ": missing cache frame " + std::to_string(r.frame));

    RenderSettings all = request.settings;
    if (o.samples > 0) all.samples = o.samples;
    if (o.width > 0) {
        all.camera.width = o.width;
        all.camera.height = o.height;
    }
    r.width = all.camera.width;
    r.height = all.camera.height;
    r.samples = all.samples;
    const Camera camera = makeCamera(all.camera, request.domainMin, request.domainMax, request.sceneFile);

    auto best = [&](const RenderSettings& s, const std::string& what, FrameTimes* times) {
        double seconds = 1e30;
        for (int rep = 0; rep < o.repeats; ++rep) {
            FrameTimes t;
            renderVdbFile(r.file, s, camera, r.frame, &t);
            const double total = t.loadSeconds + t.bakeSeconds + t.marchSeconds;
            if (!o.quiet)
                std::fprintf(stderr, "bench render: %s, run %d/%d %.3f s\n", what.c_str(), rep + 1, o.repeats, total);
            if (total < seconds) {
                seconds = total;
                if (times) *times = t;
            }
        }
        return seconds;
    };
    FrameTimes t;
    r.seconds = best(all, "every feature", &t);
    r.loadSeconds = t.loadSeconds;
    r.bakeSeconds = t.bakeSeconds;
    r.marchSeconds = t.marchSeconds;

    // Each feature the block turns on, turned off alone.
    std::vector<std::pair<std::string, RenderSettings>> without;
    auto has = [&](const std::string& grid) { return LevelSetTracer::fileHasGrid(r.file, grid); };
    const bool anyPoints = std::any_of(all.points.begin(), all.points.end(),
                                       [&](const PointsSettings& p) { return p.enabled && has(p.grid); });
    if (anyPoints) {
        RenderSettings s = all;
        for (PointsSettings& p : s.points) p.enabled = false;
        without.push_back({"points", s});
    }
    if (all.motionBlur.shutter > 0.f) {
        RenderSettings s = all;
        s.motionBlur.shutter = 0.f;
        without.push_back({"motion blur", s});
    }
    if (all.ground.enabled) {
        RenderSettings s = all;
        s.ground.enabled = false;
        without.push_back({"ground", s});
    }
    if (all.fireLight.enabled && all.volume.emission.enabled) {
        RenderSettings s = all;
        s.fireLight.enabled = false;
        without.push_back({"fire light", s});
    }
    if (all.colliders.enabled && has(all.grids.collider)) {
        RenderSettings s = all;
        s.colliders.enabled = false;
        without.push_back({"colliders", s});
    }
    if (all.water.enabled && has(all.grids.surface)) {
        RenderSettings s = all;
        s.water.enabled = false;
        without.push_back({"water", s});
    }
    for (const auto& [name, s] : without) r.features.push_back({name, best(s, "without " + name, nullptr)});
    return r;
}

}  // namespace stoke
