// The frames loop of `stoke render` (see render_job.h). Each frame is loaded, baked and marched on
// its own, so that one bad frame costs only itself; ffmpeg is run with an argument vector
// (posix_spawnp, no shell) so that odd characters in paths cannot break it.
#include "render/render_job.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "render/collider_surface.h"
#include "render/exr_output.h"
#include "render/ground_surface.h"
#include "render/level_set_tracer.h"
#include "render/lighting.h"
#include "render/liquid_surface.h"
#include "render/points_surface.h"
#include "render/raymarcher.h"
#include "render/surface_combiner.h"
#include "render/volume_grid.h"
#include "solver/core/errors.h"
#include "solver/io/atomic_file.h"
#include "solver/io/output_lock.h"
#include "solver/io/vdb_cache.h"

extern char** environ;

namespace stoke {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }


VolumeGrid::Request gridRequest(const RenderSettings& s)
{
    VolumeGrid::Request r;
    r.names = s.grids;
    const EmissionSettings& em = s.volume.emission;
    r.temperature = em.needsTemperature();
    r.flame = em.needsFlame();
    r.temperatureTopology = em.enabled && em.field == EmissionField::Temperature;
    r.halfShutterSeconds = 0.5 * s.motionBlur.seconds();
    return r;
}

// The volume of a frame: a liquid scene's frame has no density grid, so its liquid level set
// stands in for the density role with no extinction and no emission (an empty volume in the
// liquid's index space); any other frame reads the roles the settings ask for. `volumeSettings`
// receives the settings the volume is built with.
VolumeGrid::Request frameRequest(const std::string& vdbPath, const RenderSettings& s, RenderSettings* volumeSettings)
{
    *volumeSettings = s;
    VolumeGrid::Request r = gridRequest(s);
    if (s.water.enabled && !LevelSetTracer::fileHasGrid(vdbPath, s.grids.density) &&
        LevelSetTracer::fileHasGrid(vdbPath, s.grids.surface)) {
        r.names.density = s.grids.surface;
        r.temperature = r.flame = r.temperatureTopology = false;
        r.halfShutterSeconds = 0.0;  // the stand-in volume is empty: nothing to blur
        volumeSettings->volume.densityScale = 0.f;
        volumeSettings->volume.emission = EmissionSettings{};
    }
    return r;
}

// The angle the ground's checker is filtered over: a pixel's, scaled as pbrt-v4 scales its ray
// differentials, by max(1/8, 1/sqrt(samples)), since the pixel's samples filter it too.
float checkerFootprintAngle(const Camera& camera, int samples)
{
    return camera.pixelAngle() * std::max(0.125f, 1.f / std::sqrt(float(std::max(1, samples))));
}

Vec3 skyUpOf(const RenderSettings& s)
{
    return s.lights.environment.up ? *s.lights.environment.up : s.camera.up;
}

// One file to render and where its images go.
struct FrameTask {
    int frame = 0;
    std::string input, stem;  // stem: the images' name without extension
    std::string missing;      // non-empty: the frame cannot be rendered, and why
};

}  // namespace

Camera makeCamera(const CameraSettings& c, const Vec3& lo, const Vec3& hi, const std::string& sceneFile)
{
    try {
        Camera framed = framingCamera(lo, hi, c.up, c.fovDeg, c.width, c.height);
        if (!c.position && !c.lookAt) return framed;
        const Vec3 lookAt = c.lookAt ? *c.lookAt : (lo + hi) * 0.5f;
        // A look-at point alone keeps the framing distance, from the same side.
        const Vec3 position = c.position ? *c.position : lookAt + (framed.position() - framed.lookAt());
        return Camera(position, lookAt, c.up, c.fovDeg, c.width, c.height);
    } catch (const std::invalid_argument& e) {
        throw SceneError(sceneFile + ": /render/camera: " + e.what());
    }
}

Film renderVdbFile(const std::string& vdbPath, const RenderSettings& settings, const Camera& camera, int frame,
                   FrameTimes* times, const std::function<void(int, int)>& onTile, const SurfaceShader* surface)
{
    auto t0 = Clock::now();
    RenderSettings volumeSettings;
    const VolumeGrid grid(vdbPath, frameRequest(vdbPath, settings, &volumeSettings));
    const double load = secondsSince(t0);
    t0 = Clock::now();
    const Vec3 skyUp = normalize(skyUpOf(settings));
    // The fire's light in the smoke is baked once the collider that hides it is loaded (below).
    ShadingVolume volume = buildShadingVolume(grid, volumeSettings, skyUp, /*fireLightLater=*/true);
    const double bake = secondsSince(t0);
    t0 = Clock::now();
    // The frame's collider and liquid surface, drawn when the settings want them and the file has
    // them, and the ground (both or all: the nearest of them, and the collider and the ground seen
    // through the liquid); a surface the caller passes takes their place.
    std::unique_ptr<ColliderSurface> collider;
    std::unique_ptr<LiquidSurface> liquid;
    std::unique_ptr<GroundSurface> ground;
    std::vector<std::unique_ptr<PointsSurface>> points;
    std::unique_ptr<SurfaceCombiner> opaque, all;
    bool hasPoints = false;
    if (!surface) {
        if (settings.colliders.enabled) collider = ColliderSurface::load(vdbPath, settings, grid, volume, skyUp);
        if (settings.water.enabled) liquid = LiquidSurface::load(vdbPath, settings, grid, volume, skyUp);
        if (settings.ground.enabled)
            ground = std::make_unique<GroundSurface>(settings.ground, settings.lights, skyUp, grid, volume,
                                                     collider.get(), checkerFootprintAngle(camera, settings.samples));
        for (const PointsSettings& p : settings.points)
            if (p.enabled)
                if (auto s = PointsSurface::load(vdbPath, p, settings, grid, volume, skyUp))
                    points.push_back(std::move(s));
        hasPoints = !points.empty();
        // What paths through the liquid can meet: the collider, and the ground unless it is a shadow
        // catcher (which has no radiance of its own to be seen through the water).
        const SurfaceShader* solid = collider.get();
        const GroundSurface* seenInWater = settings.ground.shadowCatcher ? nullptr : ground.get();
        if (collider && seenInWater) {
            opaque = std::make_unique<SurfaceCombiner>(std::vector<const SurfaceShader*>{collider.get(), ground.get()});
            solid = opaque.get();
        } else if (seenInWater) {
            solid = seenInWater;
        }
        if (liquid && solid) liquid->setObstacle(solid);
        // One flat list (a combiner marks its hits with the shader that made them, which a nested
        // combiner would overwrite).
        std::vector<const SurfaceShader*> shaders{collider.get(), ground.get(), liquid.get()};
        for (const auto& p : points) shaders.push_back(p.get());
        shaders.erase(std::remove(shaders.begin(), shaders.end(), nullptr), shaders.end());
        if (shaders.size() > 1) {
            all = std::make_unique<SurfaceCombiner>(shaders);
            surface = all.get();
        } else if (!shaders.empty()) {
            surface = shaders.front();
        }
    }
    const double loadCollider = secondsSince(t0);
    t0 = Clock::now();
    if (!volume.fire.empty())
        bakeFireLight(&volume.blocks, volume.fire, grid, volume.ambientChannel, collider.get());
    const double bakeFire = secondsSince(t0);
    t0 = Clock::now();
    MarchSettings march;
    march.samples = settings.samples;
    march.stepVoxels = settings.stepVoxels;
    march.seed = settings.seed;
    march.frame = frame;
    march.skyUp = skyUp;
    march.shutterSeconds = float(settings.motionBlur.seconds());
    const Raymarcher marcher(grid, volume, settings.lights.environment, camera, march, surface);
    Film film(camera.width(), camera.height());
    film.setHasPoints(hasPoints);
    marcher.render(&film, onTile);
    if (times) *times = {load + loadCollider, bake + bakeFire, secondsSince(t0)};
    return film;
}

int frameNumberOfFile(const std::string& path)
{
    const std::string stem = fs::path(path).stem().string();
    const size_t dot = stem.find_last_of('.');
    const std::string digits = dot == std::string::npos ? "" : stem.substr(dot + 1);
    if (digits.empty() || digits.size() > 9 || !std::all_of(digits.begin(), digits.end(), ::isdigit)) return -1;
    return std::stoi(digits);
}

std::string findOnPath(const std::string& program)
{
    const char* path = std::getenv("PATH");
    if (!path) return "";
    std::stringstream dirs(path);
    std::string dir;
    while (std::getline(dirs, dir, ':')) {
        const fs::path candidate = fs::path(dir.empty() ? "." : dir) / program;
        if (::access(candidate.c_str(), X_OK) == 0 && fs::is_regular_file(candidate)) return candidate.string();
    }
    return "";
}

std::string makeFlipbook(const std::string& previewDir, const std::string& prefix, double fps,
                         const std::string& moviePath)
{
    const std::string ffmpeg = findOnPath("ffmpeg");
    if (ffmpeg.empty()) return "ffmpeg is not on PATH, so no flipbook was made";
    char rate[32];
    std::snprintf(rate, sizeof rate, "%.6g", fps);
    const std::string log = moviePath + ".log";
    std::string error;
    try {
        writeFileAtomically(moviePath, [&](const std::string& tmp) {
            // The temporary name keeps the .mp4 extension: ffmpeg picks the container from it.
            const std::string out = tmp + ".mp4";
            const std::vector<std::string> args = {
                ffmpeg, "-y", "-loglevel", "error", "-framerate", rate, "-pattern_type", "glob", "-i",
                previewDir + "/" + prefix + ".[0-9]*.png",
                // H.264 in yuv420p needs even sizes; the pad adds at most one black row or column.
                "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-pix_fmt", "yuv420p", "-crf", "18",
                "-movflags", "+faststart", out};
            std::vector<char*> argv;
            for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
            argv.push_back(nullptr);
            posix_spawn_file_actions_t actions;
            posix_spawn_file_actions_init(&actions);
            posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
            posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
            posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            pid_t pid = 0;
            const int rc = posix_spawn(&pid, ffmpeg.c_str(), &actions, nullptr, argv.data(), environ);
            posix_spawn_file_actions_destroy(&actions);
            int status = 0;
            if (rc != 0 || waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
                std::ifstream in(log);
                std::stringstream text;
                text << in.rdbuf();
                std::string msg = text.str();
                while (!msg.empty() && (msg.back() == '\n' || msg.back() == '\r')) msg.pop_back();
                fs::remove(out);
                throw IoError("ffmpeg failed" + (msg.empty() ? std::string() : ": " + msg));
            }
            fs::rename(out, tmp);
        });
    } catch (const std::exception& e) {
        error = e.what();
    }
    std::error_code ec;
    fs::remove(log, ec);
    return error;
}

RenderJobResult runRenderJob(const RenderRequest& request, const RenderJobOptions& o)
{
    RenderSettings settings = request.settings;
    if (o.samples) settings.samples = *o.samples;
    if (o.resolution) {
        settings.camera.width = o.resolution->first;
        settings.camera.height = o.resolution->second;
    }
    const std::string& sceneDir = request.outputDir;
    const std::string cacheDir = o.cacheDir.empty() ? sceneDir : o.cacheDir;

    RenderJobResult result;
    result.outDir = !o.outDir.empty() ? o.outDir : (o.vdbFiles.empty() ? cacheDir : sceneDir);
    std::vector<FrameTask> tasks;
    std::string moviePrefix;
    if (!o.vdbFiles.empty()) {
        for (size_t n = 0; n < o.vdbFiles.size(); ++n) {
            FrameTask t;
            t.input = o.vdbFiles[n];
            t.stem = fs::path(t.input).stem().string();
            const int number = frameNumberOfFile(t.input);
            t.frame = number >= 0 ? number : int(n) + 1;
            tasks.push_back(t);
        }
        // A sequence of one tool's frames (prefix.0001.vdb, prefix.0002.vdb, ...) gets a flipbook.
        if (tasks.size() > 1) {
            const std::string first = fs::path(tasks[0].stem).stem().string();
            bool same = frameNumberOfFile(tasks[0].input) >= 0;
            for (const FrameTask& t : tasks)
                same = same && frameNumberOfFile(t.input) >= 0 && fs::path(t.stem).stem().string() == first;
            if (same) moviePrefix = first;
        }
    } else {
        const bool explicitRange = o.firstFrame.has_value();
        const int a = o.firstFrame.value_or(request.startFrame);
        const int b = o.lastFrame.value_or(o.firstFrame ? *o.firstFrame : request.endFrame);
        int firstFound = -1, lastFound = -1;
        for (int f = a; f <= b; ++f) {
            if (fs::exists(cacheFramePath(cacheDir, request.name, f))) {
                if (firstFound < 0) firstFound = f;
                lastFound = f;
            }
        }
        if (firstFound < 0) {
            throw IoError("no cache frames of scene '" + request.name + "' in " + cacheDir + "/cache (looked for " +
                          fs::path(cacheFramePath(cacheDir, request.name, a)).filename().string() + " to " +
                          fs::path(cacheFramePath(cacheDir, request.name, b)).filename().string() +
                          "); run `stoke sim` first or pass --cache");
        }
        // Without --frames the range is the frames found; a gap inside it is still an error.
        const int from = explicitRange ? a : firstFound, to = explicitRange ? b : lastFound;
        for (int f = from; f <= to; ++f) {
            FrameTask t;
            t.frame = f;
            t.input = cacheFramePath(cacheDir, request.name, f);
            t.stem = request.name + "." + frameDigits(f);
            if (!fs::exists(t.input)) t.missing = t.input + ": missing cache frame " + std::to_string(f);
            tasks.push_back(t);
        }
        moviePrefix = request.name;
    }

    const std::string renderDir = result.outDir + "/render", previewDir = result.outDir + "/preview";
    const OutputLock lock(result.outDir, "stoke render",
                          o.shareOutDir ? OutputLock::Mode::Shared : OutputLock::Mode::Exclusive);
    makeDirectories(renderDir);
    makeDirectories(previewDir);

    // The default camera frames the scene's domain, or for foreign files the first one's volume,
    // so that it stays put from frame to frame.
    std::optional<Camera> camera;
    if (o.vdbFiles.empty() || settings.camera.position)
        camera = makeCamera(settings.camera, request.domainMin, request.domainMax, request.sceneFile);

    const int count = int(tasks.size());
    for (int n = 0; n < count; ++n) {
        const FrameTask& t = tasks[size_t(n)];
        FrameOutcome out;
        out.frame = t.frame;
        out.input = t.input;
        const auto t0 = Clock::now();
        if (o.skipExisting) {
            const std::string exr = renderDir + "/" + t.stem + ".exr", png = previewDir + "/" + t.stem + ".png";
            if (fs::exists(exr) && fs::exists(png)) {
                out.ok = out.skipped = true;
                out.exrPath = exr;
                out.pngPath = png;
                ++result.skipped;
                result.frames.push_back(out);
                if (o.onProgress) {
                    RenderProgress p;
                    p.kind = RenderProgress::Kind::FrameDone;
                    p.index = n;
                    p.count = count;
                    p.frame = t.frame;
                    p.outcome = &result.frames.back();
                    o.onProgress(p);
                }
                continue;
            }
        }
        try {
            if (!t.missing.empty()) throw IoError(t.missing);
            if (!camera) {
                Vec3 lo = request.domainMin, hi = request.domainMax;
                RenderSettings volumeSettings;
                const VolumeGrid probe(t.input, frameRequest(t.input, settings, &volumeSettings));
                probe.worldBounds(&lo, &hi);
                camera = makeCamera(settings.camera, lo, hi, request.sceneFile);
            }
            RenderProgress progress;
            progress.index = n;
            progress.count = count;
            progress.frame = t.frame;
            const Film film = renderVdbFile(t.input, settings, *camera, t.frame, nullptr, [&](int done, int total) {
                if (!o.onProgress) return;
                RenderProgress p = progress;
                p.tilesDone = done;
                p.tilesTotal = total;
                o.onProgress(p);
            });
            ExrMetadata meta;
            meta.scene = request.name;
            meta.source = t.input;
            meta.frame = t.frame;
            meta.samples = settings.samples;
            meta.stepVoxels = settings.stepVoxels;
            meta.exposure = settings.exposure;
            meta.renderSeconds = secondsSince(t0);
            out.exrPath = renderDir + "/" + t.stem + ".exr";
            out.pngPath = previewDir + "/" + t.stem + ".png";
            writeFrameExr(out.exrPath, film, *camera, meta);
            writePreviewPng(out.pngPath, film, settings.exposure);
            out.ok = true;
        } catch (const std::exception& e) {
            out.ok = false;
            out.error = e.what();
            out.exrPath.clear();
            out.pngPath.clear();
            ++result.failed;
        }
        out.seconds = secondsSince(t0);
        result.frames.push_back(out);
        if (o.onProgress) {
            RenderProgress p;
            p.kind = RenderProgress::Kind::FrameDone;
            p.index = n;
            p.count = count;
            p.frame = t.frame;
            p.outcome = &result.frames.back();
            o.onProgress(p);
        }
    }

    const bool anyImage =
        std::any_of(result.frames.begin(), result.frames.end(), [](const FrameOutcome& f) { return f.ok; });
    if (o.movie && anyImage && !moviePrefix.empty()) {
        const std::string movie = previewDir + "/" + moviePrefix + ".mp4";
        result.movieNote = makeFlipbook(previewDir, moviePrefix, request.fps, movie);
        if (result.movieNote.empty()) result.moviePath = movie;
    } else if (o.movie && anyImage && tasks.size() > 1) {
        result.movieNote = "the files are not one numbered sequence, so no flipbook was made";
    }
    return result;
}

}  // namespace stoke
