#include "solver/step/sparse_advection.h"

#include <vector>

#include "solver/step/interp_trilinear.h"

namespace stoke {
namespace {

using interp::Bracket;
using interp::TiledLattice;
using interp::TiledVelocityLattice;

struct Brackets {
    Bracket x, y, z;
};

STOKE_INTERP_INLINE Brackets bracketsAt(const TiledLattice& f, float gx, float gy, float gz)
{
    return {interp::bracket(f.x, gx), interp::bracket(f.y, gy), interp::bracket(f.z, gz)};
}

// Calls body(tile coordinates, n, gx, gy, gz) for every stored sample of `index`'s tiles (n its place
// in the pool) with its departure point after s cells per (m/s), in the lattice's own index space;
// first(tile coordinates) once a tile before its samples. The velocity is read through the tile's
// window.
template <int kAxis, typename First, typename Body>
void forEachDeparture(const TileIndex& index, const TiledMac& vel, float s, const First& first, const Body& body)
{
    const float halfS = 0.5f * s;
    const size_t perTile = index.valuesPerTile();
    forEachTile(index, [&](size_t slot, int i0, int j0, int k0, int ni, int nj, int nk) {
        const auto& c = index.coords(slot);
        const TiledVelocityLattice lat(vel, c[0], c[1], c[2]);
        first(c);
        for (int k = k0; k < k0 + nk; ++k)
            for (int j = j0; j < j0 + nj; ++j)
                for (int i = i0; i < i0 + ni; ++i) {
                    float gx, gy, gz;
                    interp::departureAt<kAxis, false>(lat, s, halfS, i, j, k, &gx, &gy, &gz);
                    body(slot * perTile + index.offsetInTile(i, j, k), gx, gy, gz);
                }
    });
}

constexpr int kMaxShared = 8;  // scalar fields advected together, sharing their departure points

// Scalar fields on one index carried by s cells per (m/s), each into its `out` (laid out as its
// values; never its own storage, which the traces keep reading). The fields share the backtraces.
void advectScalarGroup(AdvectionScheme scheme, const TiledMac& vel, float s, const TiledField* const* src,
                       int count, std::vector<float>* const* out)
{
    const TileIndex& index = src[0]->index();
    for (int c = 0; c < count; ++c) out[c]->resize(src[c]->values().size());
    // One lattice per field, all on the tile's window: made once a tile, by the first() hooks.
    auto windows = [&](TiledLattice* lat, const TiledField* const* fields, const std::array<int, 3>& t) {
        lat[0] = TiledLattice(*fields[0], t[0], t[1], t[2]);
        for (int c = 1; c < count; ++c) lat[c] = TiledLattice(*fields[c], lat[0]);
    };
    if (scheme == AdvectionScheme::SemiLagrangian) {
        thread_local TiledLattice in[kMaxShared];
        forEachDeparture<-1>(index, vel, s, [&](const auto& t) { windows(in, src, t); },
                             [&](size_t n, float gx, float gy, float gz) {
                                 const Brackets b = bracketsAt(in[0], gx, gy, gz);
                                 for (int c = 0; c < count; ++c) (*out[c])[n] = interp::trilinear(in[c], b.x, b.y, b.z);
                             });
        return;
    }
    // MacCormack: the forward values (kept whole: the backward trace samples them anywhere), then
    // the backward trace of them, the forward step's bounds and the limited correction.
    std::vector<TiledField> fwd;
    fwd.reserve(size_t(count));
    const TiledField* fwdPtr[kMaxShared];
    for (int c = 0; c < count; ++c) {
        fwd.emplace_back(&index, src[c]->background());
        fwdPtr[c] = &fwd.back();
    }
    {
        thread_local TiledLattice in[kMaxShared];
        forEachDeparture<-1>(index, vel, s, [&](const auto& t) { windows(in, src, t); },
                             [&](size_t n, float gx, float gy, float gz) {
                                 const Brackets b = bracketsAt(in[0], gx, gy, gz);
                                 for (int c = 0; c < count; ++c)
                                     fwd[size_t(c)].values()[n] = interp::trilinear(in[c], b.x, b.y, b.z);
                             });
    }
    std::vector<float> backs(src[0]->values().size() * size_t(count));
    {
        thread_local TiledLattice fl[kMaxShared];
        const size_t size = src[0]->values().size();
        forEachDeparture<-1>(index, vel, -s, [&](const auto& t) { windows(fl, fwdPtr, t); },
                             [&](size_t n, float gx, float gy, float gz) {
                                 const Brackets b = bracketsAt(fl[0], gx, gy, gz);
                                 for (int c = 0; c < count; ++c)
                                     backs[size_t(c) * size + n] = interp::trilinear(fl[c], b.x, b.y, b.z);
                             });
    }
    {
        thread_local TiledLattice in[kMaxShared];
        const size_t size = src[0]->values().size();
        forEachDeparture<-1>(index, vel, s, [&](const auto& t) { windows(in, src, t); },
                             [&](size_t n, float gx, float gy, float gz) {
                                 const Brackets b = bracketsAt(in[0], gx, gy, gz);
                                 for (int c = 0; c < count; ++c) {
                                     float lo, hi;
                                     const float f = interp::trilinearMinMax(in[c], b.x, b.y, b.z, &lo, &hi);
                                     (*out[c])[n] = interp::macCormack(f, src[c]->values()[n],
                                                                       backs[size_t(c) * size + n], lo, hi);
                                 }
                             });
    }
}

// One velocity component (faces along kAxis) carried along vel into dst (on the component's index).
template <int kAxis>
void advectComponent(AdvectionScheme scheme, const TiledMac& vel, float s, TiledField* dst)
{
    const TiledField& src = vel.component(kAxis);
    const TileIndex& index = src.index();
    dst->values().resize(src.values().size());
    float* o = dst->values().data();
    thread_local TiledLattice in;
    auto window = [&](const auto& t) { in = TiledLattice(src, t[0], t[1], t[2]); };
    if (scheme == AdvectionScheme::SemiLagrangian) {
        forEachDeparture<kAxis>(index, vel, s, window, [&](size_t n, float gx, float gy, float gz) {
            const Brackets b = bracketsAt(in, gx, gy, gz);
            o[n] = interp::trilinear(in, b.x, b.y, b.z);
        });
        return;
    }
    // MacCormack as the dense sweeps do it: forward values and lower bounds in scratch, upper
    // bounds in dst until the correction replaces them.
    TiledField fwd(&index, 0.f);
    std::vector<float> lower(src.values().size());
    float* f = fwd.values().data();
    forEachDeparture<kAxis>(index, vel, s, window, [&](size_t n, float gx, float gy, float gz) {
        const Brackets b = bracketsAt(in, gx, gy, gz);
        f[n] = interp::trilinearMinMax(in, b.x, b.y, b.z, &lower[n], &o[n]);
    });
    thread_local TiledLattice fl;
    const float* sv = src.values().data();
    forEachDeparture<kAxis>(
        index, vel, -s, [&](const auto& t) { fl = TiledLattice(fwd, t[0], t[1], t[2]); },
        [&](size_t n, float gx, float gy, float gz) {
            const Brackets b = bracketsAt(fl, gx, gy, gz);
            const float back = interp::trilinear(fl, b.x, b.y, b.z);
            o[n] = interp::macCormack(f[n], sv[n], back, lower[n], o[n]);
        });
}

}  // namespace

void advectTiledScalars(AdvectionScheme scheme, const TiledMac& vel, float dt, float dx,
                        const std::vector<TiledField*>& fields)
{
    for (size_t first = 0; first < fields.size(); first += kMaxShared) {
        const int count = int(std::min(fields.size() - first, size_t(kMaxShared)));
        const TiledField* src[kMaxShared];
        std::vector<float> outs[kMaxShared];
        std::vector<float>* out[kMaxShared];
        for (int c = 0; c < count; ++c) {
            src[c] = fields[first + size_t(c)];
            out[c] = &outs[c];
        }
        advectScalarGroup(scheme, vel, dt / dx, src, count, out);
        for (int c = 0; c < count; ++c) fields[first + size_t(c)]->values().swap(outs[c]);
    }
}

void advectTiledScalar(AdvectionScheme scheme, const TiledMac& vel, float dt, float dx, TiledField* field)
{
    advectTiledScalars(scheme, vel, dt, dx, {field});
}

void advectTiledVelocity(AdvectionScheme scheme, const TiledMac& vel, float dt, float dx, TiledMac* dst)
{
    const float s = dt / dx;
    advectComponent<0>(scheme, vel, s, &dst->component(0));
    advectComponent<1>(scheme, vel, s, &dst->component(1));
    advectComponent<2>(scheme, vel, s, &dst->component(2));
}

}  // namespace stoke
