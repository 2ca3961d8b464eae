// The scene's "sources" (docs/scenes.md, "Sources"): where density, fuel, heat and velocity enter
// the gas, over which frames, and with what noise on the rates.
#include "solver/sim/scene_blocks.h"

#include <string>

namespace stoke {
namespace scene_blocks {
namespace {

SourceNoise readNoise(const JsonReader& r, const json& v, const std::string& ptr)
{
    const JsonObject o(r, v, ptr, {"amplitude", "scale", "speed", "seed"});
    SourceNoise n;
    readOptional(o, "amplitude", &n.amplitude, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number in [0, 1] (fraction of the rates)",
                        [](double a) { return a >= 0 && a <= 1; });
    });
    readOptional(o, "scale", &n.scale, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a positive number of meters",
                        [](double a) { return float(a) > 0.f; });
    });
    readOptional(o, "speed", &n.speed, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number >= 0 (1/s)", [](double a) { return a >= 0; });
    });
    readOptional(o, "seed", &n.seed, [&](const json& x, const std::string& p) {
        return r.integer(x, p, "an integer in [0, 4294967295]", 0, 4294967295LL);
    });
    return n;
}

}  // namespace

void readSources(const JsonReader& r, const JsonObject& root, Scene* scene)
{
    const json* sv = root.find("sources");
    if (!sv) {
        return;
    }
    const std::string listPtr = root.child("sources");
    if (!sv->is_array()) {
        r.expected(listPtr, "an array of source objects", *sv);
    }
    UniqueNames names(r, listPtr, "source");
    for (size_t i = 0; i < sv->size(); ++i) {
        const std::string ptr = childPointer(listPtr, i);
        const JsonObject o(r, (*sv)[i], ptr,
                           {"name", "shape", "emit", "density", "fuel", "temperature", "velocity", "frames",
                            "noise"},
                           "a source object");
        Source s;
        s.name = names.read(o, i);
        s.shape = readShape(r, o.require("shape"), o.child("shape"));
        checkInsideDomain(r, s.shape, *scene, o.child("shape"));
        if (!o.has("density") && !o.has("fuel") && !o.has("temperature") && !o.has("velocity")) {
            r.fail(ptr, "a source needs at least one of \"density\", \"fuel\", \"temperature\", "
                        "\"velocity\"");
        }
        readOptional(o, "emit", &s.emit, [&](const json& v, const std::string& p) {
            return r.choice(v, p, {"volume", "surface"}) == 0 ? EmitRegion::Volume : EmitRegion::Surface;
        });
        readOptional(o, "fuel", &s.fuel, [&](const json& v, const std::string& p) {
            return r.number(v, p, "a number >= 0 (fuel per second)", [](double x) { return x >= 0; });
        });
        readOptional(o, "density", &s.density, [&](const json& v, const std::string& p) {
            return r.number(v, p, "a number >= 0 (density per second)",
                            [](double x) { return x >= 0; });
        });
        if (const json* tv = o.find("temperature")) {
            s.temperature = float(r.number(*tv, o.child("temperature"),
                                           "a temperature in kelvin > 0",
                                           [](double x) { return float(x) > 0.f; }));
        }
        if (const json* vv = o.find("velocity")) {
            s.velocity = r.vec3(*vv, o.child("velocity"), "m/s");
        }
        readFrameRange(r, o, *scene, &s.startFrame, &s.endFrame);
        if (const json* nv = o.find("noise")) {
            s.noise = readNoise(r, *nv, o.child("noise"));
        }
        scene->sources.push_back(std::move(s));
    }
}

}  // namespace scene_blocks
}  // namespace stoke
