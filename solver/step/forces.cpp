// Body forces on the gas (Fedkiw, Stam and Jensen 2001, "Visual Simulation of Smoke"): buoyancy,
// eq. 8, and vorticity confinement, eqs. 9-11, which puts back the small-scale swirl that
// numerical dissipation removes. Forces are evaluated at cell centres and reach each face as the
// mean of its two cells; faces touching a solid get none.
#include "solver/step/forces.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

#include "kernels/layout.h"
#include "solver/core/parallel.h"
#include "solver/step/force_terms.h"
#include "solver/step/transport_faces.h"

namespace stoke {

namespace {

bool hasShape(const Array3f& a, int nx, int ny, int nz)
{
    return a.nx() == nx && a.ny() == ny && a.nz() == nz;
}

void requireFields(const GridSpec& g, const FlagGrid& flags, const MacVelocity& vel,
                   const char* who)
{
    const bool ok = flags.nx() == g.nx && flags.ny() == g.ny && flags.nz() == g.nz &&
        hasShape(vel.u, g.nx + 1, g.ny, g.nz) && hasShape(vel.v, g.nx, g.ny + 1, g.nz) &&
        hasShape(vel.w, g.nx, g.ny, g.nz + 1);
    if (!ok)
        throw std::invalid_argument(std::string(who) +
                                    ": the flags or the velocity do not match the grid's shape");
}

// keep ? x : +0 by a bit mask rather than a select, which GCC 12 will not vectorise: the same
// bits, and the loops below run on whole vectors.
inline float keepOrZero(float x, bool keep)
{
    uint32_t b;
    std::memcpy(&b, &x, sizeof b);
    b &= 0u - uint32_t(keep);
    std::memcpy(&x, &b, sizeof x);
    return x;
}

inline bool eitherSolid(uint8_t a, uint8_t b) { return ((a | b) & kCellSolid) != 0; }

// The neighbour rows of a row of cells for the curl at cell centres (VorticityConfinement::apply).
struct CurlRow {
    float sy, sz, sx;  // 1 / (the distance each central difference spans), 1/m
    size_t dv, dw;     // to the upper face of a cell along y, z
    const float *uJp, *uJm, *uKp, *uKm, *vC, *vKp, *vKm, *wC, *wJp, *wJm;
};

// omega and |omega| of cells 1 .. nx - 2 of a row (central differences of cell-centred
// velocities). A plain function of plain pointers: the loop vectorises.
void curlInterior(const CurlRow& r, int nx, float* __restrict ox, float* __restrict oy, float* __restrict oz,
                  float* __restrict om)
{
    const float sy = r.sy, sz = r.sz, sx = r.sx;
    const size_t dv = r.dv, dw = r.dw;
    const float *uJp = r.uJp, *uJm = r.uJm, *uKp = r.uKp, *uKm = r.uKm, *vC = r.vC, *vKp = r.vKp, *vKm = r.vKm,
                *wC = r.wC, *wJp = r.wJp, *wJm = r.wJm;
    for (int i = 1; i < nx - 1; ++i) {
        const float a = (0.5f * (wJp[i] + wJp[i + dw]) - 0.5f * (wJm[i] + wJm[i + dw])) * sy -
                        (0.5f * (vKp[i] + vKp[i + dv]) - 0.5f * (vKm[i] + vKm[i + dv])) * sz;
        const float b = (0.5f * (uKp[i] + uKp[i + 1]) - 0.5f * (uKm[i] + uKm[i + 1])) * sz -
                        (0.5f * (wC[i + 1] + wC[i + 1 + dw]) - 0.5f * (wC[i - 1] + wC[i - 1 + dw])) * sx;
        const float c = (0.5f * (vC[i + 1] + vC[i + 1 + dv]) - 0.5f * (vC[i - 1] + vC[i - 1 + dv])) * sx -
                        (0.5f * (uJp[i] + uJp[i + 1]) - 0.5f * (uJm[i] + uJm[i + 1])) * sy;
        ox[i] = a;
        oy[i] = b;
        oz[i] = c;
        om[i] = std::sqrt(a * a + b * b + c * c);
    }
}

// |omega| of a row's neighbours, and what sets the confinement strength of its cells.
struct ForceRow {
    float sy, sz;  // 1 / (cells each y, z difference spans)
    float strength, boostStrength;
    const float *mC, *mYm, *mYp, *mZm, *mZp;
    const uint8_t* flags;
    const float* boost;  // or null
};

// The confinement force of cells 1 .. nx - 2 of a row, over their omega (ox, oy, oz) in place.
template <bool kBoost>
void forceInteriorT(const ForceRow& r, int nx, float* __restrict ox, float* __restrict oy, float* __restrict oz)
{
    const float sy = r.sy, sz = r.sz, strength = r.strength, boostStrength = r.boostStrength;
    const float *mC = r.mC, *mYm = r.mYm, *mYp = r.mYp, *mZm = r.mZm, *mZp = r.mZp, *bst = r.boost;
    const uint8_t* fl = r.flags;
    for (int i = 1; i < nx - 1; ++i) {
        const float ex = (mC[i + 1] - mC[i - 1]) * 0.5f;
        const float ey = (mYp[i] - mYm[i]) * sy;
        const float ez = (mZp[i] - mZm[i]) * sz;
        const float inv = 1.f / (std::sqrt(ex * ex + ey * ey + ez * ez) + 1e-20f);
        const float nX = ex * inv, nY = ey * inv, nZ = ez * inv;
        const float a = ox[i], b = oy[i], c = oz[i];
        const bool fluid = !isSolid(fl[i]);
        const float s = kBoost ? strength + boostStrength * bst[i] : strength;
        ox[i] = keepOrZero(s * (nY * c - nZ * b), fluid);
        oy[i] = keepOrZero(s * (nZ * a - nX * c), fluid);
        oz[i] = keepOrZero(s * (nX * b - nY * a), fluid);
    }
}

void forceInterior(const ForceRow& r, int nx, float* ox, float* oy, float* oz)
{
    if (r.boost)
        forceInteriorT<true>(r, nx, ox, oy, oz);
    else
        forceInteriorT<false>(r, nx, ox, oy, oz);
}

}  // namespace

void addBuoyancy(const GridSpec& grid, const FlagGrid& flags, const Array3f& density,
                 const Array3f& temperatureK, float ambientK, float alpha, float beta,
                 const Vec3& up, float dt, MacVelocity* vel)
{
    requireFields(grid, flags, *vel, "buoyancy");
    if (!hasShape(density, grid.nx, grid.ny, grid.nz) ||
        !hasShape(temperatureK, grid.nx, grid.ny, grid.nz))
        throw std::invalid_argument(
            "buoyancy: density or temperature does not match the grid's shape");
    if (grid.cellCount() == 0) return;
    const float* rho = density.data();
    const float* temp = temperatureK.data();
    const uint8_t* flag = flags.data();
    for (int axis = 0; axis < 3; ++axis) {
        if (up[axis] == 0.f) continue;
        const float scale = dt * up[axis];
        float* comp = vel->component(axis).data();
        transport::forEachFaceRun(grid, axis, [&](size_t face, size_t lo, size_t hi, int count) {
            float* __restrict c = comp + face;
            const float *rl = rho + lo, *rh = rho + hi, *tl = temp + lo, *th = temp + hi;
            const uint8_t *fl = flag + lo, *fh = flag + hi;
            for (int i = 0; i < count; ++i) {
                const float aLo = force::buoyancy(alpha, beta, rl[i], tl[i], ambientK);
                const float aHi = force::buoyancy(alpha, beta, rh[i], th[i], ambientK);
                c[i] += keepOrZero(scale * (0.5f * (aLo + aHi)), !eitherSolid(fl[i], fh[i]));
            }
        });
    }
}

VorticityConfinement::VorticityConfinement(const GridSpec& grid) : mGrid(grid) {}

void VorticityConfinement::apply(const FlagGrid& flags, float epsilon, float dt, MacVelocity* vel,
                                 const Array3f* boostField, float boost, const Scratch* scratch)
{
    const GridSpec& g = mGrid;
    requireFields(g, flags, *vel, "vorticity confinement");
    if (!(epsilon >= 0.f))
        throw std::invalid_argument("vorticity confinement: epsilon must be >= 0, got " +
                                    std::to_string(epsilon));
    if (!(boost >= 0.f))
        throw std::invalid_argument("vorticity confinement: the boost must be >= 0, got " + std::to_string(boost));
    if (boostField && (boostField->nx() != g.nx || boostField->ny() != g.ny || boostField->nz() != g.nz))
        throw std::invalid_argument("vorticity confinement: the boost field does not match the grid");
    if (!boostField) boost = 0.f;
    if ((epsilon == 0.f && boost == 0.f) || g.cellCount() == 0) return;

    const int nx = g.nx, ny = g.ny, nz = g.nz;
    const size_t sxy = size_t(nx) * size_t(ny);
    const float* u = vel->u.data();
    const float* v = vel->v.data();
    const float* w = vel->w.data();
    Scratch own;
    if (!scratch) {
        for (Array3f* a : {&mWx, &mWy, &mWz, &mMag})
            if (a->size() != g.cellCount()) a->resize(g.nx, g.ny, g.nz);
        own = {mWx.data(), mWy.data(), mWz.data(), mMag.data()};
        scratch = &own;
    }
    float* wx = scratch->wx;
    float* wy = scratch->wy;
    float* wz = scratch->wz;
    float* mag = scratch->mag;
    const uint8_t* flag = flags.data();
    // Central differences, one-sided at the domain boundary: 1 / (number of cells spanned).
    auto span = [](int lo, int hi) { return hi > lo ? 1.f / float(hi - lo) : 0.f; };
    const float invDx = 1.f / g.dx;

    // omega = curl u at cell centres (1/s), from cell-centred velocities (the mean of the two faces
    // of a cell along each axis). Per row, the neighbour rows are fixed; along x the interior runs
    // branch-free and the two end cells take one-sided differences.
    parallelFor(nz, [&](int k) {
        const int km = std::max(k - 1, 0), kp = std::min(k + 1, nz - 1);
        const float sz = span(km, kp) * invDx;
        for (int j = 0; j < ny; ++j) {
            const int jm = std::max(j - 1, 0), jp = std::min(j + 1, ny - 1);
            const float sy = span(jm, jp) * invDx;
            const size_t row = stoke_linear_index(0, j, k, nx, ny);
            auto uRow = [&](int jj, int kk) { return u + stoke_face_index(0, 0, jj, kk, nx, ny); };
            auto vRow = [&](int jj, int kk) { return v + stoke_face_index(1, 0, jj, kk, nx, ny); };
            auto wRow = [&](int jj, int kk) { return w + stoke_face_index(2, 0, jj, kk, nx, ny); };
            const float *uJm = uRow(jm, k), *uJp = uRow(jp, k), *uKm = uRow(j, km),
                        *uKp = uRow(j, kp);
            const float *vC = vRow(j, k), *vKm = vRow(j, km), *vKp = vRow(j, kp);
            const float *wC = wRow(j, k), *wJm = wRow(jm, k), *wJp = wRow(jp, k);
            const size_t dv = size_t(nx), dw = sxy;  // to the upper face of a cell along y, z
            float* __restrict ox = wx + row;
            float* __restrict oy = wy + row;
            float* __restrict oz = wz + row;
            float* __restrict om = mag + row;
            // wcJp is the cell-centred w of cell (i, j + 1, k), vcKm the v of (i, j, k - 1), ...
            auto curl = [&](int i, int im, int ip, float sx) {
                const float wcJp = 0.5f * (wJp[i] + wJp[i + dw]),
                            wcJm = 0.5f * (wJm[i] + wJm[i + dw]);
                const float vcKp = 0.5f * (vKp[i] + vKp[i + dv]),
                            vcKm = 0.5f * (vKm[i] + vKm[i + dv]);
                const float ucKp = 0.5f * (uKp[i] + uKp[i + 1]),
                            ucKm = 0.5f * (uKm[i] + uKm[i + 1]);
                const float wcIp = 0.5f * (wC[ip] + wC[ip + dw]),
                            wcIm = 0.5f * (wC[im] + wC[im + dw]);
                const float vcIp = 0.5f * (vC[ip] + vC[ip + dv]),
                            vcIm = 0.5f * (vC[im] + vC[im + dv]);
                const float ucJp = 0.5f * (uJp[i] + uJp[i + 1]),
                            ucJm = 0.5f * (uJm[i] + uJm[i + 1]);
                om[i] = force::curl(wcJp, wcJm, vcKp, vcKm, ucKp, ucKm, wcIp, wcIm, vcIp, vcIm, ucJp, ucJm, sx, sy,
                                    sz, &ox[i], &oy[i], &oz[i]);
            };
            curl(0, 0, std::min(1, nx - 1), span(0, std::min(1, nx - 1)) * invDx);
            // The interior, the same arithmetic as curl(), in a function of its own so that it
            // vectorises (GCC 12 leaves the loop scalar inside this lambda).
            const CurlRow rows{sy, sz, 0.5f * invDx, dv, dw, uJp, uJm, uKp, uKm, vC, vKp, vKm, wC, wJp, wJm};
            curlInterior(rows, nx, ox, oy, oz, om);
            if (nx > 1) curl(nx - 1, nx - 2, nx - 1, invDx);
        }
    });

    // f = epsilon dx (N x omega), N = grad|omega| / |grad|omega||, written over omega in place:
    // each cell reads only its own omega and its neighbours' |omega|, which stay untouched.
    // grad|omega| is taken in units of 1/s per cell, so the 1e-20 guard against 0/0 does not
    // depend on dx.
    const float strength = epsilon * g.dx, boostStrength = boost * g.dx;
    const float* boostData = boost > 0.f ? boostField->data() : nullptr;
    parallelFor(nz, [&](int k) {
        const int km = std::max(k - 1, 0), kp = std::min(k + 1, nz - 1);
        const float sz = span(km, kp);
        for (int j = 0; j < ny; ++j) {
            const int jm = std::max(j - 1, 0), jp = std::min(j + 1, ny - 1);
            const float sy = span(jm, jp);
            const size_t row = stoke_linear_index(0, j, k, nx, ny);
            const float* mC = mag + row;
            const float* mYm = mag + stoke_linear_index(0, jm, k, nx, ny);
            const float* mYp = mag + stoke_linear_index(0, jp, k, nx, ny);
            const float* mZm = mag + stoke_linear_index(0, j, km, nx, ny);
            const float* mZp = mag + stoke_linear_index(0, j, kp, nx, ny);
            const uint8_t* fl = flag + row;
            float* __restrict ox = wx + row;
            float* __restrict oy = wy + row;
            float* __restrict oz = wz + row;
            const float* bst = boostData ? boostData + row : nullptr;
            auto force = [&](int i, int im, int ip, float sx) {
                const float ex = (mC[ip] - mC[im]) * sx;
                const float ey = (mYp[i] - mYm[i]) * sy;
                const float ez = (mZp[i] - mZm[i]) * sz;
                const bool fluid = !isSolid(fl[i]);  // no force inside solids
                const float s = bst ? strength + boostStrength * bst[i] : strength;
                force::confinement(ex, ey, ez, s, &ox[i], &oy[i], &oz[i]);
                ox[i] = keepOrZero(ox[i], fluid);
                oy[i] = keepOrZero(oy[i], fluid);
                oz[i] = keepOrZero(oz[i], fluid);
            };
            force(0, 0, std::min(1, nx - 1), span(0, std::min(1, nx - 1)));
            // The interior, the same arithmetic as force(), vectorised (see curlInterior).
            const ForceRow rows{sy, sz, strength, boostStrength, mC, mYm, mYp, mZm, mZp, fl, bst};
            forceInterior(rows, nx, ox, oy, oz);
            if (nx > 1) force(nx - 1, nx - 2, nx - 1, 1.f);
        }
    });

    const float* forceComp[3] = {wx, wy, wz};
    for (int axis = 0; axis < 3; ++axis) {
        const float* fa = forceComp[axis];
        float* comp = vel->component(axis).data();
        transport::forEachFaceRun(g, axis, [&](size_t face, size_t lo, size_t hi, int count) {
            float* __restrict c = comp + face;
            const float *al = fa + lo, *ah = fa + hi;
            const uint8_t *fl = flag + lo, *fh = flag + hi;
            for (int i = 0; i < count; ++i) {
                c[i] += keepOrZero(dt * (0.5f * (al[i] + ah[i])), !eitherSolid(fl[i], fh[i]));
            }
        });
    }
}

void addGravity(const Vec3& gravity, float dt, MacVelocity* vel)
{
    for (int axis = 0; axis < 3; ++axis) {
        const float dv = gravity[axis] * dt;
        if (dv == 0.f) continue;
        Array3f& c = vel->component(axis);
        constexpr size_t kChunk = 65536;
        parallelFor(int((c.size() + kChunk - 1) / kChunk), [&](int b) {
            for (size_t n = size_t(b) * kChunk, e = std::min(c.size(), n + kChunk); n < e; ++n) c[n] += dv;
        });
    }
}

}  // namespace stoke
