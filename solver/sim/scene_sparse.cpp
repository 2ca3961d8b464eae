// The domain's "sparse" block (docs/scenes.md, "Sparse"): whether the gas runs on the sparse domain
// (solver/sim/sparse_smoke_solver.h), its tiles and the activity rules of
// solver/step/tile_activity.h, which stats.jsonl's active_tiles count in dense runs too.
#include "solver/sim/scene_blocks.h"

#include <cmath>
#include <string>

#include "solver/step/tile_activity.h"

namespace stoke {
namespace scene_blocks {

void readSparse(const JsonReader& r, const JsonObject& domain, Scene* scene)
{
    const json* sv = domain.find("sparse");
    if (!sv) return;
    const std::string ptr = domain.child("sparse");
    SparseSettings& s = scene->sparse;
    if (sv->is_boolean()) {
        s.enabled = sv->get<bool>();
        return;
    }
    const JsonObject o(r, *sv, ptr,
                       {"enabled", "tile", "padding", "threshold", "threshold_temperature", "threshold_speed"},
                       "a JSON object or a boolean");
    if (const json* e = o.find("enabled")) s.enabled = r.boolean(*e, o.child("enabled"));
    readOptional(o, "tile", &s.tile, [&](const json& v, const std::string& p) {
        const long long t = r.integer(v, p, "8 or 16 (cells a tile side)", 8, 16);
        if (t != 8 && t != 16) r.expected(p, "8 or 16 (cells a tile side)", v);
        return int(t);
    });
    readOptional(o, "padding", &s.padding, [&](const json& v, const std::string& p) {
        return int(r.integer(v, p, "an integer >= 0 (tiles)", 0, 64));
    });
    auto nonNegative = [&](const char* phrase) {
        return [&r, phrase](const json& v, const std::string& p) {
            return r.number(v, p, phrase, [](double x) { return x >= 0; });
        };
    };
    readOptional(o, "threshold", &s.threshold, nonNegative("a number >= 0 (density, fuel or flame units)"));
    readOptional(o, "threshold_temperature", &s.thresholdTemperatureK, nonNegative("a number >= 0 (K)"));
    readOptional(o, "threshold_speed", &s.thresholdSpeed, nonNegative("a number >= 0 (m/s)"));
    if (!sparsePaddingCovers(s.tile, s.padding, scene->time.cfl)) {
        r.fail(ptr, "the padding (" + std::to_string(s.padding) + " tiles of " + std::to_string(s.tile) +
                        " cells) must cover what a substep carries: at least ceil(time.cfl) + 2 = " +
                        formatNumber(std::ceil(double(scene->time.cfl)) + 2.0) + " cells");
    }
}

void checkSparse(const JsonReader& r, const JsonObject& root, const Scene& scene)
{
    if (!scene.sparse.enabled) return;
    const std::string off = ": set domain.sparse.enabled to false (or remove domain.sparse) to run it dense";
    if (scene.liquid.enabled)
        r.fail(root.child("liquid"), "a liquid cannot run on the sparse domain yet (liquids stay dense)" + off);
}

}  // namespace scene_blocks
}  // namespace stoke
