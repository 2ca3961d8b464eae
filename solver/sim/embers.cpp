// Ember and spark particles (see embers.h). Each particle carries x and its slip s = v - u(x):
//   dx/dt = u(x) + s,   ds/dt = -drag s + buoyancy (T(t) - T_ambient) up,
// integrated together with the midpoint rule or Ralston's third-order Runge-Kutta (Ralston 1962,
// "Runge-Kutta methods with minimum error bounds"), the fluid velocity frozen over the substep and
// sampled trilinearly on its MAC faces (the sampler of advection.cpp, inlined). Temperature relaxes
// exactly, T(t) = T_a + (T_0 - T_a) exp(-c t), so the stages see it at their own times. Random
// numbers are a counter-based hash (SplitMix64's finaliser, kernels/random.h) of seed,
// substep, cell and draw: no generator state, so any thread count and any resume draw the same.
// What reads the grid is a template parameter of the one emission and the one step: the dense
// arrays (z-slices, strided lattices) or the sparse domain's tiles (active tiles in slot order,
// samples through TiledField::at, so an inactive tile reads as air at rest).
#include "solver/sim/embers.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <istream>
#include <limits>
#include <ostream>
#include <stdexcept>

#include "kernels/random.h"
#include "solver/core/errors.h"
#include "solver/core/parallel.h"
#include "solver/step/advection.h"

#if defined(__SSE2__)
#include <immintrin.h>
#define STOKE_EMBERS_SSE2 1
#else
#define STOKE_EMBERS_SSE2 0
#endif

// The AVX2 step is compiled with a target pragma and chosen at run time, so the build stays
// plain x86-64 (as advection.cpp does).
#if STOKE_EMBERS_SSE2 && defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define STOKE_EMBERS_AVX2 1
#else
#define STOKE_EMBERS_AVX2 0
#endif

// The step's helpers sit in the innermost loop; GCC will not inline them on its own heuristics.
#if defined(__GNUC__)
#define STOKE_EMBERS_INLINE inline __attribute__((always_inline))
#else
#define STOKE_EMBERS_INLINE inline
#endif

namespace stoke {

namespace {

// Particles per task: fixed, so the split (and with it every result) ignores the thread count.
constexpr size_t kChunk = 4096;

size_t chunkCount(size_t n) { return (n + kChunk - 1) / kChunk; }

// ---- velocity sampling -----------------------------------------------------------------------------
//
// Trilinear on each component's faces with coordinates clamped to the samples, written out here
// (not taken from the advection headers) so the step inlines it: the same IEEE operations in the
// same order as sampleVelocity() in advection.cpp, so the same velocities. The step itself
// (embers_lanes.h) is written once over a lane type, float (one particle) or a vector of 4 (SSE2)
// or 8 (AVX2) particles; all run the same operations in the same order, so which path a particle
// takes (it depends on the CPU and on its index within its chunk) never shows in the result.

// One axis of a lattice: coordinates clamp to [0, n - 1], brackets start at most at n - 2.
struct LatticeAxis {
    float last = 0.f, lastLower = 0.f;  // n - 1, max(n - 2, 0)
    size_t step = 0;                    // distance to the next sample; 0 where n = 1
};

LatticeAxis latticeAxis(int n, size_t stride)
{
    LatticeAxis r;
    r.last = float(n - 1);
    r.lastLower = float(n > 1 ? n - 2 : 0);
    r.step = n > 1 ? stride : 0;
    return r;
}

// A dense array's samples.
struct Lattice {
    const float* data = nullptr;
    LatticeAxis x, y, z;
    size_t strideY = 0, strideZ = 0;

    explicit Lattice(const Array3f& a) : data(a.data())
    {
        const size_t sy = size_t(a.nx()), sz = size_t(a.nx()) * size_t(a.ny());
        x = latticeAxis(a.nx(), 1);
        y = latticeAxis(a.ny(), sy);
        z = latticeAxis(a.nz(), sz);
        strideY = sy;
        strideZ = sz;
    }
};

// A tiled field's samples, read through TiledField::at: the background (0 m/s for a velocity)
// where a tile is inactive. The axes are the dense lattice's; a step is 1 sample or 0.
struct TiledFieldLattice {
    const TiledField* field = nullptr;
    LatticeAxis x, y, z;

    explicit TiledFieldLattice(const TiledField& a) : field(&a)
    {
        const TileIndex& t = a.index();
        x = latticeAxis(t.samples(0), 1);
        y = latticeAxis(t.samples(1), 1);
        z = latticeAxis(t.samples(2), 1);
    }
};

struct Bracket {
    size_t i;  // lower sample
    float t;   // weight of the upper one
};

STOKE_EMBERS_INLINE Bracket bracket(const LatticeAxis& a, float g)
{
    g = g > 0.f ? g : 0.f;  // a NaN reads sample 0, never an index out of range
    g = std::min(g, a.last);
    const int i = int(std::min(g, a.lastLower));
    return {size_t(i), g - float(i)};
}

STOKE_EMBERS_INLINE float lerp(float a, float b, float t) { return a + t * (b - a); }

STOKE_EMBERS_INLINE float trilinear(const Lattice& f, const Bracket& x, const Bracket& y,
                                    const Bracket& z)
{
    const float* p00 = f.data + (x.i + y.i * f.strideY + z.i * f.strideZ);
    const float* p10 = p00 + f.y.step;
    const float* p01 = p00 + f.z.step;
    const float* p11 = p01 + f.y.step;
    const size_t sx = f.x.step;
    const float c00 = lerp(p00[0], p00[sx], x.t);
    const float c10 = lerp(p10[0], p10[sx], x.t);
    const float c01 = lerp(p01[0], p01[sx], x.t);
    const float c11 = lerp(p11[0], p11[sx], x.t);
    return lerp(lerp(c00, c10, y.t), lerp(c01, c11, y.t), z.t);
}

// trilinear() on a tiled field: the same corners, lerps and order. A stencil inside one tile (about
// two thirds of them, (7/8)^3 for tiles of 8) is read from that tile, found once; one that straddles
// tiles reads each corner through TiledField::at (measured on 150 000 particles in 64^3 cells: the
// corner-by-corner reads alone made the tiled step about 3x the dense scalar step, the split 1.8x).
STOKE_EMBERS_INLINE float trilinear(const TiledFieldLattice& f, const Bracket& x, const Bracket& y, const Bracket& z)
{
    const TiledField& a = *f.field;
    const TileIndex& index = a.index();
    const int i0 = int(x.i), j0 = int(y.i), k0 = int(z.i);
    const int di = int(f.x.step), dj = int(f.y.step), dk = int(f.z.step);
    const int i1 = i0 + di, j1 = j0 + dj, k1 = k0 + dk;
    const int last = index.tile() - 1;
    float s000, s100, s010, s110, s001, s101, s011, s111;
    if ((i0 & last) != last && (j0 & last) != last && (k0 & last) != last) {
        const int32_t slot = index.slotOfSample(i0, j0, k0);
        if (slot < 0) {
            s000 = s100 = s010 = s110 = s001 = s101 = s011 = s111 = a.background();
        } else {
            const size_t T = size_t(index.tile());
            const size_t sx = size_t(di), sy = size_t(dj) * T, sz = size_t(dk) * T * T;
            const float* p = a.tile(size_t(slot)) + index.offsetInTile(i0, j0, k0);
            s000 = p[0];
            s100 = p[sx];
            s010 = p[sy];
            s110 = p[sy + sx];
            s001 = p[sz];
            s101 = p[sz + sx];
            s011 = p[sz + sy];
            s111 = p[sz + sy + sx];
        }
    } else {
        s000 = a.at(i0, j0, k0);
        s100 = a.at(i1, j0, k0);
        s010 = a.at(i0, j1, k0);
        s110 = a.at(i1, j1, k0);
        s001 = a.at(i0, j0, k1);
        s101 = a.at(i1, j0, k1);
        s011 = a.at(i0, j1, k1);
        s111 = a.at(i1, j1, k1);
    }
    const float c00 = lerp(s000, s100, x.t);
    const float c10 = lerp(s010, s110, x.t);
    const float c01 = lerp(s001, s101, x.t);
    const float c11 = lerp(s011, s111, x.t);
    return lerp(lerp(c00, c10, y.t), lerp(c01, c11, y.t), z.t);
}

// Velocity at a world point: u-face i sits at cell-index x = i - 1/2, so each axis has a cell
// bracket and a face bracket, shared by the components that use them. L is a component's
// lattice: Lattice (the dense arrays) or TiledFieldLattice (the tiles).
template <typename L>
struct VelocitySamplerOf {
    L u, v, w;
    float ox, oy, oz, dx;

    template <typename Component>
    VelocitySamplerOf(const GridSpec& g, const Component& cu, const Component& cv, const Component& cw)
        : u(cu), v(cv), w(cw), ox(g.origin.x), oy(g.origin.y), oz(g.origin.z), dx(g.dx)
    {
    }
    STOKE_EMBERS_INLINE void operator()(float x, float y, float z, float* ux, float* uy,
                                        float* uz) const
    {
        const float qx = (x - ox) / dx - 0.5f, qy = (y - oy) / dx - 0.5f,
                    qz = (z - oz) / dx - 0.5f;
        const Bracket cx = bracket(v.x, qx), fx = bracket(u.x, qx + 0.5f);
        const Bracket cy = bracket(u.y, qy), fy = bracket(v.y, qy + 0.5f);
        const Bracket cz = bracket(u.z, qz), fz = bracket(w.z, qz + 0.5f);
        *ux = trilinear(u, fx, cy, cz);
        *uy = trilinear(v, cx, fy, cz);
        *uz = trilinear(w, cx, cy, fz);
    }
};

using VelocitySampler = VelocitySamplerOf<Lattice>;
using TiledVelocitySampler = VelocitySamplerOf<TiledFieldLattice>;

// ---- the cells emission reads -------------------------------------------------------------------------
//
// Units of cells, one task each, visited in unit order: visit(unit, f) calls f(cell, i, j, k,
// burned, temperatureK) for the unit's cells in order until f returns false; cell is the dense
// linear index, which keys the random numbers.

// The dense arrays: a unit is a z-slice.
struct SliceCells {
    const float* burned;
    const float* temperatureK;
    int nx, ny, nz;

    int units() const { return nz; }
    template <typename Visit>
    STOKE_EMBERS_INLINE void visit(int k, const Visit& f) const
    {
        const size_t slice = size_t(nx) * size_t(ny) * size_t(k);
        const float* b = burned + slice;
        const float* tk = temperatureK + slice;
        for (int j = 0; j < ny; ++j) {
            for (int i = 0; i < nx; ++i) {
                const size_t inSlice = size_t(i) + size_t(nx) * size_t(j);
                if (!f(size_t(stoke_linear_index(i, j, k, nx, ny)), i, j, k, b[inSlice], tk[inSlice])) return;
            }
        }
    }
};

// The tiles: a unit is an active tile, in slot order, and only its cells inside the grid (the last
// tile along an axis may be partial); inactive tiles hold no burning cells.
struct TileCells {
    const TiledField& burned;
    const TiledField& temperatureK;
    int nx, ny, nz;

    int units() const { return int(burned.tileCount()); }
    template <typename Visit>
    STOKE_EMBERS_INLINE void visit(int slot, const Visit& f) const
    {
        const TileIndex& x = burned.index();
        const int T = x.tile();
        const auto& c = x.coords(size_t(slot));
        const int i0 = c[0] * T, j0 = c[1] * T, k0 = c[2] * T;
        const int ni = std::min(T, nx - i0), nj = std::min(T, ny - j0), nk = std::min(T, nz - k0);
        const float* b = burned.tile(size_t(slot));
        const float* tk = temperatureK.tile(size_t(slot));
        for (int k = 0; k < nk; ++k) {
            for (int j = 0; j < nj; ++j) {
                for (int i = 0; i < ni; ++i) {
                    const size_t o = x.offsetInTile(i, j, k);
                    const int gi = i0 + i, gj = j0 + j, gk = k0 + k;
                    if (!f(size_t(stoke_linear_index(gi, gj, gk, nx, ny)), gi, gj, gk, b[o], tk[o])) return;
                }
            }
        }
    }
};

// The vector steps read x-pairs as one 64-bit load (every lattice needs 2 samples in x) and
// index lanes with 32-bit ints.
bool vectorFits(const GridSpec& g)
{
    const size_t largest = size_t(g.nx + 1) * size_t(g.ny + 1) * size_t(g.nz + 1);
    return g.nx >= 2 && largest < (size_t(1) << 31);
}

void requireShape(const Array3f& a, int nx, int ny, int nz, const char* what)
{
    if (a.nx() == nx && a.ny() == ny && a.nz() == nz) return;
    throw std::invalid_argument("embers: " + std::string(what) + " has " + std::to_string(a.nx()) +
                                " x " + std::to_string(a.ny()) + " x " + std::to_string(a.nz()) +
                                " samples, the grid needs " + std::to_string(nx) + " x " +
                                std::to_string(ny) + " x " + std::to_string(nz));
}

void requireVelocity(const GridSpec& g, const MacVelocity& vel)
{
    requireShape(vel.u, g.nx + 1, g.ny, g.nz, "velocity.u");
    requireShape(vel.v, g.nx, g.ny + 1, g.nz, "velocity.v");
    requireShape(vel.w, g.nx, g.ny, g.nz + 1, "velocity.w");
}

void requireTiles(const TiledField& a, int nx, int ny, int nz, const char* what)
{
    const TileIndex& t = a.index();
    if (t.samples(0) == nx && t.samples(1) == ny && t.samples(2) == nz) return;
    throw std::invalid_argument("embers: " + std::string(what) + " has " + std::to_string(t.samples(0)) + " x " +
                                std::to_string(t.samples(1)) + " x " + std::to_string(t.samples(2)) +
                                " samples, the grid needs " + std::to_string(nx) + " x " + std::to_string(ny) + " x " +
                                std::to_string(nz));
}

void requireVelocity(const GridSpec& g, const TiledMac& vel)
{
    requireTiles(vel.component(0), g.nx + 1, g.ny, g.nz, "velocity.u");
    requireTiles(vel.component(1), g.nx, g.ny + 1, g.nz, "velocity.v");
    requireTiles(vel.component(2), g.nx, g.ny, g.nz + 1, "velocity.w");
}

// The constants of one substep, the same for every particle, computed once so both lane types
// use the same values.
namespace lanes4 {
#define STOKE_EMBERS_LANES 4
#include "solver/sim/embers_lanes.h"
#undef STOKE_EMBERS_LANES
}  // namespace lanes4

#if STOKE_EMBERS_AVX2
#pragma GCC push_options
#pragma GCC target("avx2")
namespace lanes8 {
#define STOKE_EMBERS_LANES 8
#include "solver/sim/embers_lanes.h"
#undef STOKE_EMBERS_LANES
}  // namespace lanes8
#pragma GCC pop_options
#endif

template <typename T>
void copyKept(const std::vector<T>& src, std::vector<T>* dst, const uint8_t* alive, size_t begin,
              size_t end, size_t out)
{
    const T* s = src.data();
    T* d = dst->data();
    for (size_t n = begin; n < end; ++n) {
        if (alive[n]) d[out++] = s[n];
    }
}

// ---- checkpoint records --------------------------------------------------------------------------

constexpr char kMagic[8] = {'S', 'T', 'K', 'E', 'M', 'B', 'R', '1'};
constexpr uint32_t kVersion = 1;
constexpr size_t kBytesPerParticle = 9 * sizeof(float) + sizeof(uint32_t);

template <typename T>
void writePod(std::ostream& os, const T& v)
{
    os.write(reinterpret_cast<const char*>(&v), std::streamsize(sizeof(T)));
}

template <typename T>
void writeArray(std::ostream& os, const std::vector<T>& a)
{
    os.write(reinterpret_cast<const char*>(a.data()), std::streamsize(a.size() * sizeof(T)));
}

template <typename T>
bool readPod(std::istream& is, T* v)
{
    return bool(is.read(reinterpret_cast<char*>(v), std::streamsize(sizeof(T))));
}

template <typename T>
bool readArray(std::istream& is, std::vector<T>* a)
{
    return bool(is.read(reinterpret_cast<char*>(a->data()), std::streamsize(a->size() * sizeof(T))));
}

void requireSetting(bool ok, const std::string& what)
{
    if (!ok) throw std::invalid_argument("embers: " + what);
}

}  // namespace

// ---- ParticleSoA ---------------------------------------------------------------------------------

void ParticleSoA::resize(size_t n)
{
    for (std::vector<float>* a :
         {&px, &py, &pz, &vx, &vy, &vz, &temperatureK, &age, &lifetime}) {
        a->resize(n);
    }
    id.resize(n);
}

bool ParticleSoA::consistent() const
{
    const size_t n = px.size();
    return py.size() == n && pz.size() == n && vx.size() == n && vy.size() == n &&
           vz.size() == n && temperatureK.size() == n && age.size() == n &&
           lifetime.size() == n && id.size() == n;
}

// ---- EmberSystem ---------------------------------------------------------------------------------

EmberSystem::EmberSystem(const GridSpec& grid, const EmberSettings& settings)
    : mGrid(grid), mSettings(settings)
{
    const EmberSettings& s = settings;
    requireSetting(grid.nx > 0 && grid.ny > 0 && grid.nz > 0, "the grid has no cells.");
    requireSetting(grid.dx > 0.f && std::isfinite(grid.dx), "the voxel size must be positive.");
    requireSetting(std::isfinite(s.rate) && s.rate >= 0.f, "rate must be finite and >= 0.");
    requireSetting(std::isfinite(s.lifetime) && s.lifetime > 0.f, "lifetime must be > 0 s.");
    requireSetting(std::isfinite(s.drag) && s.drag >= 0.f, "drag must be finite and >= 0.");
    requireSetting(std::isfinite(s.buoyancy), "buoyancy must be finite.");
    requireSetting(std::isfinite(s.coolingRate) && s.coolingRate >= 0.f,
                   "coolingRate must be finite and >= 0.");
    requireSetting(std::isfinite(s.deathTemperatureK) && s.deathTemperatureK >= 0.f,
                   "deathTemperatureK must be finite and >= 0.");
    requireSetting(std::isfinite(s.speedJitter) && s.speedJitter >= 0.f,
                   "speedJitter must be finite and >= 0.");
    mKernels = bestAdvectionKernels();
}

bool EmberSystem::useKernels(AdvectionKernels kernels)
{
    bool has = kernels == AdvectionKernels::Scalar;
#if STOKE_EMBERS_SSE2
    has = has || kernels == AdvectionKernels::Sse2;
#endif
#if STOKE_EMBERS_AVX2
    has = has || (kernels == AdvectionKernels::Avx2 && __builtin_cpu_supports("avx2"));
#endif
    if (!has) return false;
    mKernels = kernels;
    return true;
}

void EmberSystem::emit(const Array3f& burned, const Array3f& temperatureK, const MacVelocity& vel,
                       float dt, uint64_t stepIndex)
{
    // dt is not needed: burned already covers the substep.
    const GridSpec& g = mGrid;
    requireShape(burned, g.nx, g.ny, g.nz, "burned");
    requireShape(temperatureK, g.nx, g.ny, g.nz, "temperatureK");
    requireVelocity(g, vel);
    const SliceCells cells{burned.data(), temperatureK.data(), g.nx, g.ny, g.nz};
    emitFrom(cells, VelocitySampler(g, vel.u, vel.v, vel.w), stepIndex);
}

void EmberSystem::emit(const TiledField& burned, const TiledField& temperatureK, const TiledMac& vel, float dt,
                       uint64_t stepIndex)
{
    const GridSpec& g = mGrid;
    requireTiles(burned, g.nx, g.ny, g.nz, "burned");
    requireTiles(temperatureK, g.nx, g.ny, g.nz, "temperatureK");
    if (!burned.index().sameTiles(temperatureK.index()))
        throw std::invalid_argument("embers: burned and temperatureK are stored in different tiles.");
    requireVelocity(g, vel);
    const TileCells cells{burned, temperatureK, g.nx, g.ny, g.nz};
    emitFrom(cells, TiledVelocitySampler(g, vel.component(0), vel.component(1), vel.component(2)), stepIndex);
}

template <typename Cells, typename Sampler>
void EmberSystem::emitFrom(const Cells& cells, const Sampler& sample, uint64_t stepIndex)
{
    if (!mParticles.consistent()) {
        throw std::invalid_argument("embers: the particle arrays have different lengths.");
    }
    const GridSpec& g = mGrid;
    const EmberSettings& s = mSettings;
    const double perUnit = double(s.rate) * double(g.dx) * double(g.dx) * double(g.dx);
    const uint32_t seed = s.seed;

    // The integer count of a cell (kernels/random.h, as the device computes it).
    auto cellCount = [&](size_t cell, float b) -> size_t {
        return size_t(stoke_ember_cell_count(seed, stepIndex, cell, b, perUnit, stoke_u64(s.maxParticles)));
    };

    const int units = cells.units();
    mUnitCounts.resize(size_t(units));
    parallelFor(units, [&](int u) {
        size_t count = 0;
        cells.visit(u, [&](size_t cell, int, int, int, float b, float) {
            count += cellCount(cell, b);
            return true;
        });
        mUnitCounts[size_t(u)] = count;
    });
    size_t total = 0;
    for (size_t& c : mUnitCounts) {
        const size_t here = c;
        c = total;  // exclusive prefix: where unit u's particles start among the new ones
        total += here;
    }
    const size_t base = mParticles.size();
    const size_t room = s.maxParticles > base ? s.maxParticles - base : 0;
    const size_t kept = std::min(total, room);
    mDropped += uint64_t(total - kept);
    if (kept == 0) return;
    mParticles.resize(base + kept);

    const float dx = g.dx, jitter = s.speedJitter, meanLife = s.lifetime;
    const uint32_t firstId = mNextId;
    ParticleSoA& p = mParticles;
    parallelFor(units, [&](int u) {
        size_t out = mUnitCounts[size_t(u)];
        if (out >= kept) return;
        cells.visit(u, [&](size_t cell, int i, int j, int k, float b, float tk) {
            const size_t count = cellCount(cell, b);
            if (count == 0) return true;
            const uint64_t key = stoke_ember_cell_key(seed, stepIndex, cell);
            for (size_t m = 0; m < count && out < kept; ++m, ++out) {
                auto draw = [&](uint64_t d) {
                    return stoke_ember_uniform(key, 1 + STOKE_EMBER_DRAWS_PER_PARTICLE * uint64_t(m) + d);
                };
                const float x = g.origin.x + (float(i) + draw(0)) * dx;
                const float y = g.origin.y + (float(j) + draw(1)) * dx;
                const float z = g.origin.z + (float(k) + draw(2)) * dx;
                // Uniform in the ball of radius `jitter`: direction on the sphere, radius
                // with density r^2.
                const float cz = 2.f * draw(3) - 1.f;
                const float phi = 6.2831853f * draw(4);
                const float sz = std::sqrt(std::max(0.f, 1.f - cz * cz));
                const float r = jitter * std::cbrt(draw(5));
                float ux, uy, uz;
                sample(x, y, z, &ux, &uy, &uz);
                const size_t n = base + out;
                p.px[n] = x;
                p.py[n] = y;
                p.pz[n] = z;
                p.vx[n] = ux + r * sz * std::cos(phi);
                p.vy[n] = uy + r * sz * std::sin(phi);
                p.vz[n] = uz + r * cz;
                p.temperatureK[n] = tk;
                p.age[n] = 0.f;
                p.lifetime[n] = meanLife * (0.5f + draw(6));
                p.id[n] = firstId + uint32_t(out);
            }
            return out < kept;
        });
    });
    mNextId = firstId + uint32_t(kept);
}

StokeEmberSubstep emberSubstep(const EmberSettings& s, const GridSpec& g, float ambientK, const Vec3& up, float dt)
{
    StokeEmberSubstep c;
    c.h = dt;
    c.h2 = 0.5f * dt;
    c.h3 = 0.75f * dt;
    c.w1 = (2.f / 9.f) * dt;
    c.w2 = (3.f / 9.f) * dt;
    c.w3 = (4.f / 9.f) * dt;
    c.drag = s.drag;
    const Vec3 dir = normalize(up);
    c.bx = s.buoyancy * dir.x;
    c.by = s.buoyancy * dir.y;
    c.bz = s.buoyancy * dir.z;
    c.ambientK = ambientK;
    c.decayHalf = float(std::exp(-double(s.coolingRate) * 0.5 * double(dt)));
    c.decay34 = float(std::exp(-double(s.coolingRate) * 0.75 * double(dt)));
    c.decayFull = float(std::exp(-double(s.coolingRate) * double(dt)));
    c.deathK = s.deathTemperatureK;
    const Vec3 hi = g.maxCorner();
    c.minX = g.origin.x;
    c.minY = g.origin.y;
    c.minZ = g.origin.z;
    c.maxX = hi.x;
    c.maxY = hi.y;
    c.maxZ = hi.z;
    return c;
}

void EmberSystem::advance(const MacVelocity& vel, float ambientK, const Vec3& up, float dt)
{
    const GridSpec& g = mGrid;
    requireVelocity(g, vel);
    advanceThrough(VelocitySampler(g, vel.u, vel.v, vel.w), ambientK, up, dt);
}

void EmberSystem::advance(const TiledMac& vel, float ambientK, const Vec3& up, float dt)
{
    const GridSpec& g = mGrid;
    requireVelocity(g, vel);
    advanceThrough(TiledVelocitySampler(g, vel.component(0), vel.component(1), vel.component(2)), ambientK, up, dt);
}

template <typename Sampler>
void EmberSystem::advanceThrough(const Sampler& sample, float ambientK, const Vec3& up, float dt)
{
    const GridSpec& g = mGrid;
    if (!mParticles.consistent()) {
        throw std::invalid_argument("embers: the particle arrays have different lengths.");
    }
    const size_t n = mParticles.size();
    if (n == 0) return;

    const EmberSettings& s = mSettings;
    const StokeEmberSubstep c = emberSubstep(s, g, ambientK, up, dt);

    const size_t chunks = chunkCount(n);
    mAlive.resize(n);
    mChunkCounts.resize(chunks);
    uint8_t* alive = mAlive.data();
    const bool rk2 = s.integrator == ParticleIntegrator::Rk2;
    const AdvectionKernels kernels = vectorFits(g) ? mKernels : AdvectionKernels::Scalar;
    // Each chunk: a vector step over whole vectors, the one-particle step for the rest (its
    // lanes give the same bits, so the split is invisible).
    parallelFor(int(chunks), [&](int ci) {
        const size_t begin = size_t(ci) * kChunk, end = std::min(n, begin + kChunk);
        ParticleSoA& p = mParticles;
        size_t kept = 0;
#if STOKE_EMBERS_AVX2
        if (kernels == AdvectionKernels::Avx2) {
            kept = rk2 ? lanes8::advanceRange<ParticleIntegrator::Rk2>(p, alive, begin, end,
                                                                       sample, c, true)
                       : lanes8::advanceRange<ParticleIntegrator::Rk3>(p, alive, begin, end,
                                                                       sample, c, true);
            mChunkCounts[size_t(ci)] = kept;
            return;
        }
#endif
        const bool vector = kernels != AdvectionKernels::Scalar;
        kept = rk2 ? lanes4::advanceRange<ParticleIntegrator::Rk2>(p, alive, begin, end, sample,
                                                                   c, vector)
                   : lanes4::advanceRange<ParticleIntegrator::Rk3>(p, alive, begin, end, sample,
                                                                   c, vector);
        mChunkCounts[size_t(ci)] = kept;
    });

    size_t total = 0;
    for (size_t& cc : mChunkCounts) {
        const size_t here = cc;
        cc = total;
        total += here;
    }
    if (total == n) return;

    // Stable compaction into the scratch arrays, each chunk to its prefix offset, then a swap.
    mScratch.resize(total);
    ParticleSoA& src = mParticles;
    ParticleSoA& dst = mScratch;
    parallelFor(int(chunks), [&](int ci) {
        const size_t begin = size_t(ci) * kChunk, end = std::min(n, begin + kChunk);
        const size_t out = mChunkCounts[size_t(ci)];
        copyKept(src.px, &dst.px, alive, begin, end, out);
        copyKept(src.py, &dst.py, alive, begin, end, out);
        copyKept(src.pz, &dst.pz, alive, begin, end, out);
        copyKept(src.vx, &dst.vx, alive, begin, end, out);
        copyKept(src.vy, &dst.vy, alive, begin, end, out);
        copyKept(src.vz, &dst.vz, alive, begin, end, out);
        copyKept(src.temperatureK, &dst.temperatureK, alive, begin, end, out);
        copyKept(src.age, &dst.age, alive, begin, end, out);
        copyKept(src.lifetime, &dst.lifetime, alive, begin, end, out);
        copyKept(src.id, &dst.id, alive, begin, end, out);
    });
    std::swap(mParticles, mScratch);
}

void EmberSystem::write(std::ostream& os) const
{
    const ParticleSoA& p = mParticles;
    os.write(kMagic, sizeof(kMagic));
    writePod(os, kVersion);
    writePod(os, uint64_t(p.size()));
    writePod(os, mNextId);
    writePod(os, mDropped);
    for (const std::vector<float>* a : {&p.px, &p.py, &p.pz, &p.vx, &p.vy, &p.vz,
                                        &p.temperatureK, &p.age, &p.lifetime}) {
        writeArray(os, *a);
    }
    writeArray(os, p.id);
}

void EmberSystem::read(std::istream& is, const std::string& pathForErrors)
{
    auto fail = [&](const std::string& why) {
        throw IoError(pathForErrors + ": ember particles: " + why);
    };
    char magic[sizeof(kMagic)];
    if (!is.read(magic, sizeof(magic))) fail("the record is truncated (no header).");
    if (std::memcmp(magic, kMagic, sizeof(kMagic)) != 0) fail("not an ember particle record.");
    uint32_t version = 0, nextId = 0;
    uint64_t count = 0, dropped = 0;
    if (!readPod(is, &version) || !readPod(is, &count) || !readPod(is, &nextId) ||
        !readPod(is, &dropped)) {
        fail("the record is truncated (no header).");
    }
    if (version != kVersion) {
        fail("record version " + std::to_string(version) + ", this build reads version " +
             std::to_string(kVersion) + ".");
    }
    // A damaged count must not become a huge allocation: check it against what the stream holds.
    const std::istream::pos_type here = is.tellg();
    if (here != std::istream::pos_type(-1)) {
        is.seekg(0, std::ios_base::end);
        const std::istream::pos_type endPos = is.tellg();
        is.seekg(here);
        const uint64_t left = uint64_t(std::streamoff(endPos - here));
        if (count > left / kBytesPerParticle) {
            fail("the record holds " + std::to_string(count) + " particles but only " +
                 std::to_string(left) + " bytes follow.");
        }
    }
    ParticleSoA p;
    p.resize(size_t(count));
    bool ok = true;
    for (std::vector<float>* a : {&p.px, &p.py, &p.pz, &p.vx, &p.vy, &p.vz, &p.temperatureK,
                                  &p.age, &p.lifetime}) {
        ok = ok && readArray(is, a);
    }
    ok = ok && readArray(is, &p.id);
    if (!ok) fail("the record is truncated (" + std::to_string(count) + " particles expected).");
    mParticles = std::move(p);
    mNextId = nextId;
    mDropped = dropped;
}

PointsField embersPointsField(const ParticleSoA& particles)
{
    PointsField f;
    f.name = "embers";
    f.count = particles.size();
    f.px = particles.px.data();
    f.py = particles.py.data();
    f.pz = particles.pz.data();
    f.vec3Attributes.push_back(
        {"v", {particles.vx.data(), particles.vy.data(), particles.vz.data()}});
    f.floatAttributes.push_back({"temperature", particles.temperatureK.data()});
    f.floatAttributes.push_back({"age", particles.age.data()});
    f.uintAttributes.push_back({"id", particles.id.data()});
    return f;
}

}  // namespace stoke
