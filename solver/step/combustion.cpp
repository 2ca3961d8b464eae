// Combustion and cooling, cell by cell; every update is exact for its ODE over dt so that the
// step is stable for any burn or cooling rate.
#include "solver/step/combustion.h"

#include <algorithm>
#include <cmath>

#include "solver/core/parallel.h"

namespace stoke {

void burnSpan(const FireSettings& fire, float dt, size_t count, const uint8_t* flags, float* fuel, float* flame,
              float* density, float* temperatureK, float* burned, double* fuelBurned, size_t* burningCells)
{
    const float burnFraction = 1.f - std::exp(-fire.burnRate * dt);
    const float flameKeep = std::exp(-dt / fire.flameLifetime);
    double sum = 0.0;
    size_t burning = 0;
    for (size_t n = 0; n < count; ++n) {
        float& f = fuel[n];
        float& t = temperatureK[n];
        float& fl = flame[n];
        fl *= flameKeep;
        float b = 0.f;
        if (f > 0.f && t > fire.ignitionTemperatureK && !(flags && isSolid(flags[n]))) {
            b = f * burnFraction;
            f -= b;
            // Heat release never pushes a cell past the maximum flame temperature, but it
            // does not cool a cell that is already hotter either.
            t = std::max(t, std::min(t + fire.heatRelease * b, fire.maxTemperatureK));
            density[n] += fire.smokeYield * b;
            // Flame is the reaction's intensity: the burn rate relative to one unit of fuel
            // burning at burnRate, clamped to the 0..1 a renderer expects.
            fl = std::max(fl, std::min(1.f, b / (fire.burnRate * dt)));
            sum += b;
            ++burning;
        }
        if (burned) burned[n] = b;
    }
    *fuelBurned += sum;
    *burningCells += burning;
}

CombustionReport burnFuel(const GridSpec& g, const FlagGrid& flags, const FireSettings& fire, float dt,
                          Array3f* fuel, Array3f* flame, Array3f* density, Array3f* temperatureK, Array3f* burned)
{
    const size_t slab = size_t(g.nx) * size_t(g.ny);
    std::vector<size_t> burning(size_t(g.nz), 0);
    const double fuelBurned = deterministicSum(g.nz, [&](int k) {
        const size_t o = slab * size_t(k);
        double sum = 0.0;
        burnSpan(fire, dt, slab, flags.size() ? flags.data() + o : nullptr, fuel->data() + o, flame->data() + o,
                 density->data() + o, temperatureK->data() + o, burned ? burned->data() + o : nullptr, &sum,
                 &burning[size_t(k)]);
        return sum;
    });
    CombustionReport r;
    r.fuelBurned = fuelBurned * double(g.dx) * double(g.dx) * double(g.dx);
    for (size_t c : burning) r.burningCells += c;
    return r;
}

void coolSpan(const FireSettings& fire, float ambientK, float dt, size_t count, float* temperatureK)
{
    if (fire.coolingRate <= 0.f) return;
    const float span = fire.maxTemperatureK - ambientK;
    const float newtonKeep = std::exp(-fire.coolingRate * dt);
    const bool radiative = fire.cooling == CoolingModel::Radiative;
    for (size_t n = 0; n < count; ++n) {
        float& t = temperatureK[n];
        const float excess = t - ambientK;
        if (excess <= 0.f) continue;  // only hot gas radiates its heat away
        if (radiative) {
            // theta(t) = theta0 / (1 + 3 rate theta0^3 t)^(1/3), the exact solution of
            // d(theta)/dt = -rate theta^4.
            const float th = excess / span;
            t = ambientK + span * th / std::cbrt(1.f + 3.f * fire.coolingRate * th * th * th * dt);
        } else {
            t = ambientK + excess * newtonKeep;
        }
    }
}

void coolGas(const GridSpec& g, const FireSettings& fire, float ambientK, float dt, Array3f* temperatureK)
{
    const size_t slab = size_t(g.nx) * size_t(g.ny);
    parallelFor(g.nz, [&](int k) { coolSpan(fire, ambientK, dt, slab, temperatureK->data() + slab * size_t(k)); });
}

void expansionDivergence(const GridSpec& g, const FireSettings& fire, float dt, Array3f* field)
{
    const float scale = fire.expansion / dt;
    const size_t slab = size_t(g.nx) * size_t(g.ny);
    parallelFor(g.nz, [&](int k) {
        for (size_t n = slab * size_t(k), end = n + slab; n < end; ++n) (*field)[n] *= scale;
    });
}

}  // namespace stoke
