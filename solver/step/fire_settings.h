// The scene's fire block: what combustion.h burns and cools with, and the embers it sheds (read by
// the ember particles of solver/sim/embers.h, which ride on the fire block in the scene file).
#pragma once

#include <cstddef>
#include <cstdint>

namespace stoke {

enum class CoolingModel { Radiative, Newtonian };

enum class ParticleIntegrator { Rk2, Rk3 };

// Ember and spark particles (solver/sim/embers.h), scene keys under fire.embers.
struct EmberSettings {
    bool enabled = false;
    float rate = 2000.f;          // particles per second per (kg-equivalent) unit of fuel burned:
                                  // count = rate * burned, burned = fuel burned in the cell this
                                  // substep * cell volume (m^3)
    float lifetime = 2.f;         // s, mean; each particle's lifetime varies +-50% (seeded)
    float drag = 4.f;             // 1/s: the slip velocity relaxes towards the fluid's at this rate
    float buoyancy = 0.02f;       // m/s^2 per kelvin of the particle above ambient, along up
    float coolingRate = 1.5f;     // 1/s: T relaxes to ambient as exp(-rate t)
    float deathTemperatureK = 500.f;
    float speedJitter = 0.3f;     // m/s: random initial slip (uniform in a ball of this radius)
    ParticleIntegrator integrator = ParticleIntegrator::Rk3;
    uint32_t seed = 1;
    size_t maxParticles = 2'000'000;
};

// Combustion (Nguyen, Fedkiw and Jensen 2002; Bridson, ch. 9): fuel above the ignition temperature
// burns at burnRate, releasing heat, flame, smoke and an expansion of the burning gas.
struct FireSettings {
    bool enabled = false;                 // the scene has a "fire" block
    float ignitionTemperatureK = 550.f;   // K: fuel in hotter cells burns
    float maxTemperatureK = 1900.f;       // K: heat release raises temperature at most to this
    float burnRate = 4.f;                 // 1/s: fuel decays as exp(-rate t) while burning
    float heatRelease = 1500.f;           // K per unit of fuel burned
    float smokeYield = 0.5f;              // density per unit of fuel burned
    float flameLifetime = 0.12f;          // s: flame fades as exp(-t / lifetime)
    float expansion = 0.3f;               // m^3 of hot gas per unit of fuel burned (0: off)
    CoolingModel cooling = CoolingModel::Radiative;
    float coolingRate = 2.f;              // 1/s (radiative: at the maximum temperature)
    float flameVorticity = 0.f;           // extra confinement strength where flame = 1
    EmberSettings embers;                 // "embers" block present: enabled
};

}  // namespace stoke
