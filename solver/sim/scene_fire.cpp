// The scene's "fire" block (docs/scenes.md, "Fire" and "Embers"): combustion, flame and cooling
// settings, and the ember particles a fire throws.
#include "solver/sim/scene_blocks.h"

#include <string>

namespace stoke {
namespace scene_blocks {
namespace {

void readEmbers(const JsonReader& r, const json& v, const std::string& ptr, EmberSettings* e)
{
    const JsonObject o(r, v, ptr,
                       {"rate", "lifetime", "drag", "buoyancy", "cooling_rate", "death_temperature", "speed_jitter",
                        "integrator", "seed", "max_particles"});
    e->enabled = true;
    const auto positive = [](double x) { return float(x) > 0.f; };
    const auto nonNegative = [](double x) { return x >= 0; };
    readOptional(o, "rate", &e->rate, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a number >= 0 (particles per unit of fuel burned per m^3)", nonNegative);
    });
    readOptional(o, "lifetime", &e->lifetime, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a time > 0 (s)", positive);
    });
    readOptional(o, "drag", &e->drag, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a rate >= 0 (1/s)", nonNegative);
    });
    readOptional(o, "buoyancy", &e->buoyancy, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a number >= 0 (m/s^2 per kelvin above ambient)", nonNegative);
    });
    readOptional(o, "cooling_rate", &e->coolingRate, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a rate >= 0 (1/s)", nonNegative);
    });
    readOptional(o, "death_temperature", &e->deathTemperatureK, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a temperature in kelvin > 0", positive);
    });
    readOptional(o, "speed_jitter", &e->speedJitter, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a speed >= 0 (m/s)", nonNegative);
    });
    readOptional(o, "integrator", &e->integrator, [&](const json& v, const std::string& p) {
        return r.choice(v, p, {"rk2", "rk3"}) == 0 ? ParticleIntegrator::Rk2 : ParticleIntegrator::Rk3;
    });
    readOptional(o, "seed", &e->seed, [&](const json& v, const std::string& p) {
        return uint32_t(r.integer(v, p, "an integer seed >= 0", 0, 4294967295LL));
    });
    readOptional(o, "max_particles", &e->maxParticles, [&](const json& v, const std::string& p) {
        // ids are stored as int32 in the VDB points grid (what Houdini reads), so the cap stays below 2^31
        return size_t(r.integer(v, p, "an integer from 1 to 100000000", 1, 100000000));
    });
}

}  // namespace

void readFire(const JsonReader& r, const JsonObject& root, FireSettings* fire)
{
    const json* fv = root.find("fire");
    if (!fv) {
        return;
    }
    fire->enabled = true;
    const JsonObject o(r, *fv, root.child("fire"),
                       {"ignition_temperature", "max_temperature", "burn_rate", "heat_release", "smoke_yield",
                        "flame_lifetime", "expansion", "cooling", "flame_vorticity", "embers"});
    const auto positive = [](double x) { return float(x) > 0.f; };
    const auto nonNegative = [](double x) { return x >= 0; };
    readOptional(o, "ignition_temperature", &fire->ignitionTemperatureK,
                 [&](const json& v, const std::string& p) {
                     return r.number(v, p, "a temperature in kelvin > 0", positive);
                 });
    readOptional(o, "max_temperature", &fire->maxTemperatureK, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a temperature in kelvin > 0", positive);
    });
    readOptional(o, "burn_rate", &fire->burnRate, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a rate > 0 (1/s)", positive);
    });
    readOptional(o, "heat_release", &fire->heatRelease, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a number >= 0 (kelvin per unit of fuel burned)", nonNegative);
    });
    readOptional(o, "smoke_yield", &fire->smokeYield, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a number >= 0 (density per unit of fuel burned)", nonNegative);
    });
    readOptional(o, "flame_lifetime", &fire->flameLifetime, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a time > 0 (s)", positive);
    });
    readOptional(o, "expansion", &fire->expansion, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a number >= 0 (m^3 of gas per unit of fuel burned)", nonNegative);
    });
    readOptional(o, "flame_vorticity", &fire->flameVorticity, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a number >= 0 (extra confinement strength in flames)", nonNegative);
    });
    if (const json* cv = o.find("cooling")) {
        const JsonObject c(r, *cv, o.child("cooling"), {"model", "rate"});
        readOptional(c, "model", &fire->cooling, [&](const json& v, const std::string& p) {
            return r.choice(v, p, {"radiative", "newtonian"}) == 0 ? CoolingModel::Radiative
                                                                    : CoolingModel::Newtonian;
        });
        readOptional(c, "rate", &fire->coolingRate, [&](const json& v, const std::string& p) {
            return r.number(v, p, "a rate >= 0 (1/s)", nonNegative);
        });
    }
    if (const json* ev = o.find("embers")) readEmbers(r, *ev, o.child("embers"), &fire->embers);
    if (!(fire->maxTemperatureK > fire->ignitionTemperatureK)) {
        r.fail(o.child("max_temperature"), "must be above ignition_temperature (" +
                                               std::to_string(int(fire->ignitionTemperatureK)) + " K)");
    }
}

}  // namespace scene_blocks
}  // namespace stoke
