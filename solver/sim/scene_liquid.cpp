// The scene's "liquid" block (docs/scenes.md, "Liquid"): the FLIP/APIC method, the regions filled
// at the start, the liquid sources and the surface's reconstruction.
#include "solver/sim/scene_blocks.h"

#include <string>

namespace stoke {
namespace scene_blocks {

void readLiquid(const JsonReader& r, const JsonObject& root, Scene* scene)
{
    const json* lv = root.find("liquid");
    if (!lv) {
        return;
    }
    LiquidSettings& liq = scene->liquid;
    liq.enabled = true;
    const JsonObject o(r, *lv, root.child("liquid"),
                       {"method", "flip_ratio", "particles_per_cell", "seed", "regions", "sources", "surface"});
    readOptional(o, "method", &liq.method, [&](const json& v, const std::string& p) {
        return r.choice(v, p, {"flip", "apic"}) == 0 ? LiquidMethod::Flip : LiquidMethod::Apic;
    });
    readOptional(o, "flip_ratio", &liq.flipRatio, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a FLIP fraction from 0 (PIC) to 1 (FLIP)", [](double x) { return x >= 0 && x <= 1; });
    });
    readOptional(o, "particles_per_cell", &liq.particlesPerCell, [&](const json& v, const std::string& p) {
        return int(r.integer(v, p, "an integer from 1 to 64", 1, 64));
    });
    readOptional(o, "seed", &liq.seed, [&](const json& v, const std::string& p) {
        return uint32_t(r.integer(v, p, "an integer from 0 to 4294967295", 0, 4294967295LL));
    });
    if (const json* rv = o.find("regions")) {
        const std::string p = o.child("regions");
        if (!rv->is_array()) {
            r.expected(p, "an array of shapes", *rv);
        }
        for (size_t i = 0; i < rv->size(); ++i) {
            const Shape s = readShape(r, (*rv)[i], childPointer(p, i));
            checkInsideDomain(r, s, *scene, childPointer(p, i));
            liq.regions.push_back(s);
        }
    }
    if (const json* sv = o.find("sources")) {
        const std::string listPtr = o.child("sources");
        if (!sv->is_array()) {
            r.expected(listPtr, "an array of liquid source objects", *sv);
        }
        UniqueNames names(r, listPtr, "liquid_source");
        for (size_t i = 0; i < sv->size(); ++i) {
            const std::string ptr = childPointer(listPtr, i);
            const JsonObject so(r, (*sv)[i], ptr, {"name", "shape", "velocity", "frames"}, "a liquid source object");
            LiquidSource src;
            src.name = names.read(so, i);
            src.shape = readShape(r, so.require("shape"), so.child("shape"));
            checkInsideDomain(r, src.shape, *scene, so.child("shape"));
            readOptional(so, "velocity", &src.velocity,
                         [&](const json& v, const std::string& p) { return r.vec3(v, p, "m/s"); });
            readFrameRange(r, so, *scene, &src.startFrame, &src.endFrame);
            liq.sources.push_back(src);
        }
    }
    if (const json* fv = o.find("surface")) {
        const JsonObject so(r, *fv, o.child("surface"), {"radius", "smoothing"});
        readOptional(so, "radius", &liq.surfaceRadius, [&](const json& v, const std::string& p) {
            return r.number(v, p, "a particle radius in cells, from 0.5 to 4",
                            [](double x) { return x >= 0.5 && x <= 4; });
        });
        readOptional(so, "smoothing", &liq.surfaceSmoothing, [&](const json& v, const std::string& p) {
            return int(r.integer(v, p, "a number of smoothing passes from 0 to 8", 0, 8));
        });
    }
    if (scene->fire.enabled) {
        r.fail(root.child("liquid"), "a scene is either a liquid or a gas with fire, not both");
    }
}

}  // namespace scene_blocks
}  // namespace stoke
