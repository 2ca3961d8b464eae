// Rendering a range of cache frames (or VDB files other tools wrote) into DIR/render/<name>.0001.exr
// and DIR/preview/<name>.0001.png, then a flipbook DIR/preview/<name>.mp4 when ffmpeg is on PATH.
// The renderer reads only the VDB files, never the live solver. A frame that cannot be rendered
// (missing, truncated, lacking a grid the render block asks for) is reported with the file and the
// grid named, and the other frames still render.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "render/camera.h"
#include "render/film.h"
#include "render/render_settings.h"
#include "render/surface_shader.h"
#include "solver/core/vec3.h"

namespace stoke {

struct FrameOutcome {
    int frame = 0;
    std::string input;               // the VDB file
    std::string exrPath, pngPath;    // written on success
    bool ok = false;
    bool skipped = false;            // skipExisting: its EXR and PNG were already there, nothing was done
    std::string error;               // on failure: the message, naming the file (and the grid)
    double seconds = 0.0;
};

struct RenderProgress {
    enum class Kind { Tiles, FrameDone };
    Kind kind = Kind::Tiles;
    int index = 0, count = 0;        // this frame is number index (from 0) of count
    int frame = 0;
    int tilesDone = 0, tilesTotal = 0;
    const FrameOutcome* outcome = nullptr;  // FrameDone
};

// What the renderer needs to know of the scene it renders (app/render_request.h makes one from a
// Scene): the renderer reads VDB files, never the solver's scene.
struct RenderRequest {
    std::string name;                // the cache's files are <name>.0001.vdb; the images' and flipbook's prefix
    std::string sceneFile;           // names the scene in messages
    std::string outputDir;           // the scene's output folder: the default cache and image folder
    int startFrame = 1, endFrame = 1;  // the scene's frames, where the cache frames are looked for
    double fps = 24.0;               // the flipbook's frame rate
    Vec3 domainMin, domainMax;       // m: the world box the default camera frames
    RenderSettings settings;         // the render block, with the scene's defaults (sceneRenderSettings)
};

struct RenderJobOptions {
    std::string cacheDir;            // where `stoke sim --out` wrote; empty: the request's outputDir
    std::string outDir;              // empty: the cache folder (for vdbFiles: the request's outputDir)
    std::optional<int> firstFrame, lastFrame;  // --frames; default: the cache frames found in the request's range
    std::optional<int> samples;      // --spp
    std::optional<std::pair<int, int>> resolution;  // --resolution WxH
    std::vector<std::string> vdbFiles;  // --vdb: render these instead of the request's cache
    bool movie = true;               // make the mp4 flipbook when ffmpeg is on PATH
    // Skip a frame whose EXR and PNG preview both exist (each is written atomically, so an existing
    // file is a whole one): a farm task that is run again redoes only what is missing.
    bool skipExisting = false;
    // Share the output folder with other sharing runs (farm tasks rendering disjoint frames) rather
    // than hold it alone (solver/io/output_lock.h).
    bool shareOutDir = false;
    std::function<void(const RenderProgress&)> onProgress;  // called from worker threads too
};

struct RenderJobResult {
    std::string outDir;
    std::vector<FrameOutcome> frames;
    int failed = 0;
    int skipped = 0;                 // frames skipped by skipExisting (counted as ok)
    std::string moviePath;           // empty when none was made
    std::string movieNote;           // why not, or ffmpeg's error
};

// Renders the frames. Throws SceneError for a bad camera and IoError when no frame exists at all;
// per-frame failures are in the result.
RenderJobResult runRenderJob(const RenderRequest& request, const RenderJobOptions& options);

// The camera the settings ask for; a missing position frames the box [lo, hi] (see framingCamera).
// Throws SceneError naming /render/camera.
Camera makeCamera(const CameraSettings& settings, const Vec3& lo, const Vec3& hi, const std::string& sceneFile);

struct FrameTimes {
    double loadSeconds = 0.0, bakeSeconds = 0.0, marchSeconds = 0.0;
};

// Renders one VDB file with the settings through `camera`. The file's collider level set
// (settings.grids.collider) is drawn as an opaque surface when settings.colliders.enabled, and its
// liquid level set (settings.grids.surface) as water when settings.water.enabled, unless a
// `surface` is given; a file without either renders the volume alone. A file with a liquid surface
// but no density grid (a liquid scene's cache) renders with an empty volume. Throws IoError naming
// the file.
Film renderVdbFile(const std::string& vdbPath, const RenderSettings& settings, const Camera& camera, int frame,
                   FrameTimes* times = nullptr, const std::function<void(int, int)>& onTile = {},
                   const SurfaceShader* surface = nullptr);

// The frame number in a file name such as "fire.0024.vdb" (24), or -1 when it has none.
int frameNumberOfFile(const std::string& path);

// Runs ffmpeg on the PNGs DIR/<prefix>.<digits>.png into `moviePath`. Returns "" on success, else
// why not (ffmpeg missing, or its error output).
std::string makeFlipbook(const std::string& previewDir, const std::string& prefix, double fps,
                         const std::string& moviePath);

// The full path of `program` on PATH, or "".
std::string findOnPath(const std::string& program);

}  // namespace stoke
