// The scene's "liquid" block (docs/scenes.md, "Liquid"): the FLIP/APIC method, the regions filled
// at the start, the liquid sources and the surface's reconstruction.
#include "solver/sim/scene_blocks.h"

#include <cmath>
#include <string>

namespace stoke {
namespace scene_blocks {
namespace {

// "whitewater": {...} (docs/scenes.md, "Whitewater"); {} takes every default.
void readWhitewater(const JsonReader& r, const json& v, const std::string& ptr, WhitewaterSettings* w)
{
    const JsonObject o(r, v, ptr,
                       {"trapped_air", "wave_crest", "kinetic_energy", "trapped_air_rate", "wave_crest_rate",
                        "foam_lifetime", "spray_drag", "bubble_buoyancy", "bubble_drag", "max_particles", "seed"});
    w->enabled = true;
    auto clamp = [&](const char* key, const char* unit, PotentialClamp* c) {
        const json* cv = o.find(key);
        if (!cv) return;
        const std::string p = o.child(key);
        const std::string phrase = std::string("[min, max] with 0 <= min < max (") + unit + ")";
        if (!cv->is_array() || cv->size() != 2 || !(*cv)[0].is_number() || !(*cv)[1].is_number())
            r.expected(p, phrase, *cv);
        const double lo = (*cv)[0].get<double>(), hi = (*cv)[1].get<double>();
        if (!(lo >= 0.0 && hi > lo && std::isfinite(hi))) r.expected(p, phrase, *cv);
        *c = PotentialClamp{float(lo), float(hi)};
    };
    clamp("trapped_air", "m/s", &w->trappedAir);
    clamp("wave_crest", "dimensionless", &w->waveCrest);
    clamp("kinetic_energy", "J/kg", &w->kinetic);
    auto nonNegative = [&](const char* key, const char* phrase, float* out) {
        readOptional(o, key, out, [&](const json& x, const std::string& p) {
            return r.number(x, p, phrase, [](double d) { return d >= 0.0; });
        });
    };
    nonNegative("trapped_air_rate", "a number >= 0 (particles per second per cell)", &w->trappedAirRate);
    nonNegative("wave_crest_rate", "a number >= 0 (particles per second per cell)", &w->waveCrestRate);
    nonNegative("spray_drag", "a number >= 0 (1/s)", &w->sprayDrag);
    nonNegative("bubble_buoyancy", "a number >= 0 (times |g|)", &w->bubbleBuoyancy);
    nonNegative("bubble_drag", "a number >= 0 (1/s)", &w->bubbleDrag);
    readOptional(o, "foam_lifetime", &w->foamLifetime, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a positive number (s)", [](double d) { return d > 0.0; });
    });
    readOptional(o, "max_particles", &w->maxParticles, [&](const json& x, const std::string& p) {
        return size_t(r.integer(x, p, "an integer from 0 to 100000000", 0, 100000000));
    });
    readOptional(o, "seed", &w->seed, [&](const json& x, const std::string& p) {
        return uint32_t(r.integer(x, p, "an integer from 0 to 4294967295", 0, 4294967295LL));
    });
}

}  // namespace

void readLiquid(const JsonReader& r, const JsonObject& root, Scene* scene)
{
    const json* lv = root.find("liquid");
    if (!lv) {
        return;
    }
    LiquidSettings& liq = scene->liquid;
    liq.enabled = true;
    const JsonObject o(r, *lv, root.child("liquid"),
                       {"method", "flip_ratio", "particles_per_cell", "seed", "regions", "sources", "surface",
                        "whitewater"});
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
    if (const json* wv = o.find("whitewater"); wv && !wv->is_null())
        readWhitewater(r, *wv, o.child("whitewater"), &liq.whitewater);
    if (scene->fire.enabled) {
        r.fail(root.child("liquid"), "a scene is either a liquid or a gas with fire, not both");
    }
}

}  // namespace scene_blocks
}  // namespace stoke
