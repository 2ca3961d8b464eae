// Validation of the render block, key by key, with the scene loader's message format (RFC 6901
// pointers below /render, unknown keys rejected, values never clamped): docs/render.md, section
// "The render block".
#include "render/render_settings.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <limits>

#include <nlohmann/json.hpp>

#include "solver/core/errors.h"

namespace stoke {

bool EnvironmentSettings::isBlack() const
{
    return zenith.x <= 0.f && zenith.y <= 0.f && zenith.z <= 0.f && horizon.x <= 0.f &&
           horizon.y <= 0.f && horizon.z <= 0.f;
}

Vec3 EnvironmentSettings::radiance(const Vec3& dir, const Vec3& skyUp) const
{
    // Linear in the elevation's sine from the horizon (and everything below it) to the zenith;
    // written as an offset from the horizon so that a constant sky is exactly its colour.
    const float s = std::max(0.f, std::min(1.f, dot(dir, skyUp)));
    return horizon + (zenith - horizon) * s;
}

RenderSettings defaultRenderSettings()
{
    RenderSettings s;
    DirectionalLight key;
    key.direction = normalize(Vec3(-0.5f, -1.f, -0.35f));
    key.color = Vec3(1.f, 0.96f, 0.9f);
    key.intensity = 16.f;
    s.lights.directional.push_back(key);
    s.lights.environment.zenith = Vec3(0.22f, 0.28f, 0.38f);
    s.lights.environment.horizon = Vec3(0.42f, 0.44f, 0.47f);
    return s;
}

EnvironmentSettings liquidSceneEnvironment()
{
    EnvironmentSettings env;
    env.zenith = Vec3(0.55f, 0.75f, 1.1f);
    env.horizon = Vec3(0.06f, 0.055f, 0.05f);
    return env;
}

namespace {

using json = nlohmann::json;

std::string escapeToken(const std::string& key)
{
    std::string out;
    for (char c : key) {
        if (c == '~') {
            out += "~0";
        } else if (c == '/') {
            out += "~1";
        } else {
            out += c;
        }
    }
    return out;
}

std::string dumpShort(const json& v)
{
    std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
    if (s.size() > 80) s = s.substr(0, 77) + "...";
    return s;
}

class Reader {
public:
    explicit Reader(std::string file) : mFile(std::move(file)) {}

    [[noreturn]] void fail(const std::string& ptr, const std::string& what) const
    {
        throw SceneError(mFile + ": " + ptr + ": " + what);
    }
    [[noreturn]] void expected(const std::string& ptr, const std::string& phrase, const json& got) const
    {
        fail(ptr, "expected " + phrase + ", got " + dumpShort(got));
    }

    template <class Pred>
    float number(const json& v, const std::string& ptr, const std::string& phrase, Pred ok) const
    {
        if (!v.is_number()) expected(ptr, phrase, v);
        const double x = v.get<double>();
        if (!std::isfinite(x) || std::fabs(x) > double(std::numeric_limits<float>::max()) || !ok(x))
            expected(ptr, phrase, v);
        return float(x);
    }

    long long integer(const json& v, const std::string& ptr, const std::string& phrase, long long lo,
                      long long hi) const
    {
        if (!v.is_number_integer()) expected(ptr, phrase, v);
        if (v.is_number_unsigned() && v.get<unsigned long long>() > static_cast<unsigned long long>(hi))
            expected(ptr, phrase, v);
        const long long x = v.get<long long>();
        if (x < lo || x > hi) expected(ptr, phrase, v);
        return x;
    }

    template <class Pred>
    Vec3 vec3(const json& v, const std::string& ptr, const std::string& phrase, Pred ok) const
    {
        if (!v.is_array() || v.size() != 3) expected(ptr, phrase, v);
        Vec3 out;
        for (int a = 0; a < 3; ++a) {
            const json& e = v[size_t(a)];
            if (!e.is_number()) expected(ptr, phrase, v);
            const double x = e.get<double>();
            if (!std::isfinite(x) || std::fabs(x) > double(std::numeric_limits<float>::max()) || !ok(x))
                expected(ptr, phrase, v);
            out[a] = float(x);
        }
        return out;
    }
    Vec3 position(const json& v, const std::string& ptr) const
    {
        return vec3(v, ptr, "an array of 3 numbers (m)", [](double) { return true; });
    }
    Vec3 color(const json& v, const std::string& ptr) const
    {
        return vec3(v, ptr, "an array of 3 numbers >= 0 (linear Rec.709 RGB)",
                    [](double x) { return x >= 0.0; });
    }
    Vec3 direction(const json& v, const std::string& ptr) const
    {
        const Vec3 d = vec3(v, ptr, "a non-zero array of 3 numbers (a direction)", [](double) { return true; });
        if (!(length(d) > 0.f)) expected(ptr, "a non-zero array of 3 numbers (a direction)", v);
        return normalize(d);
    }
    bool boolean(const json& v, const std::string& ptr) const
    {
        if (!v.is_boolean()) expected(ptr, "true or false", v);
        return v.get<bool>();
    }
    std::string gridName(const json& v, const std::string& ptr) const
    {
        if (!v.is_string() || v.get<std::string>().empty()) expected(ptr, "a non-empty grid name", v);
        return v.get<std::string>();
    }

private:
    std::string mFile;
};

// An object whose keys are checked against an allowed list.
class Obj {
public:
    Obj(const Reader& r, const json& v, std::string ptr, std::initializer_list<const char*> allowed)
        : mR(r), mV(v), mPtr(std::move(ptr))
    {
        if (!v.is_object()) r.expected(mPtr, "a JSON object", v);
        std::vector<std::string> keys(allowed.begin(), allowed.end());
        std::sort(keys.begin(), keys.end());
        for (auto it = v.begin(); it != v.end(); ++it) {
            if (std::binary_search(keys.begin(), keys.end(), it.key())) continue;
            std::string list;
            for (const std::string& k : keys) list += (list.empty() ? "" : ", ") + k;
            r.fail(child(it.key()), "unknown key (expected one of: " + list + ")");
        }
    }
    const json* find(const char* key) const
    {
        const auto it = mV.find(key);
        return it == mV.end() ? nullptr : &*it;
    }
    const json& require(const char* key) const
    {
        const json* v = find(key);
        if (!v) mR.fail(mPtr, std::string("missing required key \"") + key + "\"");
        return *v;
    }
    std::string child(const std::string& key) const { return mPtr + "/" + escapeToken(key); }
    const std::string& ptr() const { return mPtr; }

    // Calls read(value, pointer) for the key when present and stores the result.
    template <class T, class F>
    void optional(const char* key, T* out, F read) const
    {
        if (const json* v = find(key)) *out = read(*v, child(key));
    }

private:
    const Reader& mR;
    const json& mV;
    std::string mPtr;
};

// "directional" and "point" take one light object or an array of them.
template <class F>
void forEachLight(const Reader& r, const json& v, const std::string& ptr, F read)
{
    if (v.is_object()) {
        read(v, ptr);
    } else if (v.is_array()) {
        for (size_t n = 0; n < v.size(); ++n) read(v[n], ptr + "/" + std::to_string(n));
    } else {
        r.expected(ptr, "a light object or an array of light objects", v);
    }
}

void readCamera(const Reader& r, const json& v, const std::string& ptr, CameraSettings* cam)
{
    const Obj o(r, v, ptr, {"position", "look_at", "up", "fov_deg", "resolution"});
    if (const json* p = o.find("position")) cam->position = r.position(*p, o.child("position"));
    if (const json* p = o.find("look_at")) cam->lookAt = r.position(*p, o.child("look_at"));
    if (const json* p = o.find("up")) cam->up = r.direction(*p, o.child("up"));
    o.optional("fov_deg", &cam->fovDeg, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number of degrees in (0, 180)", [](double d) { return d > 0.0 && d < 180.0; });
    });
    if (const json* res = o.find("resolution")) {
        const std::string p = o.child("resolution");
        const char* phrase = "an array [width, height] of integers in [1, 16384] (pixels)";
        if (!res->is_array() || res->size() != 2) r.expected(p, phrase, *res);
        for (size_t a = 0; a < 2; ++a)
            if (!(*res)[a].is_number_integer()) r.expected(p, phrase, *res);
        const long long w = (*res)[0].get<long long>(), h = (*res)[1].get<long long>();
        if (w < 1 || w > 16384 || h < 1 || h > 16384) r.expected(p, phrase, *res);
        cam->width = int(w);
        cam->height = int(h);
    }
    if (cam->position && cam->lookAt && !(length(*cam->position - *cam->lookAt) > 0.f))
        r.fail(ptr, "position and look_at are the same point");
}

float readIntensity(const Reader& r, const Obj& o)
{
    float out = 1.f;
    o.optional("intensity", &out, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number >= 0", [](double d) { return d >= 0.0; });
    });
    return out;
}

void readLights(const Reader& r, const json& v, const std::string& ptr, LightSettings* lights)
{
    const Obj o(r, v, ptr, {"directional", "point", "environment"});
    if (const json* d = o.find("directional")) {
        forEachLight(r, *d, o.child("directional"), [&](const json& lv, const std::string& lp) {
            const Obj l(r, lv, lp, {"direction", "color", "intensity"});
            DirectionalLight light;
            light.direction = r.direction(l.require("direction"), l.child("direction"));
            if (const json* c = l.find("color")) light.color = r.color(*c, l.child("color"));
            light.intensity = readIntensity(r, l);
            lights->directional.push_back(light);
        });
    }
    if (const json* pv = o.find("point")) {
        forEachLight(r, *pv, o.child("point"), [&](const json& lv, const std::string& lp) {
            const Obj l(r, lv, lp, {"position", "color", "intensity"});
            PointLight light;
            light.position = r.position(l.require("position"), l.child("position"));
            if (const json* c = l.find("color")) light.color = r.color(*c, l.child("color"));
            light.intensity = readIntensity(r, l);
            lights->point.push_back(light);
        });
    }
    if (const json* ev = o.find("environment")) {
        const std::string ep = o.child("environment");
        const Obj e(r, *ev, ep, {"color", "zenith", "horizon", "up"});
        EnvironmentSettings& env = lights->environment;
        const bool constant = e.find("color") != nullptr;
        const bool gradient = e.find("zenith") != nullptr || e.find("horizon") != nullptr;
        if (constant == gradient)
            r.fail(ep, "give either \"color\" (a constant sky) or \"zenith\" and \"horizon\" (a gradient)");
        if (constant) {
            env.zenith = env.horizon = r.color(*e.find("color"), e.child("color"));
        } else {
            env.zenith = r.color(e.require("zenith"), e.child("zenith"));
            env.horizon = r.color(e.require("horizon"), e.child("horizon"));
        }
        if (const json* u = e.find("up")) env.up = r.direction(*u, e.child("up"));
    }
}

void readGrids(const Reader& r, const json& v, const std::string& ptr, GridNames* names)
{
    const Obj o(r, v, ptr, {"density", "temperature", "flame", "collider", "surface"});
    auto name = [&](const json& x, const std::string& p) { return r.gridName(x, p); };
    o.optional("density", &names->density, name);
    o.optional("temperature", &names->temperature, name);
    o.optional("flame", &names->flame, name);
    o.optional("collider", &names->collider, name);
    o.optional("surface", &names->surface, name);
}

void readColliders(const Reader& r, const json& v, const std::string& ptr, ColliderSettings* c)
{
    const Obj o(r, v, ptr, {"enabled", "albedo"});
    o.optional("enabled", &c->enabled, [&](const json& x, const std::string& p) { return r.boolean(x, p); });
    if (const json* a = o.find("albedo"))
        c->albedo = r.vec3(*a, o.child("albedo"), "an array of 3 numbers in [0, 1] (RGB)",
                           [](double x) { return x >= 0.0 && x <= 1.0; });
}

void readWater(const Reader& r, const json& v, const std::string& ptr, WaterSettings* w)
{
    const Obj o(r, v, ptr, {"enabled", "absorption", "ior"});
    o.optional("enabled", &w->enabled, [&](const json& x, const std::string& p) { return r.boolean(x, p); });
    if (const json* a = o.find("absorption"))
        w->absorption = r.vec3(*a, o.child("absorption"), "an array of 3 numbers >= 0 (absorption per channel, 1/m)",
                               [](double x) { return x >= 0.0; });
    o.optional("ior", &w->ior, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number in [1, 4] (index of refraction)", [](double d) { return d >= 1.0 && d <= 4.0; });
    });
}

void readEmission(const Reader& r, const json& v, const std::string& ptr, EmissionSettings* em)
{
    const Obj o(r, v, ptr,
                {"field", "blackbody", "intensity", "temperature_scale", "temperature_offset", "color"});
    em->enabled = true;
    if (const json* f = o.find("field")) {
        const std::string p = o.child("field");
        if (!f->is_string() || (f->get<std::string>() != "flame" && f->get<std::string>() != "temperature"))
            r.expected(p, "one of \"flame\", \"temperature\"", *f);
        em->field = f->get<std::string>() == "flame" ? EmissionField::Flame : EmissionField::Temperature;
    }
    o.optional("blackbody", &em->blackbody, [&](const json& x, const std::string& p) { return r.boolean(x, p); });
    o.optional("intensity", &em->intensity, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number >= 0 (1/m)", [](double d) { return d >= 0.0; });
    });
    o.optional("temperature_scale", &em->temperatureScale, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a positive number (K per unit of the temperature grid)",
                        [](double d) { return d > 0.0; });
    });
    o.optional("temperature_offset", &em->temperatureOffset, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number (K)", [](double) { return true; });
    });
    if (const json* c = o.find("color")) em->color = r.color(*c, o.child("color"));
}

void readVolume(const Reader& r, const json& v, const std::string& ptr, VolumeSettings* vol)
{
    const Obj o(r, v, ptr, {"density_scale", "albedo", "anisotropy", "emission"});
    o.optional("density_scale", &vol->densityScale, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number >= 0 (extinction per unit density, 1/m)", [](double d) { return d >= 0.0; });
    });
    if (const json* a = o.find("albedo"))
        vol->albedo = r.vec3(*a, o.child("albedo"), "an array of 3 numbers in [0, 1] (RGB)",
                             [](double x) { return x >= 0.0 && x <= 1.0; });
    o.optional("anisotropy", &vol->anisotropy, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number in (-1, 1) (Henyey-Greenstein g)", [](double d) { return d > -1.0 && d < 1.0; });
    });
    if (const json* e = o.find("emission")) readEmission(r, *e, o.child("emission"), &vol->emission);
}

}  // namespace

RenderSettings parseRenderSettings(const std::string& jsonText, const std::string& file)
{
    RenderSettings s = defaultRenderSettings();
    if (jsonText.empty()) return s;
    const Reader r(file);
    json doc;
    try {
        doc = json::parse(jsonText);
    } catch (const json::exception& e) {
        throw SceneError(file + ": /render: invalid JSON (" + e.what() + ")");
    }
    const Obj o(r, doc, "/render",
                {"camera", "lights", "grids", "volume", "colliders", "water", "samples", "step", "seed", "exposure"});
    if (const json* c = o.find("camera")) readCamera(r, *c, o.child("camera"), &s.camera);
    if (const json* l = o.find("lights")) {
        s.lights = LightSettings{};  // a lights block lists every light: no default key or sky
        s.lightsGiven = true;
        readLights(r, *l, o.child("lights"), &s.lights);
    }
    if (const json* g = o.find("grids")) readGrids(r, *g, o.child("grids"), &s.grids);
    if (const json* v = o.find("volume")) readVolume(r, *v, o.child("volume"), &s.volume);
    if (const json* c = o.find("colliders")) readColliders(r, *c, o.child("colliders"), &s.colliders);
    if (const json* w = o.find("water")) readWater(r, *w, o.child("water"), &s.water);
    o.optional("samples", &s.samples, [&](const json& x, const std::string& p) {
        return int(r.integer(x, p, "an integer in [1, 65536] (samples per pixel)", 1, 65536));
    });
    o.optional("step", &s.stepVoxels, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number in (0, 16] (voxels)", [](double d) { return d > 0.0 && d <= 16.0; });
    });
    o.optional("seed", &s.seed, [&](const json& x, const std::string& p) {
        return uint32_t(r.integer(x, p, "an integer in [0, 4294967295]", 0, 4294967295LL));
    });
    o.optional("exposure", &s.exposure, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number of stops in [-64, 64]", [](double d) { return std::fabs(d) <= 64.0; });
    });
    return s;
}

}  // namespace stoke
