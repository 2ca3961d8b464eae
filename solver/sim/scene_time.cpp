// The scene's "time" block (docs/scenes.md, "Time"): frame rate, frame range and substepping; and
// the "frames" range of an emitter, which defaults to the run's frames.
#include "solver/sim/scene_blocks.h"

#include <algorithm>
#include <limits>
#include <string>

namespace stoke {
namespace scene_blocks {

void readTime(const JsonReader& r, const JsonObject& root, TimeSettings* t)
{
    const json* tv = root.find("time");
    if (!tv) {
        return;
    }
    const JsonObject o(r, *tv, root.child("time"),
                       {"fps", "start_frame", "end_frame", "cfl", "max_substeps"});
    constexpr long long kMaxInt = std::numeric_limits<int>::max();
    readOptional(o, "fps", &t->fps, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a number of frames per second > 0",
                        [](double x) { return float(x) > 0.f; });
    });
    readOptional(o, "start_frame", &t->startFrame, [&](const json& v, const std::string& p) {
        return r.integer(v, p, "an integer frame number >= 0", 0, kMaxInt);
    });
    if (const json* ev = o.find("end_frame")) {
        t->endFrame = int(r.integer(*ev, o.child("end_frame"),
                                    "an integer frame number >= start_frame (" +
                                        std::to_string(t->startFrame) + ")",
                                    t->startFrame, kMaxInt));
    } else if (t->endFrame < t->startFrame) {
        r.expected(o.child("start_frame"),
                   "an integer frame number <= end_frame (" + std::to_string(t->endFrame) +
                       ", the default)",
                   *o.find("start_frame"));
    }
    readOptional(o, "cfl", &t->cfl, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a CFL number > 0 (cells per substep)",
                        [](double x) { return float(x) > 0.f; });
    });
    readOptional(o, "max_substeps", &t->maxSubsteps, [&](const json& v, const std::string& p) {
        return r.integer(v, p, "an integer >= 1 (substeps per frame)", 1, kMaxInt);
    });
}

void readFrameRange(const JsonReader& r, const JsonObject& o, const Scene& scene, int* start, int* end)
{
    const json* fv = o.find("frames");
    if (!fv) {
        *start = std::min(*start, scene.time.startFrame);
        return;
    }
    const std::string p = o.child("frames");
    const char* phrase = "an array of 2 integer frames [start, end], 0 <= start <= end";
    if (!fv->is_array() || fv->size() != 2) {
        r.expected(p, phrase, *fv);
    }
    constexpr long long kMaxInt = std::numeric_limits<int>::max();
    *start = int(r.integer((*fv)[0], childPointer(p, size_t(0)), "an integer frame number >= 0", 0, kMaxInt));
    *end = int(r.integer((*fv)[1], childPointer(p, size_t(1)),
                         "an integer frame number >= start (" + std::to_string(*start) + ")", *start, kMaxInt));
}

}  // namespace scene_blocks
}  // namespace stoke
