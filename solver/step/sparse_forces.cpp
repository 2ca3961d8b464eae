#include "solver/step/sparse_forces.h"

#include <algorithm>

#include "solver/core/cell_flags.h"
#include "solver/step/forces.h"
#include "solver/step/tile_bricks.h"

namespace stoke {
namespace {

constexpr int kApron = 3;

}  // namespace

void addTiledForces(const GridSpec& g, const TileIndex& cells, const TiledForceInputs& in, float dt,
                    const TiledMac& vel, TiledMac* out)
{
    for (int a = 0; a < 3; ++a) out->component(a).values().resize(vel.component(a).values().size());
    const bool confine = in.epsilon > 0.f || (in.boostField && in.boost > 0.f);
    MacVelocity boxVel;
    Array3f density, temperature, boost;
    FlagGrid flags;
    for (const TileBrick& b : activeBricks(g, cells, std::max(1, kBrickCells / cells.tile()), kApron)) {
        const GridSpec bg = b.box(g.dx);
        boxVel.resize(bg);
        gatherBrick(vel, b.lo, &boxVel);
        density.resize(bg.nx, bg.ny, bg.nz);
        temperature.resize(bg.nx, bg.ny, bg.nz);
        gatherBrick(*in.density, b.lo, &density);
        gatherBrick(*in.temperatureK, b.lo, &temperature);
        flags.resize(bg.nx, bg.ny, bg.nz, kCellFluid);
        if (in.flags) gatherBrick(*in.flags, b.lo, &flags);
        addBuoyancy(bg, flags, density, temperature, in.ambientK, in.alpha, in.beta, in.up, dt, &boxVel);
        if (confine) {
            const bool boosted = in.boostField && in.boost > 0.f;
            if (boosted) {
                boost.resize(bg.nx, bg.ny, bg.nz);
                gatherBrick(*in.boostField, b.lo, &boost);
            }
            VorticityConfinement(bg).apply(flags, in.epsilon, dt, &boxVel, boosted ? &boost : nullptr,
                                           boosted ? in.boost : 0.f);
        }
        for (int a = 0; a < 3; ++a)
            scatterBrick(boxVel.component(a), b, vel.component(a).index(), out->component(a).values().data());
    }
}

}  // namespace stoke
