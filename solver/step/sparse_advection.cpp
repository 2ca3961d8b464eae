#include "solver/step/sparse_advection.h"

#include <vector>

#include "solver/step/interp_trilinear.h"

namespace stoke {
namespace {

using interp::Bracket;
using interp::TiledLattice;
using interp::TiledVelocityLattice;

// Calls body(n, gx, gy, gz) for every stored sample of `index`'s tiles (n its place in the pool)
// with its departure point after s cells per (m/s), in the lattice's own index space.
template <int kAxis, typename Body>
void forEachDeparture(const TileIndex& index, const TiledVelocityLattice& vel, float s, const Body& body)
{
    const float halfS = 0.5f * s;
    const size_t perTile = index.valuesPerTile();
    forEachTile(index, [&](size_t slot, int i0, int j0, int k0, int ni, int nj, int nk) {
        for (int k = k0; k < k0 + nk; ++k)
            for (int j = j0; j < j0 + nj; ++j)
                for (int i = i0; i < i0 + ni; ++i) {
                    float gx, gy, gz;
                    interp::departureAt<kAxis, false>(vel, s, halfS, i, j, k, &gx, &gy, &gz);
                    body(slot * perTile + index.offsetInTile(i, j, k), gx, gy, gz);
                }
    });
}

// One field of layout kAxis (-1: cell centred) carried along vel by s cells per (m/s), into `out`
// (laid out as src's values; never src's own storage, which the traces keep reading).
template <int kAxis>
void advectField(AdvectionScheme scheme, const TiledVelocityLattice& vel, float s, const TiledField& src,
                 std::vector<float>* out)
{
    const TileIndex& index = src.index();
    const TiledLattice in(src);
    out->resize(src.values().size());
    float* o = out->data();
    auto brackets = [&](const TiledLattice& f, float gx, float gy, float gz, Bracket b[3]) {
        b[0] = interp::bracket(f.x, gx);
        b[1] = interp::bracket(f.y, gy);
        b[2] = interp::bracket(f.z, gz);
    };
    if (scheme == AdvectionScheme::SemiLagrangian) {
        forEachDeparture<kAxis>(index, vel, s, [&](size_t n, float gx, float gy, float gz) {
            Bracket b[3];
            brackets(in, gx, gy, gz, b);
            o[n] = interp::trilinear(in, b[0], b[1], b[2]);
        });
        return;
    }
    // MacCormack: the forward values, then the backward trace of them and the limited correction;
    // the bounds are the forward step's samples, found again by a second forward trace.
    TiledField fwd(&index, src.background());
    float* f = fwd.values().data();
    forEachDeparture<kAxis>(index, vel, s, [&](size_t n, float gx, float gy, float gz) {
        Bracket b[3];
        brackets(in, gx, gy, gz, b);
        f[n] = interp::trilinear(in, b[0], b[1], b[2]);
    });
    const TiledLattice fwdView(fwd);
    std::vector<float> back(src.values().size());
    forEachDeparture<kAxis>(index, vel, -s, [&](size_t n, float gx, float gy, float gz) {
        Bracket b[3];
        brackets(fwdView, gx, gy, gz, b);
        back[n] = interp::trilinear(fwdView, b[0], b[1], b[2]);
    });
    const float* sv = src.values().data();
    forEachDeparture<kAxis>(index, vel, s, [&](size_t n, float gx, float gy, float gz) {
        Bracket b[3];
        brackets(in, gx, gy, gz, b);
        float lo, hi;
        const float fw = interp::trilinearMinMax(in, b[0], b[1], b[2], &lo, &hi);
        o[n] = interp::macCormack(fw, sv[n], back[n], lo, hi);
    });
}

}  // namespace

void advectTiledScalar(AdvectionScheme scheme, const TiledMac& vel, float dt, float dx, TiledField* field)
{
    std::vector<float> out;
    advectField<-1>(scheme, TiledVelocityLattice(vel), dt / dx, *field, &out);
    field->values().swap(out);
}

void advectTiledVelocity(AdvectionScheme scheme, const TiledMac& vel, float dt, float dx, TiledMac* dst)
{
    const TiledVelocityLattice lat(vel);
    const float s = dt / dx;
    advectField<0>(scheme, lat, s, vel.component(0), &dst->component(0).values());
    advectField<1>(scheme, lat, s, vel.component(1), &dst->component(1).values());
    advectField<2>(scheme, lat, s, vel.component(2), &dst->component(2).values());
}

}  // namespace stoke
