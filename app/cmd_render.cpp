// `stoke render`, `stoke compare`, `stoke run` and `stoke render-bench`: render a scene's VDB
// cache (or other tools' VDB files) into EXR frames, PNG previews and a flipbook; compare two
// images the way the regression tests do; simulate then render; time the renderer beside
// OpenVDB's vdb_render. The work itself is in render/ (render_job.h, image_compare.h,
// render_bench.h); docs/render.md documents every flag.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <tuple>
#include <vector>

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <tbb/global_control.h>

#include "app/backend.h"
#include "app/commands.h"
#include "app/progress.h"
#include "app/render_request.h"
#include "render/image_compare.h"
#include "render/render_bench.h"
#include "render/render_job.h"
#include "solver/core/errors.h"
#include "solver/io/output_lock.h"
#include "solver/sim/scene_loader.h"

namespace stoke {
namespace {

struct RenderArgs {
    std::string scene, cache, out, frames, resolution;
    std::vector<std::string> vdb;
    int spp = 0, threads = 0;
    bool quiet = false, skipExisting = false, noFlipbook = false, shareOut = false;
};

std::pair<int, int> parseResolution(const std::string& text)
{
    const size_t x = text.find_first_of("xX");
    try {
        if (x == std::string::npos) throw std::invalid_argument("");
        size_t usedW = 0, usedH = 0;
        const std::string ws = text.substr(0, x), hs = text.substr(x + 1);
        const int w = std::stoi(ws, &usedW), h = std::stoi(hs, &usedH);
        if (usedW != ws.size() || usedH != hs.size() || w < 1 || h < 1 || w > 16384 || h > 16384)
            throw std::invalid_argument("");
        return {w, h};
    } catch (const std::logic_error&) {
        throw UsageError("--resolution: expected WxH with 1 <= W, H <= 16384 (e.g. 1280x720), got \"" + text + "\"");
    }
}

// The per-frame progress: on a terminal one line rewritten as tiles finish (at most 10 times a
// second), elsewhere one line per frame. Called from the render's worker threads.
class RenderProgressLine {
public:
    explicit RenderProgressLine(bool quiet) : mMode(ProgressLine::detect(quiet)), mStart(Clock::now()) {}

    void update(const RenderProgress& p)
    {
        if (mMode == ProgressLine::Mode::Quiet) return;
        std::lock_guard<std::mutex> lock(mMutex);
        const double elapsed = seconds(mStart);
        if (p.kind == RenderProgress::Kind::Tiles) {
            if (mMode != ProgressLine::Mode::Terminal) return;
            if (p.tilesDone != p.tilesTotal && elapsed - mLastPrint < 0.1) return;
            mLastPrint = elapsed;
            const double done = (p.index + double(p.tilesDone) / std::max(1, p.tilesTotal)) / std::max(1, p.count);
            std::fprintf(stderr, "\r\033[Krender frame %d (%d/%d)  tiles %d/%d  %5.1f%%  elapsed %s  ETA %s", p.frame,
                         p.index + 1, p.count, p.tilesDone, p.tilesTotal, 100.0 * done,
                         ProgressLine::formatDuration(elapsed).c_str(), eta(elapsed, done).c_str());
            std::fflush(stderr);
            mLineOpen = true;
            return;
        }
        const FrameOutcome& f = *p.outcome;
        const double done = double(p.index + 1) / std::max(1, p.count);
        const char* clear = mMode == ProgressLine::Mode::Terminal ? "\r\033[K" : "";
        if (f.skipped)
            std::fprintf(stderr, "%sframe %d (%d/%d) skipped: %s exists  %5.1f%%\n", clear, f.frame, p.index + 1,
                         p.count, f.exrPath.c_str(), 100.0 * done);
        else if (f.ok)
            std::fprintf(stderr, "%sframe %d (%d/%d) rendered in %.2f s -> %s  %5.1f%%  elapsed %s  ETA %s\n", clear,
                         f.frame, p.index + 1, p.count, f.seconds, f.exrPath.c_str(), 100.0 * done,
                         ProgressLine::formatDuration(elapsed).c_str(), eta(elapsed, done).c_str());
        else
            std::fprintf(stderr, "%sframe %d (%d/%d) FAILED: %s\n", clear, f.frame, p.index + 1, p.count,
                         f.error.c_str());
        mLineOpen = false;
        std::fflush(stderr);
    }
    void finish()
    {
        if (mLineOpen) std::fprintf(stderr, "\n");
        mLineOpen = false;
    }

private:
    using Clock = std::chrono::steady_clock;
    static double seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
    static std::string eta(double elapsed, double done)
    {
        return done > 0.0 ? ProgressLine::formatDuration(elapsed * (1.0 - done) / done) : "--:--";
    }

    ProgressLine::Mode mMode;
    Clock::time_point mStart;
    std::mutex mMutex;
    double mLastPrint = -1.0;
    bool mLineOpen = false;
};

int cmdRender(const RenderArgs& a)
{
    const Scene scene = loadScene(a.scene);
    std::unique_ptr<tbb::global_control> threads;
    if (a.threads > 0)
        threads =
            std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, size_t(a.threads));
    RenderJobOptions opt;
    opt.cacheDir = a.cache;
    opt.outDir = a.out;
    opt.vdbFiles = a.vdb;
    if (!a.frames.empty()) {
        if (!a.vdb.empty()) throw UsageError("--frames: not with --vdb (the files are the frames)");
        const auto [f0, f1] = parseFrameRange(a.frames);
        opt.firstFrame = f0;
        opt.lastFrame = f1;
    }
    opt.skipExisting = a.skipExisting;
    opt.shareOutDir = a.shareOut;
    opt.movie = !a.noFlipbook;
    if (a.spp > 0) opt.samples = a.spp;
    if (!a.resolution.empty()) opt.resolution = parseResolution(a.resolution);
    RenderProgressLine progress(a.quiet);
    opt.onProgress = [&](const RenderProgress& p) { progress.update(p); };
    RenderJobResult r;
    try {
        r = runRenderJob(sceneRenderRequest(scene), opt);
    } catch (...) {
        progress.finish();
        throw;
    }
    progress.finish();
    const int ok = int(r.frames.size()) - r.failed;
    if (!a.quiet) {
        std::printf("stoke: rendered %d of %zu frames: EXR in %s/render/, PNG previews in %s/preview/\n",
                    ok - r.skipped, r.frames.size(), r.outDir.c_str(), r.outDir.c_str());
        if (r.skipped > 0)
            std::printf("stoke: skipped %d frame%s already rendered (--skip-existing)\n", r.skipped,
                        r.skipped == 1 ? "" : "s");
        if (!r.moviePath.empty())
            std::printf("stoke: flipbook %s\n", r.moviePath.c_str());
        else if (!r.movieNote.empty())
            std::printf("stoke: note: %s\n", r.movieNote.c_str());
    }
    if (r.failed > 0) {
        std::fflush(stdout);
        std::fprintf(stderr, "stoke: error: %d frame%s could not be rendered:\n", r.failed, r.failed == 1 ? "" : "s");
        for (const FrameOutcome& f : r.frames)
            if (!f.ok) std::fprintf(stderr, "  frame %d: %s\n", f.frame, f.error.c_str());
        if (ok > 0)
            std::fprintf(stderr, "stoke: the other %d frame%s are complete in %s/render/ and kept\n", ok,
                         ok == 1 ? "" : "s", r.outDir.c_str());
        return 1;
    }
    return 0;
}

void addRenderOptions(CLI::App* c, RenderArgs* args)
{
    c->add_option("--spp", args->spp, "Samples per pixel (default: the render block's samples)")
        ->check(CLI::PositiveNumber);
    c->add_option("--resolution", args->resolution, "Image size WxH in pixels (default: the render block's camera)");
}

struct CompareArgs {
    std::string a, b, diff;
    CompareOptions options;
};

std::string formatNumber(double x)
{
    if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g", x);
    return buf;
}

int cmdCompare(const CompareArgs& a)
{
    CompareOptions o = a.options;
    o.diffPath = a.diff;
    const CompareResult r = compareImages(a.a, a.b, o);
    const double pixels = double(r.width) * double(r.height);
    std::printf("%s vs %s: %dx%d, %d channels\n", a.a.c_str(), a.b.c_str(), r.width, r.height, r.channels);
    std::printf("  mean error %s, RMS %s, max error %s at pixel (%d, %d) channel %s, PSNR %s dB\n",
                formatNumber(r.meanError).c_str(), formatNumber(r.rmsError).c_str(), formatNumber(r.maxError).c_str(),
                r.maxX, r.maxY, r.maxChannelName.c_str(), formatNumber(r.psnr).c_str());
    std::printf("  %lld pixels (%.3g%%) over --fail %s (%s%% allowed), %lld more over --warn %s\n", r.failPixels,
                100.0 * double(r.failPixels) / pixels, formatNumber(o.failThreshold).c_str(),
                formatNumber(o.failPercent).c_str(), r.warnPixels, formatNumber(o.warnThreshold).c_str());
    if (!a.diff.empty()) std::printf("  difference image: %s\n", a.diff.c_str());
    std::printf("%s\n", !r.passed ? "FAILURE" : (r.warned || r.failPixels > 0) ? "PASS (with warnings)" : "PASS");
    return r.passed ? 0 : 2;
}

struct RenderBenchArgs {
    RenderBenchOptions options;
    std::string resolution;  // default 1280x720; with --scene, the render block's
    int threads = 0;
    std::string scene, cache;  // --scene: time the scene's cache frame and each feature's cost
    int frame = -1, samples = 0;
};

// `stoke render-bench --scene SCENE.json`: the frame with every feature of its render block, and
// each feature's cost (the time it saves when it alone is off).
int cmdSceneRenderBench(const RenderBenchArgs& a)
{
    const Scene scene = loadScene(a.scene);
    SceneBenchOptions o;
    o.cacheDir = a.cache;
    o.frame = a.frame;
    o.samples = a.samples;
    o.repeats = a.options.repeats;
    o.quiet = a.options.quiet;
    if (!a.resolution.empty()) std::tie(o.width, o.height) = parseResolution(a.resolution);
    const SceneBenchResult r = runSceneRenderBench(sceneRenderRequest(scene), o);
    std::printf("render benchmark: %s frame %d (%s), %dx%d, %d spp\n", a.scene.c_str(), r.frame, r.file.c_str(),
                r.width, r.height, r.samples);
    std::printf("  every feature %8.3f s  (read %.3f s, bake %.3f s, march %.3f s; best of %d)\n", r.seconds,
                r.loadSeconds, r.bakeSeconds, r.marchSeconds, o.repeats);
    for (const FeatureCost& f : r.features)
        std::printf("  %-13s %+8.3f s  (%.1f%% of the frame; %.3f s without it)\n", f.name.c_str(),
                    r.seconds - f.withoutSeconds, 100.0 * (r.seconds - f.withoutSeconds) / r.seconds,
                    f.withoutSeconds);
    return 0;
}

int cmdRenderBench(RenderBenchArgs a)
{
    std::unique_ptr<tbb::global_control> threads;
    if (a.threads > 0)
        threads =
            std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, size_t(a.threads));
    if (!a.scene.empty()) return cmdSceneRenderBench(a);
    const auto [w, h] = parseResolution(a.resolution.empty() ? "1280x720" : a.resolution);
    a.options.width = w;
    a.options.height = h;
    const RenderBenchResult r = runRenderBench(a.options);
    std::printf("render benchmark: %s, %dx%d, 1 spp, 1 directional light with shadows, step %.3g voxels\n",
                r.file.c_str(), r.width, r.height, double(r.stepVoxels));
    std::printf("  stoke       %8.3f s  (read %.3f s, shadow bake %.3f s, march %.3f s; best of %d)\n", r.stokeSeconds,
                r.loadSeconds, r.bakeSeconds, r.marchSeconds, a.options.repeats);
    if (r.vdbRenderSeconds >= 0.0) {
        std::printf("  vdb_render  %8.3f s  (whole process: read, render, write; best of %d)\n", r.vdbRenderSeconds,
                    a.options.repeats);
        std::printf("  stoke / vdb_render = %.2f\n", r.stokeSeconds / r.vdbRenderSeconds);
    } else {
        std::printf("  vdb_render  not timed: %s\n", r.vdbRenderCommand.c_str());
    }
    if (!a.options.quiet) std::printf("  vdb_render command: %s\n", r.vdbRenderCommand.c_str());
    if (!a.options.imageDir.empty())
        std::printf("  images: %s/stoke.png, %s/vdb_render.png\n", a.options.imageDir.c_str(),
                    a.options.imageDir.c_str());
    return 0;
}

}  // namespace

std::vector<Command> addRenderCommands(CLI::App& parent)
{
    std::vector<Command> out;

    auto render = std::make_shared<RenderArgs>();
    CLI::App* r =
        parent.add_subcommand("render", "Render a scene's VDB cache into EXR frames, PNG previews and a flipbook");
    r->add_option("scene", render->scene, "Scene file (JSON); its render block gives the defaults")->required();
    r->add_option("--cache", render->cache, "The folder `stoke sim --out` wrote (default: the scene's output.dir)");
    r->add_option("--out", render->out, "Output folder for render/ and preview/ (default: the cache folder)");
    r->add_option("--frames", render->frames, "Frame range A-B (default: the cache frames in the scene's range)");
    r->add_option("--vdb", render->vdb, "Render these VDB files (other tools' caches) instead, one image each");
    addRenderOptions(r, render.get());
    r->add_option("--threads", render->threads, "Worker threads (default: all cores)")->check(CLI::NonNegativeNumber);
    r->add_flag("--skip-existing", render->skipExisting,
                "Skip frames whose EXR and PNG preview already exist (what a farm task that is run again does)");
    r->add_flag("--no-flipbook", render->noFlipbook,
                "Make no mp4 flipbook (a farm task renders only part of the sequence)");
    r->add_flag("--share-out", render->shareOut,
                "Share the output folder with other --share-out renders (farm tasks writing disjoint frames) "
                "instead of holding it alone");
    r->add_flag("-q,--quiet", render->quiet, "No progress output");
    out.push_back({r, [render] { return cmdRender(*render); }});

    auto compare = std::make_shared<CompareArgs>();
    CLI::App* c =
        parent.add_subcommand("compare", "Compare two images (OpenImageIO's comparison): exit 0 on pass, 2 on failure");
    c->add_option("a", compare->a, "First image (EXR, PNG, ...)")->required();
    c->add_option("b", compare->b, "Second image")->required();
    c->add_option("--fail", compare->options.failThreshold, "A pixel fails when a channel differs by more than this")
        ->capture_default_str()->check(CLI::NonNegativeNumber);
    c->add_option("--warn", compare->options.warnThreshold, "A pixel warns when a channel differs by more than this")
        ->capture_default_str()->check(CLI::NonNegativeNumber);
    c->add_option("--failpercent", compare->options.failPercent, "Percentage of pixels allowed to fail")
        ->capture_default_str()->check(CLI::Range(0.0, 100.0));
    c->add_option("--diff", compare->diff, "Write |A - B| per channel to this image (EXR)");
    out.push_back({c, [compare] { return cmdCompare(*compare); }});

    auto bench = std::make_shared<RenderBenchArgs>();
    CLI::App* b = parent.add_subcommand(
        "render-bench", "Time one 1 spp frame with one shadowing light beside OpenVDB's vdb_render on the same input");
    b->add_option("--vdb", bench->options.vdbPath, "Render this VDB file (default: a synthetic fire frame)");
    b->add_option("--size", bench->options.syntheticResolution, "Resolution n of the synthetic n^3 fire frame")
        ->capture_default_str()->check(CLI::Range(8, 1024));
    b->add_option("--resolution", bench->resolution, "Image size WxH in pixels (default 1280x720; with --scene the "
                                                     "render block's)");
    b->add_option("--scene", bench->scene,
                  "Time this scene's cache frame with its render block, and each feature's cost (the time it "
                  "saves when it alone is off)");
    b->add_option("--cache", bench->cache, "With --scene: the folder `stoke sim --out` wrote (default: output.dir)");
    b->add_option("--frame", bench->frame, "With --scene: the frame (default: the last cache frame)")
        ->check(CLI::NonNegativeNumber);
    b->add_option("--spp", bench->samples, "With --scene: samples per pixel (default: the render block's)")
        ->check(CLI::Range(1, 65536));
    b->add_option("--step", bench->options.stepVoxels, "Primary ray step in voxels (both renderers)")
        ->capture_default_str()->check(CLI::Range(0.05, 16.0));
    b->add_option("--repeats", bench->options.repeats, "Timed runs of each renderer (the best is reported)")
        ->capture_default_str()->check(CLI::Range(1, 100));
    b->add_option("--images", bench->options.imageDir, "Keep both images in this folder");
    b->add_option("--threads", bench->threads, "Worker threads (default: all cores)")->check(CLI::NonNegativeNumber);
    b->add_flag("-q,--quiet", bench->options.quiet, "No progress output");
    out.push_back({b, [bench] { return cmdRenderBench(*bench); }});

    auto sim = std::make_shared<SimArgs>();
    auto runRender = std::make_shared<RenderArgs>();
    CLI::App* run =
        parent.add_subcommand("run", "Simulate a scene, then render its cache (stoke sim, then stoke render)");
    run->add_option("scene", sim->scene, "Scene file (JSON, see docs/scenes.md)")->required();
    run->add_option("--out", sim->out, "Output folder for the cache and the images (default: the scene's output.dir)");
    run->add_option("--frames", sim->frames, "Frame range A-B (default: the scene's start_frame-end_frame)");
    run->add_option("--backend", sim->backend, "Solver backend: " + commaList(availableBackends()))
        ->capture_default_str();
    run->add_option("--device", sim->device, "OpenCL device index, as `stoke devices` lists them")
        ->capture_default_str()
        ->check(CLI::NonNegativeNumber);
    run->add_option("--threads", sim->threads, "Worker threads (default: all cores)")->check(CLI::NonNegativeNumber);
    run->add_flag("--resume", sim->resume, "Continue the simulation from the last complete frame's checkpoint");
    addRenderOptions(run, runRender.get());
    run->add_flag("-q,--quiet", sim->quiet, "No progress output");
    out.push_back({run, [sim, runRender] {
                       // A bad render flag or render block is reported before the simulation, not
                       // after it.
                       if (!runRender->resolution.empty()) parseResolution(runRender->resolution);
                       const Scene scene = loadScene(sim->scene);
                       sceneRenderSettings(scene);
                       // Held across both halves, so no other run slips in between them.
                       const OutputLock lock(sim->out.empty() ? scene.output.dir : sim->out, "stoke run");
                       const int status = runSim(*sim);
                       if (status != 0) return status;
                       RenderArgs a = *runRender;
                       a.scene = sim->scene;
                       a.cache = sim->out;
                       a.out = sim->out;
                       a.frames = sim->frames;
                       a.threads = sim->threads;
                       a.quiet = sim->quiet;
                       return cmdRender(a);
                   }});
    return out;
}

}  // namespace stoke
