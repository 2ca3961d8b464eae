#include "solver/step/sparse_advection.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "solver/core/parallel.h"
#include "solver/step/advection.h"
#include "solver/step/tile_bricks.h"

namespace stoke {
void advectTiled(AdvectionScheme scheme, const GridSpec& g, const TileIndex& cells, const TiledMac& vel, float dt,
                 const std::vector<TiledField*>& scalars, TiledMac* velOut)
{
    // The farthest backtrace in cells along any axis; MacCormack's backward pass traces the forward
    // values, which are right only a backtrace inside the box: twice that, plus a cell for each
    // trilinear bracket and one for the midpoint's velocity.
    const double s = double(dt) / double(g.dx);
    int reach = 0;
    for (int a = 0; a < 3; ++a) reach = std::max(reach, int(std::ceil(s * maxAbs(vel.component(a), true))));
    const int apron = scheme == AdvectionScheme::MacCormack ? 2 * (reach + 1) + 1 : reach + 2;
    const std::vector<TileBrick> bricks = activeBricks(g, cells, std::max(1, kBrickCells / cells.tile()), apron);

    std::vector<std::vector<float>> outs(scalars.size());
    for (size_t c = 0; c < scalars.size(); ++c) outs[c].resize(scalars[c]->values().size());
    for (int a = 0; a < 3; ++a) velOut->component(a).values().resize(vel.component(a).values().size());

    std::vector<Array3f> box(scalars.size());
    MacVelocity boxVel, boxOut;
    for (const TileBrick& b : bricks) {
        const GridSpec bg = b.box(g.dx);
        boxVel.resize(bg);
        boxOut.resize(bg);
        gatherBrick(vel, b.lo, &boxVel);
        std::vector<const Array3f*> src;
        std::vector<Array3f*> dst;
        for (size_t c = 0; c < scalars.size(); ++c) {
            box[c].resize(bg.nx, bg.ny, bg.nz);
            gatherBrick(*scalars[c], b.lo, &box[c]);
            src.push_back(&box[c]);
            dst.push_back(&box[c]);
        }
        Advector advector(bg);
        // Every scalar shares one backtrace; each is advected in place.
        if (!scalars.empty()) advector.advectScalars(scheme, boxVel, dt, src, dst);
        advector.advectVelocity(scheme, boxVel, dt, &boxOut);
        for (size_t c = 0; c < scalars.size(); ++c) scatterBrick(box[c], b, scalars[c]->index(), outs[c].data());
        for (int a = 0; a < 3; ++a)
            scatterBrick(boxOut.component(a), b, vel.component(a).index(), velOut->component(a).values().data());
    }
    for (size_t c = 0; c < scalars.size(); ++c) scalars[c]->values().swap(outs[c]);
}

}  // namespace stoke
