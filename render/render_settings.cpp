// Validation of the render block, key by key, through the JSON reader the scene loader uses
// (solver/io/json_reader.h) and so with its messages (RFC 6901 pointers below /render, unknown
// keys rejected, values never clamped): docs/render.md, section "The render block".
#include "render/render_settings.h"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "solver/core/errors.h"
#include "solver/io/json_reader.h"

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

PointsSettings whitewaterPointsSettings()
{
    PointsSettings p;
    p.grid = "whitewater";
    p.radius = 0.00125f;
    p.intensity = 0.f;
    p.blackbody = false;
    p.scatter = Vec3(0.9f, 0.9f, 0.9f);
    return p;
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

// The render block's own kinds of value.
Vec3 readPosition(const JsonReader& r, const json& v, const std::string& ptr)
{
    return r.vec3(v, ptr, "m");
}

Vec3 readColor(const JsonReader& r, const json& v, const std::string& ptr)
{
    return r.vec3(v, ptr, "an array of 3 numbers >= 0 (linear Rec.709 RGB)", [](double x) { return x >= 0.0; });
}

// Normalised here: a light's direction and an up vector may be given at any length.
Vec3 readDirection(const JsonReader& r, const json& v, const std::string& ptr)
{
    const char* phrase = "a non-zero array of 3 numbers (a direction)";
    const Vec3 d = r.vec3(v, ptr, phrase, [](double) { return true; });
    if (!(length(d) > 0.f)) r.expected(ptr, phrase, v);
    return normalize(d);
}

std::string readGridName(const JsonReader& r, const json& v, const std::string& ptr)
{
    if (!v.is_string() || v.get<std::string>().empty()) r.expected(ptr, "a non-empty grid name", v);
    return v.get<std::string>();
}

// "directional" and "point" take one light object or an array of them.
template <class F>
void forEachLight(const JsonReader& r, const json& v, const std::string& ptr, F read)
{
    if (v.is_object()) {
        read(v, ptr);
    } else if (v.is_array()) {
        for (size_t n = 0; n < v.size(); ++n) read(v[n], childPointer(ptr, n));
    } else {
        r.expected(ptr, "a light object or an array of light objects", v);
    }
}

void readCamera(const JsonReader& r, const json& v, const std::string& ptr, CameraSettings* cam)
{
    const JsonObject o(r, v, ptr, {"position", "look_at", "up", "fov_deg", "resolution"});
    if (const json* p = o.find("position")) cam->position = readPosition(r, *p, o.child("position"));
    if (const json* p = o.find("look_at")) cam->lookAt = readPosition(r, *p, o.child("look_at"));
    if (const json* p = o.find("up")) cam->up = readDirection(r, *p, o.child("up"));
    readOptional(o, "fov_deg", &cam->fovDeg, [&](const json& x, const std::string& p) {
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

float readIntensity(const JsonReader& r, const JsonObject& o)
{
    float out = 1.f;
    readOptional(o, "intensity", &out, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number >= 0", [](double d) { return d >= 0.0; });
    });
    return out;
}

void readLights(const JsonReader& r, const json& v, const std::string& ptr, LightSettings* lights)
{
    const JsonObject o(r, v, ptr, {"directional", "point", "environment"});
    if (const json* d = o.find("directional")) {
        forEachLight(r, *d, o.child("directional"), [&](const json& lv, const std::string& lp) {
            const JsonObject l(r, lv, lp, {"direction", "color", "intensity"});
            DirectionalLight light;
            light.direction = readDirection(r, l.require("direction"), l.child("direction"));
            if (const json* c = l.find("color")) light.color = readColor(r, *c, l.child("color"));
            light.intensity = readIntensity(r, l);
            lights->directional.push_back(light);
        });
    }
    if (const json* pv = o.find("point")) {
        forEachLight(r, *pv, o.child("point"), [&](const json& lv, const std::string& lp) {
            const JsonObject l(r, lv, lp, {"position", "color", "intensity"});
            PointLight light;
            light.position = readPosition(r, l.require("position"), l.child("position"));
            if (const json* c = l.find("color")) light.color = readColor(r, *c, l.child("color"));
            light.intensity = readIntensity(r, l);
            lights->point.push_back(light);
        });
    }
    if (const json* ev = o.find("environment")) {
        const std::string ep = o.child("environment");
        const JsonObject e(r, *ev, ep, {"color", "zenith", "horizon", "up"});
        EnvironmentSettings& env = lights->environment;
        const bool constant = e.find("color") != nullptr;
        const bool gradient = e.find("zenith") != nullptr || e.find("horizon") != nullptr;
        if (constant == gradient)
            r.fail(ep, "give either \"color\" (a constant sky) or \"zenith\" and \"horizon\" (a gradient)");
        if (constant) {
            env.zenith = env.horizon = readColor(r, *e.find("color"), e.child("color"));
        } else {
            env.zenith = readColor(r, e.require("zenith"), e.child("zenith"));
            env.horizon = readColor(r, e.require("horizon"), e.child("horizon"));
        }
        if (const json* u = e.find("up")) env.up = readDirection(r, *u, e.child("up"));
    }
}

void readGrids(const JsonReader& r, const json& v, const std::string& ptr, GridNames* names)
{
    const JsonObject o(r, v, ptr, {"density", "temperature", "flame", "collider", "surface", "velocity"});
    auto name = [&](const json& x, const std::string& p) { return readGridName(r, x, p); };
    readOptional(o, "density", &names->density, name);
    readOptional(o, "temperature", &names->temperature, name);
    readOptional(o, "flame", &names->flame, name);
    readOptional(o, "collider", &names->collider, name);
    readOptional(o, "surface", &names->surface, name);
    readOptional(o, "velocity", &names->velocity, name);
}

void readColliders(const JsonReader& r, const json& v, const std::string& ptr, ColliderSettings* c)
{
    const JsonObject o(r, v, ptr, {"enabled", "albedo"});
    readOptional(o, "enabled", &c->enabled, [&](const json& x, const std::string& p) { return r.boolean(x, p); });
    if (const json* a = o.find("albedo"))
        c->albedo = r.vec3(*a, o.child("albedo"), "an array of 3 numbers in [0, 1] (RGB)",
                           [](double x) { return x >= 0.0 && x <= 1.0; });
}

void readWater(const JsonReader& r, const json& v, const std::string& ptr, WaterSettings* w)
{
    const JsonObject o(r, v, ptr, {"enabled", "absorption", "ior"});
    readOptional(o, "enabled", &w->enabled, [&](const json& x, const std::string& p) { return r.boolean(x, p); });
    if (const json* a = o.find("absorption"))
        w->absorption = r.vec3(*a, o.child("absorption"), "an array of 3 numbers >= 0 (absorption per channel, 1/m)",
                               [](double x) { return x >= 0.0; });
    readOptional(o, "ior", &w->ior, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number in [1, 4] (index of refraction)",
                        [](double d) { return d >= 1.0 && d <= 4.0; });
    });
}

void readGround(const JsonReader& r, const json& v, const std::string& ptr, GroundSettings* g)
{
    if (v.is_null()) {
        g->enabled = false;
        return;
    }
    const JsonObject o(r, v, ptr, {"height", "albedo", "checker", "shadow_catcher"});
    g->enabled = true;
    readOptional(o, "height", &g->height, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number (m, along the sky's up)", [](double) { return true; });
    });
    const char* albedoPhrase = "an array of 3 numbers in [0, 1] (RGB)";
    const auto unit = [](double x) { return x >= 0.0 && x <= 1.0; };
    if (const json* a = o.find("albedo")) g->albedo = r.vec3(*a, o.child("albedo"), albedoPhrase, unit);
    if (const json* c = o.find("checker"); c && !c->is_null()) {
        const std::string cp = o.child("checker");
        const JsonObject k(r, *c, cp, {"size_m", "albedo2"});
        g->checkerSize = r.number(k.require("size_m"), k.child("size_m"), "a positive number (m)",
                                  [](double d) { return d > 0.0; });
        if (const json* a = k.find("albedo2")) g->albedo2 = r.vec3(*a, k.child("albedo2"), albedoPhrase, unit);
    }
    readOptional(o, "shadow_catcher", &g->shadowCatcher,
                 [&](const json& x, const std::string& p) { return r.boolean(x, p); });
}

// "points": {"<grid>": {...}, ...}: each grid's settings; "embers" keeps its defaults unless given.
void readPoints(const JsonReader& r, const json& v, const std::string& ptr, std::vector<PointsSettings>* all)
{
    if (!v.is_object()) r.expected(ptr, "an object of points grids' settings by grid name", v);
    for (auto it = v.begin(); it != v.end(); ++it) {
        const std::string gp = childPointer(ptr, it.key());
        if (it.key().empty()) r.fail(gp, "a points grid's name must not be empty");
        auto found =
            std::find_if(all->begin(), all->end(), [&](const PointsSettings& p) { return p.grid == it.key(); });
        if (found == all->end()) {
            all->push_back(it.key() == "whitewater" ? whitewaterPointsSettings() : PointsSettings{});
            all->back().grid = it.key();
            found = all->end() - 1;
        }
        PointsSettings& p = *found;
        const JsonObject o(r, it.value(), gp, {"enabled", "radius_m", "intensity", "blackbody", "color", "scatter"});
        readOptional(o, "enabled", &p.enabled, [&](const json& x, const std::string& q) { return r.boolean(x, q); });
        readOptional(o, "radius_m", &p.radius, [&](const json& x, const std::string& q) {
            return r.number(x, q, "a positive number (m)", [](double d) { return d > 0.0; });
        });
        readOptional(o, "intensity", &p.intensity, [&](const json& x, const std::string& q) {
            return r.number(x, q, "a number >= 0", [](double d) { return d >= 0.0; });
        });
        readOptional(o, "blackbody", &p.blackbody,
                     [&](const json& x, const std::string& q) { return r.boolean(x, q); });
        if (const json* c = o.find("color")) p.color = readColor(r, *c, o.child("color"));
        if (const json* c = o.find("scatter"); c && !c->is_null())
            p.scatter = r.vec3(*c, o.child("scatter"), "an array of 3 numbers in [0, 1] (an albedo) or null",
                               [](double x) { return x >= 0.0 && x <= 1.0; });
    }
}

void readMotionBlur(const JsonReader& r, const json& v, const std::string& ptr, MotionBlurSettings* m)
{
    if (v.is_null()) {
        m->shutter = 0.f;
        return;
    }
    const JsonObject o(r, v, ptr, {"shutter"});
    m->shutter = float(r.number(o.require("shutter"), o.child("shutter"), "a number in [0, 2] (frames)",
                                [](double d) { return d >= 0.0 && d <= 2.0; }));
}

void readFireLight(const JsonReader& r, const json& v, const std::string& ptr, FireLightSettings* f)
{
    if (v.is_null()) {
        f->enabled = false;
        return;
    }
    const JsonObject o(r, v, ptr, {"enabled", "scale", "max_lights"});
    readOptional(o, "enabled", &f->enabled, [&](const json& x, const std::string& p) { return r.boolean(x, p); });
    readOptional(o, "scale", &f->scale, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number >= 0", [](double d) { return d >= 0.0; });
    });
    readOptional(o, "max_lights", &f->maxLights, [&](const json& x, const std::string& p) {
        return int(r.integer(x, p, "an integer in [1, 4096]", 1, 4096));
    });
}

void readEmission(const JsonReader& r, const json& v, const std::string& ptr, EmissionSettings* em)
{
    const JsonObject o(r, v, ptr,
                       {"field", "blackbody", "intensity", "temperature_scale", "temperature_offset", "color"});
    em->enabled = true;
    readOptional(o, "field", &em->field, [&](const json& x, const std::string& p) {
        return r.choice(x, p, {"flame", "temperature"}) == 0 ? EmissionField::Flame : EmissionField::Temperature;
    });
    readOptional(o, "blackbody", &em->blackbody, [&](const json& x, const std::string& p) { return r.boolean(x, p); });
    readOptional(o, "intensity", &em->intensity, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number >= 0 (1/m)", [](double d) { return d >= 0.0; });
    });
    readOptional(o, "temperature_scale", &em->temperatureScale, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a positive number (K per unit of the temperature grid)",
                        [](double d) { return d > 0.0; });
    });
    readOptional(o, "temperature_offset", &em->temperatureOffset, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number (K)", [](double) { return true; });
    });
    if (const json* c = o.find("color")) em->color = readColor(r, *c, o.child("color"));
}

void readVolume(const JsonReader& r, const json& v, const std::string& ptr, VolumeSettings* vol)
{
    const JsonObject o(r, v, ptr, {"density_scale", "albedo", "anisotropy", "emission"});
    readOptional(o, "density_scale", &vol->densityScale, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number >= 0 (extinction per unit density, 1/m)", [](double d) { return d >= 0.0; });
    });
    if (const json* a = o.find("albedo"))
        vol->albedo = r.vec3(*a, o.child("albedo"), "an array of 3 numbers in [0, 1] (RGB)",
                             [](double x) { return x >= 0.0 && x <= 1.0; });
    readOptional(o, "anisotropy", &vol->anisotropy, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number in (-1, 1) (Henyey-Greenstein g)",
                        [](double d) { return d > -1.0 && d < 1.0; });
    });
    if (const json* e = o.find("emission")) readEmission(r, *e, o.child("emission"), &vol->emission);
}

}  // namespace

RenderSettings parseRenderSettings(const std::string& jsonText, const std::string& file)
{
    RenderSettings s = defaultRenderSettings();
    if (jsonText.empty()) return s;
    const JsonReader r(file);
    json doc;
    try {
        doc = json::parse(jsonText);
    } catch (const json::exception& e) {
        throw SceneError(file + ": /render: invalid JSON (" + e.what() + ")");
    }
    const JsonObject o(r, doc, "/render",
                       {"camera", "lights", "grids", "volume", "colliders", "water", "ground", "points",
                        "motion_blur", "fire_light", "samples", "step", "seed", "exposure"});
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
    if (const json* g = o.find("ground")) readGround(r, *g, o.child("ground"), &s.ground);
    if (const json* p = o.find("points")) readPoints(r, *p, o.child("points"), &s.points);
    if (const json* m = o.find("motion_blur")) readMotionBlur(r, *m, o.child("motion_blur"), &s.motionBlur);
    if (const json* f = o.find("fire_light")) readFireLight(r, *f, o.child("fire_light"), &s.fireLight);
    readOptional(o, "samples", &s.samples, [&](const json& x, const std::string& p) {
        return int(r.integer(x, p, "an integer in [1, 65536] (samples per pixel)", 1, 65536));
    });
    readOptional(o, "step", &s.stepVoxels, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number in (0, 16] (voxels)", [](double d) { return d > 0.0 && d <= 16.0; });
    });
    readOptional(o, "seed", &s.seed, [&](const json& x, const std::string& p) {
        return uint32_t(r.integer(x, p, "an integer in [0, 4294967295]", 0, 4294967295LL));
    });
    readOptional(o, "exposure", &s.exposure, [&](const json& x, const std::string& p) {
        return r.number(x, p, "a number of stops in [-64, 64]", [](double d) { return std::fabs(d) <= 64.0; });
    });
    return s;
}

}  // namespace stoke
