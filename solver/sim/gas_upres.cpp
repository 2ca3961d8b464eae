// The up-res stage's order of work on the fine grid (gas_upres.h).
#include "solver/sim/gas_upres.h"

#include <cmath>
#include <limits>

#include "solver/core/errors.h"
#include "solver/core/field_scan.h"
#include "solver/core/parallel.h"
#include "solver/core/volume_integral.h"
#include "solver/sim/collider.h"
#include "solver/sim/emitter.h"
#include "solver/sim/scene.h"
#include "solver/step/combustion.h"
#include "solver/step/dissipation.h"

namespace stoke {

GasUpres::GasUpres(const Scene& scene, const std::vector<std::unique_ptr<Collider>>& colliders)
    : mFields(scene.grid, scene.gas.upres, scene.fire.enabled, scene.gas.ambientTemperature, scene.gas.advection)
{
    // Fine flags only with colliders (without, every cell is fluid and the stages take none).
    if (colliders.empty()) return;
    const GridSpec& f = mFields.fineGrid();
    mFlags.resize(f.nx, f.ny, f.nz, kCellFluid);
    voxelizeColliders(f, colliders, &mFlags);
    for (const auto& c : colliders) mCollidersMove |= c->moves();
}

namespace {

// Scales `fine` so that its total matches `coarseTotal` (units * m^3).
void matchTotal(const GridSpec& fineGrid, double coarseTotal, Array3f* fine)
{
    const double fineTotal = volumeIntegral(fineGrid, *fine);
    if (!(fineTotal > 0.0) || !(coarseTotal > 0.0)) return;
    const float s = float(coarseTotal / fineTotal);
    const size_t slab = size_t(fineGrid.nx) * size_t(fineGrid.ny);
    parallelFor(fineGrid.nz, [&](int k) {
        for (size_t n = slab * size_t(k), e = n + slab; n < e; ++n) (*fine)[n] *= s;
    });
}

}  // namespace

void GasUpres::step(const Scene& scene, const std::vector<std::unique_ptr<Collider>>& colliders,
                    const MacVelocity& vel, double coarseDensityTotal, const StepContext& c)
{
    const GridSpec& f = mFields.fineGrid();
    const bool fire = mFields.burns();
    WaveletTurbulence& w = mFields;
    if (mCollidersMove) voxelizeColliders(f, colliders, &mFlags);
    // The coarse step's order: sources, advection, dissipation (which also empties the solid
    // cells: a fine collider stays clean), combustion (which burns nothing inside a solid).
    Array3f* fuel = fire ? &w.fuel() : nullptr;
    applySources(scene, f, c.frame, c.timeEnd, c.dt, &w.density(), &w.temperature(), fuel, nullptr);
    applyColliderEmission(scene, f, colliders, c.frame, c.dt, &w.density(), &w.temperature(), fuel);
    w.advect(vel, c.dt, c.timeEnd);
    const GasSettings& gas = scene.gas;
    dissipate(f, mFlags, std::exp(-gas.dissipationDensity * c.dt), std::exp(-gas.dissipationTemperature * c.dt),
              gas.ambientTemperature, &w.density(), &w.temperature(), fuel, fire ? &w.flame() : nullptr);
    // After both grids' advection and dissipation, so that neither advection's own gain or loss
    // (MacCormack's is largest at a source's sharp edge) reaches the cache.
    matchTotal(f, coarseDensityTotal, &w.density());
    if (fire) {
        // The fine grid does not expand (the coarse projection owns the motion): no burned field.
        burnFuel(f, mFlags, scene.fire, c.dt, &w.fuel(), &w.flame(), &w.density(), &w.temperature(), nullptr);
        coolGas(f, scene.fire, gas.ambientTemperature, c.dt, &w.temperature());
    }
}

void GasUpres::checkWrites(int frame) const
{
    const WaveletTurbulence& w = mFields;
    const float kAny = -std::numeric_limits<float>::infinity();
    struct Named {
        const Array3f* a;
        const char* name;
        float lowest;
    };
    const Named fields[4] = {{&w.density(), "density (up-res)", kAny},
                             {&w.temperature(), "temperature (up-res)", 0.f},
                             {&w.fuel(), "fuel (up-res)", kAny},
                             {&w.flame(), "flame (up-res)", kAny}};
    for (const Named& f : fields) {
        if (f.a->size() == 0) continue;
        const size_t bad = firstInvalidSample(*f.a, f.lowest);
        if (bad == std::numeric_limits<size_t>::max()) continue;
        const size_t nx = size_t(f.a->nx()), ny = size_t(f.a->ny());
        throw SimulationError(invalidSampleMessage(frame, StageId::Upres, f.name, (*f.a)[bad], int(bad % nx),
                                                   int((bad / nx) % ny), int(bad / (nx * ny))));
    }
}

double GasUpres::totalDensity() const { return volumeIntegral(mFields.fineGrid(), mFields.density()); }

}  // namespace stoke
