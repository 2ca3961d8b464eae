#include "solver/step/sparse_forces.h"

#include <algorithm>
#include <array>

#include "solver/step/force_terms.h"

namespace stoke {
namespace {

// body(value&, lo cell, hi cell, window) for every stored face of component `axis` with no solid
// cell beside it: the two cells beside it, clamped to the grid at a domain face as the dense stage
// does, and the window of the cell tiles around the face's tile, for reading the cells.
template <typename Body>
void forEachStoredFace(const GridSpec& g, int axis, const TileIndex& cells, const TiledArray<uint8_t>* flags,
                       TiledField* comp, const Body& body)
{
    const TileIndex& index = comp->index();
    const int n = g.count(axis);
    forEachTile(index, [&](size_t slot, int i0, int j0, int k0, int ni, int nj, int nk) {
        const auto& c = index.coords(slot);
        const TileWindow win(cells, c[0], c[1], c[2]);
        float* t = comp->tile(slot);
        for (int k = k0; k < k0 + nk; ++k)
            for (int j = j0; j < j0 + nj; ++j)
                for (int i = i0; i < i0 + ni; ++i) {
                    std::array<int, 3> lo{i, j, k}, hi{i, j, k};
                    lo[size_t(axis)] = std::max(lo[size_t(axis)] - 1, 0);
                    hi[size_t(axis)] = std::min(hi[size_t(axis)], n - 1);
                    if (flags) {
                        const TileReader<uint8_t> f(*flags, win);
                        if (isSolid(uint8_t(f.at(lo[0], lo[1], lo[2]) | f.at(hi[0], hi[1], hi[2])))) continue;
                    }
                    body(t[index.offsetInTile(i, j, k)], lo, hi, win);
                }
    });
}

}  // namespace

void addTiledBuoyancy(const GridSpec& g, const TiledArray<uint8_t>* flags, const TiledField& density,
                      const TiledField& temperature, float ambientK, float alpha, float beta, const Vec3& up, float dt,
                      TiledMac* vel)
{
    for (int axis = 0; axis < 3; ++axis) {
        if (up[axis] == 0.f) continue;
        const float scale = dt * up[axis];
        forEachStoredFace(g, axis, density.index(), flags, &vel->component(axis),
                          [&](float& u, const auto& lo, const auto& hi, const TileWindow& w) {
                              const TileReader<float> d(density, w), t(temperature, w);
                              auto accel = [&](const std::array<int, 3>& c) {
                                  return force::buoyancy(alpha, beta, d.at(c[0], c[1], c[2]), t.at(c[0], c[1], c[2]),
                                                         ambientK);
                              };
                              u += scale * (0.5f * (accel(lo) + accel(hi)));
                          });
    }
}

void addTiledConfinement(const GridSpec& g, const TileIndex& cells, const TiledArray<uint8_t>* flags,
                         float epsilon, float dt, const TiledField* boostField, float boost, TiledMac* vel)
{
    if (!boostField) boost = 0.f;
    if (epsilon == 0.f && boost == 0.f) return;
    const int nx = g.nx, ny = g.ny, nz = g.nz;
    const TiledField &u = vel->component(0), &v = vel->component(1), &w = vel->component(2);
    // Central differences, one-sided at the domain boundary: 1 / (number of cells spanned).
    auto span = [](int lo, int hi) { return hi > lo ? 1.f / float(hi - lo) : 0.f; };
    const float invDx = 1.f / g.dx;
    std::array<TiledField, 3> omega{TiledField(&cells, 0.f), TiledField(&cells, 0.f), TiledField(&cells, 0.f)};
    TiledField mag(&cells, 0.f);
    forEachTile(cells, [&](size_t slot, int i0, int j0, int k0, int ni, int nj, int nk) {
        const auto& tc = cells.coords(slot);
        const TileWindow wu(u.index(), tc[0], tc[1], tc[2]), wv(v.index(), tc[0], tc[1], tc[2]),
            ww(w.index(), tc[0], tc[1], tc[2]);
        const TileReader<float> ru(u, wu), rv(v, wv), rw(w, ww);
        // Cell-centred velocities: the mean of a cell's two faces along each axis.
        auto uc = [&](int i, int j, int k) { return 0.5f * (ru.at(i, j, k) + ru.at(i + 1, j, k)); };
        auto vc = [&](int i, int j, int k) { return 0.5f * (rv.at(i, j, k) + rv.at(i, j + 1, k)); };
        auto wc = [&](int i, int j, int k) { return 0.5f * (rw.at(i, j, k) + rw.at(i, j, k + 1)); };
        float *ox = omega[0].tile(slot), *oy = omega[1].tile(slot), *oz = omega[2].tile(slot);
        float* om = mag.tile(slot);
        for (int k = k0; k < k0 + nk; ++k) {
            const int km = std::max(k - 1, 0), kp = std::min(k + 1, nz - 1);
            const float sz = span(km, kp) * invDx;
            for (int j = j0; j < j0 + nj; ++j) {
                const int jm = std::max(j - 1, 0), jp = std::min(j + 1, ny - 1);
                const float sy = span(jm, jp) * invDx;
                for (int i = i0; i < i0 + ni; ++i) {
                    const int im = std::max(i - 1, 0), ip = std::min(i + 1, nx - 1);
                    const float sx = span(im, ip) * invDx;
                    const size_t n = cells.offsetInTile(i, j, k);
                    om[n] = force::curl(wc(i, jp, k), wc(i, jm, k), vc(i, j, kp), vc(i, j, km), uc(i, j, kp),
                                        uc(i, j, km), wc(ip, j, k), wc(im, j, k), vc(ip, j, k), vc(im, j, k),
                                        uc(i, jp, k), uc(i, jm, k), sx, sy, sz, &ox[n], &oy[n], &oz[n]);
                }
            }
        }
    });
    // The force over omega in place: each cell reads its own omega and its neighbours' |omega|.
    const float strength = epsilon * g.dx, boostStrength = boost * g.dx;
    forEachTile(cells, [&](size_t slot, int i0, int j0, int k0, int ni, int nj, int nk) {
        float *ox = omega[0].tile(slot), *oy = omega[1].tile(slot), *oz = omega[2].tile(slot);
        const float* b = boost > 0.f ? boostField->tile(slot) : nullptr;
        const uint8_t* fl = flags ? flags->tile(slot) : nullptr;
        const auto& tc = cells.coords(slot);
        const TileWindow win(cells, tc[0], tc[1], tc[2]);
        const TileReader<float> m(mag, win);
        for (int k = k0; k < k0 + nk; ++k) {
            const int km = std::max(k - 1, 0), kp = std::min(k + 1, nz - 1);
            const float sz = span(km, kp);
            for (int j = j0; j < j0 + nj; ++j) {
                const int jm = std::max(j - 1, 0), jp = std::min(j + 1, ny - 1);
                const float sy = span(jm, jp);
                for (int i = i0; i < i0 + ni; ++i) {
                    const int im = std::max(i - 1, 0), ip = std::min(i + 1, nx - 1);
                    const float sx = span(im, ip);
                    const size_t n = cells.offsetInTile(i, j, k);
                    const float ex = (m.at(ip, j, k) - m.at(im, j, k)) * sx;
                    const float ey = (m.at(i, jp, k) - m.at(i, jm, k)) * sy;
                    const float ez = (m.at(i, j, kp) - m.at(i, j, km)) * sz;
                    const float s = b ? strength + boostStrength * b[n] : strength;
                    force::confinement(ex, ey, ez, s, &ox[n], &oy[n], &oz[n]);
                    if (fl && isSolid(fl[n])) ox[n] = oy[n] = oz[n] = 0.f;  // no force inside solids
                }
            }
        }
    });
    for (int axis = 0; axis < 3; ++axis) {
        const TiledField& f = omega[size_t(axis)];
        forEachStoredFace(g, axis, cells, flags, &vel->component(axis),
                          [&](float& x, const auto& lo, const auto& hi, const TileWindow& w) {
                              const TileReader<float> r(f, w);
                              x += dt * (0.5f * (r.at(lo[0], lo[1], lo[2]) + r.at(hi[0], hi[1], hi[2])));
                          });
    }
}

}  // namespace stoke
