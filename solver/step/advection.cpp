// Semi-Lagrangian advection with an RK2 (midpoint) backtrace and trilinear sampling (Stam 1999,
// "Stable Fluids"), and MacCormack (Selle, Fedkiw, Kim, Liu and Osher 2008, "An Unconditionally
// Stable MacCormack Method", sec. 4): phi = phi_fwd + (phi_src - phi_back) / 2, reverting to the
// semi-Lagrangian value wherever that leaves the range of the samples the forward step read.
//
// The sweeps run row by row: a row's departure points are computed once into a small buffer and
// then every field of the row's shape is sampled there with the same brackets, so scalar fields
// advected together share the backtrace. Cell-centred MacCormack runs both of its sweeps as one
// pipeline over z-slabs: the backward sweep of slab k starts once the forward sweep has passed
// slab k + D (D: the farthest a departure point reaches in z), and the forward values, bounds and
// results live only in rings of slabs inside the two scratch arrays, so any number of fields,
// in place or not, takes no memory beyond those two arrays.
#include "solver/step/advection.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include "solver/core/parallel.h"
#include "solver/step/interp_trilinear.h"
#include "solver/step/slab_ring.h"
#include "solver/step/transport_faces.h"

// The AVX2 kernels are compiled with a target pragma and chosen at run time, so the build stays
// plain x86-64.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define STOKE_ADVECTION_AVX2 1
#else
#define STOKE_ADVECTION_AVX2 0
#endif

namespace stoke {
namespace {

using interp::Lattice;
using interp::RingLattice;
using interp::VelocityLattice;

constexpr int kSpan = 256;  // samples of a row per kernel call (the stack buffers' length)
constexpr int kMaxGroup = 8;  // scalar fields that share one backtrace

// The row kernels of one instruction set (interp_simd.h).
struct Kernels {
    using Departures = void (*)(const VelocityLattice&, float, int, int, int, int, float*, float*,
                                float*);
    Departures departures[4];  // by layout + 1: cell centred, u-, v-, w-faces
    void (*sample)(const Lattice*, int, const float*, const float*, const float*, int,
                   float* const*);
    void (*sampleMinMax)(const Lattice*, int, const float*, const float*, const float*, int,
                         float* const*, float* const*, float* const*);
    void (*sampleRing)(const RingLattice*, int, const float*, const float*, const float*, int,
                       float* const*);
    void (*correct)(const float*, const float*, const float*, const float*, const float*, int,
                    float*);
    float (*maxAbs)(const float*, size_t);
};

namespace simd4 {
#define STOKE_SIMD_LANES 4
#include "solver/step/interp_simd.h"
#undef STOKE_SIMD_LANES
}  // namespace simd4

#if STOKE_ADVECTION_AVX2
#pragma GCC push_options
#pragma GCC target("avx2")
namespace simd8 {
#define STOKE_SIMD_LANES 8
#include "solver/step/interp_simd.h"
#undef STOKE_SIMD_LANES
}  // namespace simd8
#pragma GCC pop_options
#endif

bool cpuHas(AdvectionKernels k)
{
    switch (k) {
    case AdvectionKernels::Scalar: return true;
#if defined(__SSE2__)
    case AdvectionKernels::Sse2: return true;
#endif
#if STOKE_ADVECTION_AVX2
    case AdvectionKernels::Avx2: return __builtin_cpu_supports("avx2");
#endif
    default: return false;
    }
}

const Kernels& kernelsFor(AdvectionKernels k)
{
    static const Kernels scalar = simd4::makeKernels<false>();
    static const Kernels four = simd4::makeKernels<true>();
#if STOKE_ADVECTION_AVX2
    static const Kernels eight = simd8::makeKernels<true>();
    if (k == AdvectionKernels::Avx2) return eight;
#endif
    return k == AdvectionKernels::Scalar ? scalar : four;
}

void requireShape(const Array3f& a, int nx, int ny, int nz, const char* what)
{
    if (a.nx() == nx && a.ny() == ny && a.nz() == nz) return;
    throw std::invalid_argument(
        "advection: " + std::string(what) + " has " + std::to_string(a.nx()) + " x " +
        std::to_string(a.ny()) + " x " + std::to_string(a.nz()) + " samples, the grid needs " +
        std::to_string(nx) + " x " + std::to_string(ny) + " x " + std::to_string(nz));
}

void requireVelocity(const GridSpec& g, const MacVelocity& vel, const char* what)
{
    requireShape(vel.u, g.nx + 1, g.ny, g.nz, (std::string(what) + ".u").c_str());
    requireShape(vel.v, g.nx, g.ny + 1, g.nz, (std::string(what) + ".v").c_str());
    requireShape(vel.w, g.nx, g.ny, g.nz + 1, (std::string(what) + ".w").c_str());
}

// The vector kernels load a bracket's x samples as one pair and index lanes with 32-bit ints.
bool vectorizable(const GridSpec& g)
{
    return g.nx > 1 && transport::largestComponent(g) < (size_t(1) << 31);
}

// Calls body(j, i0, n, gx, gy, gz) for every span of at most kSpan samples of every row of slab k
// of a field with sx by sy samples per slab laid out as `layout` (-1: cell centred, else the face
// axis), g holding the span's departure points for s cells per (m/s).
template <typename Body>
void forEachSpan(const Kernels& kern, int layout, const VelocityLattice& vel, float s, int sx,
                 int sy, int k, const Body& body)
{
    alignas(32) float gx[kSpan], gy[kSpan], gz[kSpan];
    for (int j = 0; j < sy; ++j)
        for (int i0 = 0; i0 < sx; i0 += kSpan) {
            const int n = std::min(kSpan, sx - i0);
            kern.departures[layout + 1](vel, s, j, k, i0, n, gx, gy, gz);
            body(j, i0, n, gx, gy, gz);
        }
}

// Slabs D such that every z-bracket a sweep with |s| cells per (m/s) reads from slab k lies in
// [k - D, k + D]; -1 where w is not finite. |the midpoint's w| <= max |w| (trilinear weights are
// convex, up to a few ulps, covered by the relative margin), and gz carries up to 0.01 cells of
// rounding at any grid size we can hold.
int zReach(const Kernels& kern, const Array3f& w, float s)
{
    const size_t slab = size_t(w.nx()) * size_t(w.ny());
    const double maxW = parallelMax(w.nz(), [&](int k) {
        return double(kern.maxAbs(w.data() + slab * size_t(k), slab));
    });
    const double r = std::fabs(double(s)) * maxW * (1.0 + 1e-5) + 0.01;
    if (!(r < 1e6)) return -1;
    return int(std::ceil(r)) + 1;
}

int nextPow2(int n)
{
    int p = 1;
    while (p < n) p *= 2;
    return p;
}

// Hands out ring storage from the two scratch arrays.
struct ScratchPool {
    float* base[2];
    size_t left[2];

    float* take(size_t floats)
    {
        for (int a = 0; a < 2; ++a)
            if (left[a] >= floats) {
                float* p = base[a];
                base[a] += floats;
                left[a] -= floats;
                return p;
            }
        return nullptr;
    }
};

// Fields first .. first + count - 1 of a group.
template <typename Group>
Group subgroup(const Group& g, int first, int count)
{
    Group r = g;
    r.count = count;
    r.aliased = false;
    for (int c = 0; c < count; ++c) {
        r.src[c] = g.src[first + c];
        r.dst[c] = g.dst[first + c];
        r.aliased = r.aliased || r.src[c] == r.dst[c];
    }
    return r;
}

void copySlabs(const float* src, float* dst, size_t slab, int nz)
{
    parallelFor(nz, [&](int k) {
        std::memcpy(dst + slab * size_t(k), src + slab * size_t(k), slab * sizeof(float));
    });
}

}  // namespace

// Scalar fields advected together: one shape (the grid's cells), one backtrace.
struct Advector::Group {
    AdvectionScheme scheme;
    const Kernels* kern;
    VelocityLattice vel;
    float s;  // dt / dx
    int count;
    const float* src[kMaxGroup];
    float* dst[kMaxGroup];
    bool aliased;  // some dst[c] == src[c]
    int reach;  // zReach, or -1 (not computed or unbounded)
};

AdvectionKernels bestAdvectionKernels()
{
    for (AdvectionKernels k : {AdvectionKernels::Avx2, AdvectionKernels::Sse2})
        if (cpuHas(k)) return k;
    return AdvectionKernels::Scalar;
}

void sampleRow(AdvectionKernels kernels, const Array3f* const* fields, int count, const float* gx,
               const float* gy, const float* gz, int n, float* const* out)
{
    if (count > kMaxGroup) throw std::invalid_argument("sampleRow: at most 8 fields");
    Lattice src[kMaxGroup];
    for (int c = 0; c < count; ++c) src[c] = Lattice(*fields[c]);
    const Array3f& f = *fields[0];
    const bool vector = f.nx() > 1 && f.size() < (size_t(1) << 31);
    kernelsFor(vector && cpuHas(kernels) ? kernels : AdvectionKernels::Scalar).sample(src, count, gx, gy, gz, n, out);
}

void sampleRingRow(AdvectionKernels kernels, const float* const* rings, int count, int nx, int ny, int nz, int slots,
                   const float* gx, const float* gy, const float* gz, int n, float* const* out)
{
    if (count > kMaxGroup) throw std::invalid_argument("sampleRingRow: at most 8 fields");
    RingLattice src[kMaxGroup];
    for (int c = 0; c < count; ++c) src[c] = RingLattice(rings[c], nx, ny, nz, slots);
    const bool vector = nx > 1 && size_t(nx) * size_t(ny) * size_t(slots) < (size_t(1) << 31);
    kernelsFor(vector && cpuHas(kernels) ? kernels : AdvectionKernels::Scalar)
        .sampleRing(src, count, gx, gy, gz, n, out);
}

void correctRow(AdvectionKernels kernels, const float* fwd, const float* src, const float* back, const float* lo,
                const float* hi, int n, float* out)
{
    kernelsFor(cpuHas(kernels) ? kernels : AdvectionKernels::Scalar).correct(fwd, src, back, lo, hi, n, out);
}

void departureRow(AdvectionKernels kernels, const MacVelocity& vel, float s, int j, int k, int i0, int n,
                  float* gx, float* gy, float* gz)
{
    const bool vector = vel.v.nx() > 1 && vel.u.size() < (size_t(1) << 31);
    kernelsFor(vector && cpuHas(kernels) ? kernels : AdvectionKernels::Scalar)
        .departures[0](VelocityLattice(vel), s, j, k, i0, n, gx, gy, gz);
}

float sampleCellCentred(const GridSpec& grid, const Array3f& field, const Vec3& world)
{
    const Vec3 q = grid.worldToCellIndex(world);
    return interp::sampleAt(Lattice(field), q.x, q.y, q.z);
}

Vec3 sampleVelocity(const GridSpec& grid, const MacVelocity& vel, const Vec3& world)
{
    const Vec3 q = grid.worldToCellIndex(world);
    Vec3 r;
    interp::velocityAtCellIndex(VelocityLattice(vel), q.x, q.y, q.z, &r.x, &r.y, &r.z);
    return r;
}

Advector::Advector(const GridSpec& grid) : mGrid(grid), mKernels(bestAdvectionKernels())
{
    // Storage for the largest component, read and written through Lattices of each field's own
    // shape, so switching between components never reallocates or refills.
    transport::resizeToLargestComponent(grid, &mForward);
    transport::resizeToLargestComponent(grid, &mBackward);
}

bool Advector::useKernels(AdvectionKernels kernels)
{
    if (!cpuHas(kernels)) return false;
    mKernels = kernels;
    return true;
}

void Advector::advectScalar(AdvectionScheme scheme, const MacVelocity& vel, float dt,
                            const Array3f& src, Array3f* dst)
{
    advectScalars(scheme, vel, dt, {&src}, {dst});
}

void Advector::advectScalars(AdvectionScheme scheme, const MacVelocity& vel, float dt,
                             const std::vector<const Array3f*>& src,
                             const std::vector<Array3f*>& dst)
{
    const GridSpec& g = mGrid;
    requireVelocity(g, vel, "velocity");
    if (src.size() != dst.size())
        throw std::invalid_argument("advection: " + std::to_string(src.size()) + " fields but " +
                                    std::to_string(dst.size()) + " destinations");
    for (size_t c = 0; c < src.size(); ++c) {
        requireShape(*src[c], g.nx, g.ny, g.nz, "scalar field");
        for (size_t d = 0; d < src.size(); ++d)
            if (d != c && (dst[c] == dst[d] || dst[c] == src[d]))
                throw std::invalid_argument(
                    "advection: fields " + std::to_string(c) + " and " + std::to_string(d) +
                    " share storage (only a field's own destination may alias it)");
    }
    for (size_t c = 0; c < src.size(); ++c)
        if (dst[c] != src[c] && !dst[c]->sameShape(*src[c])) dst[c]->resize(g.nx, g.ny, g.nz);
    if (g.cellCount() == 0 || src.empty()) return;

    Group grp;
    grp.scheme = scheme;
    grp.kern = &kernelsFor(vectorizable(g) ? mKernels : AdvectionKernels::Scalar);
    grp.vel = VelocityLattice(vel);
    grp.s = dt / g.dx;
    grp.reach = -1;
    bool aliased = false;
    for (size_t c = 0; c < src.size(); ++c) aliased = aliased || dst[c] == src[c];
    // Only in-place semi-Lagrangian and MacCormack keep rings, whose windows need the reach.
    if (aliased || scheme == AdvectionScheme::MacCormack) grp.reach = zReach(*grp.kern, vel.w, grp.s);
    for (size_t first = 0; first < src.size(); first += kMaxGroup) {
        grp.count = int(std::min(src.size() - first, size_t(kMaxGroup)));
        grp.aliased = false;
        for (int c = 0; c < grp.count; ++c) {
            grp.src[c] = src[first + size_t(c)]->data();
            grp.dst[c] = dst[first + size_t(c)]->data();
            grp.aliased = grp.aliased || grp.src[c] == grp.dst[c];
        }
        if (scheme == AdvectionScheme::MacCormack)
            macCormackGroup(grp);
        else
            semiLagrangianGroup(grp);
    }
}

void Advector::semiLagrangianGroup(const Group& grp)
{
    const GridSpec& g = mGrid;
    const Kernels& kern = *grp.kern;
    const size_t slab = size_t(g.nx) * size_t(g.ny);
    Lattice src[kMaxGroup];
    for (int c = 0; c < grp.count; ++c) src[c] = Lattice(grp.src[c], g.nx, g.ny, g.nz);
    // out[c] = base[c] + slot's offset: the destination itself, or a ring slot.
    auto sweepSlab = [&](int k, float* const* base) {
        forEachSpan(kern, -1, grp.vel, grp.s, g.nx, g.ny, k,
                    [&](int j, int i0, int n, const float* gx, const float* gy, const float* gz) {
                        float* out[kMaxGroup];
                        for (int c = 0; c < grp.count; ++c)
                            out[c] = base[c] + size_t(g.nx) * size_t(j) + size_t(i0);
                        kern.sample(src, grp.count, gx, gy, gz, n, out);
                    });
    };
    if (!grp.aliased) {
        parallelFor(g.nz, [&](int k) {
            float* base[kMaxGroup];
            for (int c = 0; c < grp.count; ++c) base[c] = grp.dst[c] + slab * size_t(k);
            sweepSlab(k, base);
        });
        return;
    }
    // In place: slab k's results wait in a ring until no later slab reads its sources, i.e. until
    // the sweep has passed k + D.
    const int reach = grp.reach, batch = 8;
    const int slots = ringSlots(g.nz, reach, batch);
    ScratchPool pool{{mForward.data(), mBackward.data()}, {mForward.size(), mBackward.size()}};
    float* ring[kMaxGroup];
    bool fits = reach >= 0;
    for (int c = 0; c < grp.count && fits; ++c)
        fits = (ring[c] = pool.take(size_t(slots) * slab)) != nullptr;
    if (!fits && grp.count > 1) {
        // Fewer fields per ring set: each half shares its own backtrace.
        const int half = grp.count / 2;
        semiLagrangianGroup(subgroup(grp, 0, half));
        semiLagrangianGroup(subgroup(grp, half, grp.count - half));
        return;
    }
    if (!fits) {
        fallbackField(grp, 0);
        return;
    }
    ringSweep(
        g.nz, reach, batch,
        [&](int k, int slot) {
            float* base[kMaxGroup];
            for (int c = 0; c < grp.count; ++c) base[c] = ring[c] + slab * size_t(slot);
            sweepSlab(k, base);
        },
        [&](int k, int slot) {
            for (int c = 0; c < grp.count; ++c)
                std::memcpy(grp.dst[c] + slab * size_t(k), ring[c] + slab * size_t(slot), slab * sizeof(float));
        });
}

void Advector::macCormackGroup(const Group& grp)
{
    const GridSpec& g = mGrid;
    const Kernels& kern = *grp.kern;
    const int nz = g.nz, count = grp.count, reach = grp.reach;
    const size_t slab = size_t(g.nx) * size_t(g.ny);

    // The ring layout: forward values in rings of fwdSlots = 2^n slabs (sampled anywhere in the
    // window), bounds in rings of boundSlots (read at their own cell). With a batch of B slabs per
    // wave, a wave's forward sweep writes slabs [a, a + B) while its backward sweep reads forward
    // values in [a - B - 2D, a) and bounds in [a - B - D, a - D): 2B + 2D and 2B + D slots.
    // The largest batch with which all the group's fields fit is taken.
    int batch = 0, fwdSlots = 0, boundSlots = 0;
    float *fwd[kMaxGroup], *lo[kMaxGroup], *hi[kMaxGroup];
    if (reach >= 0) {
        const int minFwd = nextPow2(2 * reach + 2);
        for (int slots = minFwd; slots <= 2 * minFwd && batch == 0; slots *= 2)
            for (int b = std::min(16, (slots - 2 * reach) / 2); b >= 1 && batch == 0; --b) {
                ScratchPool pool{{mForward.data(), mBackward.data()},
                                 {mForward.size(), mBackward.size()}};
                bool fits = true;
                for (int c = 0; c < count && fits; ++c) {
                    fwd[c] = pool.take(size_t(slots) * slab);
                    lo[c] = pool.take(size_t(2 * b + reach) * slab);
                    hi[c] = pool.take(size_t(2 * b + reach) * slab);
                    fits = fwd[c] && lo[c] && hi[c];
                }
                if (fits) {
                    batch = b;
                    fwdSlots = slots;
                    boundSlots = 2 * b + reach;
                }
            }
    }
    if (batch == 0 && count > 1) {
        // Fewer fields per ring set: each half shares its own backtrace.
        const int half = count / 2;
        macCormackGroup(subgroup(grp, 0, half));
        macCormackGroup(subgroup(grp, half, count - half));
        return;
    }
    if (batch == 0) {
        // Departure points reach too far (or w is not finite) for the rings of even one field:
        // through the whole scratch arrays instead.
        fallbackField(grp, 0);
        return;
    }

    Lattice src[kMaxGroup];
    RingLattice fwdRing[kMaxGroup];
    for (int c = 0; c < count; ++c) {
        src[c] = Lattice(grp.src[c], g.nx, g.ny, nz);
        fwdRing[c] = RingLattice(fwd[c], g.nx, g.ny, nz, fwdSlots);
    }
    const int fwdMask = fwdSlots - 1;
    // Forward sweep of slab k: the semi-Lagrangian values and their bounds, into the rings.
    auto forwardSlab = [&](int k) {
        const size_t fs = slab * size_t(k & fwdMask), bs = slab * size_t(k % boundSlots);
        forEachSpan(kern, -1, grp.vel, grp.s, g.nx, g.ny, k,
                    [&](int j, int i0, int n, const float* gx, const float* gy, const float* gz) {
                        const size_t row = size_t(g.nx) * size_t(j) + size_t(i0);
                        float *f[kMaxGroup], *l[kMaxGroup], *h[kMaxGroup];
                        for (int c = 0; c < count; ++c) {
                            f[c] = fwd[c] + fs + row;
                            l[c] = lo[c] + bs + row;
                            h[c] = hi[c] + bs + row;
                        }
                        kern.sampleMinMax(src, count, gx, gy, gz, n, f, l, h);
                    });
    };
    // Backward sweep of slab k: the forward field traced back, the limited correction, written
    // to the destination (its own cells only, so in place is safe).
    auto backwardSlab = [&](int k) {
        const size_t fs = slab * size_t(k & fwdMask), bs = slab * size_t(k % boundSlots);
        const size_t ks = slab * size_t(k);
        alignas(32) float back[kMaxGroup][kSpan];
        alignas(32) float out[kSpan];
        forEachSpan(kern, -1, grp.vel, -grp.s, g.nx, g.ny, k,
                    [&](int j, int i0, int n, const float* gx, const float* gy, const float* gz) {
                        const size_t row = size_t(g.nx) * size_t(j) + size_t(i0);
                        float* b[kMaxGroup];
                        for (int c = 0; c < count; ++c) b[c] = back[c];
                        kern.sampleRing(fwdRing, count, gx, gy, gz, n, b);
                        for (int c = 0; c < count; ++c) {
                            kern.correct(fwd[c] + fs + row, grp.src[c] + ks + row, back[c],
                                         lo[c] + bs + row, hi[c] + bs + row, n, out);
                            std::memcpy(grp.dst[c] + ks + row, out, size_t(n) * sizeof(float));
                        }
                    });
    };
    // Waves: the backward sweep of slab k needs the forward sweep through k + D, and must not
    // overwrite (in place) a source a running forward sweep still reads, which k < a - D ensures.
    pipelinedSweep(nz, reach, batch, forwardSlab, backwardSlab);
}

void Advector::fallbackField(const Group& grp, int c)
{
    // The source is copied to scratch first, so the destination may alias it; MacCormack's forward
    // values take the other scratch array, and its bounds are found again by a third trace.
    const GridSpec& g = mGrid;
    const Kernels& kern = *grp.kern;
    const size_t slab = size_t(g.nx) * size_t(g.ny);
    float* copy = mBackward.data();
    copySlabs(grp.src[c], copy, slab, g.nz);
    const Lattice src(copy, g.nx, g.ny, g.nz);
    float* dst = grp.dst[c];
    const bool mc = grp.scheme == AdvectionScheme::MacCormack;
    float* fwd = mc ? mForward.data() : dst;
    parallelFor(g.nz, [&](int k) {
        forEachSpan(kern, -1, grp.vel, grp.s, g.nx, g.ny, k,
                    [&](int j, int i0, int n, const float* gx, const float* gy, const float* gz) {
                        float* out = fwd + slab * size_t(k) + size_t(g.nx) * size_t(j) + size_t(i0);
                        kern.sample(&src, 1, gx, gy, gz, n, &out);
                    });
    });
    if (!mc) return;
    const Lattice fwdView(fwd, g.nx, g.ny, g.nz);
    parallelFor(g.nz, [&](int k) {
        alignas(32) float f[kSpan], l[kSpan], h[kSpan], back[kSpan], out[kSpan];
        alignas(32) float gx[kSpan], gy[kSpan], gz[kSpan];
        forEachSpan(kern, -1, grp.vel, -grp.s, g.nx, g.ny, k,
                    [&](int j, int i0, int n, const float* bx, const float* by, const float* bz) {
                        float* pb = back;
                        kern.sample(&fwdView, 1, bx, by, bz, n, &pb);
                        kern.departures[0](grp.vel, grp.s, j, k, i0, n, gx, gy, gz);
                        float *pf = f, *pl = l, *ph = h;
                        kern.sampleMinMax(&src, 1, gx, gy, gz, n, &pf, &pl, &ph);
                        const size_t at = slab * size_t(k) + size_t(g.nx) * size_t(j) + size_t(i0);
                        kern.correct(f, copy + at, back, l, h, n, out);
                        std::memcpy(dst + at, out, size_t(n) * sizeof(float));
                    });
    });
}

template <int kAxis>
void Advector::advectComponent(AdvectionScheme scheme, const MacVelocity& vel, float s,
                               const Array3f& src, Array3f* dst)
{
    const Kernels& kern =
        kernelsFor(vectorizable(mGrid) ? mKernels : AdvectionKernels::Scalar);
    const VelocityLattice lat(vel);
    const int sx = src.nx(), sy = src.ny(), sz = src.nz();
    const size_t slab = size_t(sx) * size_t(sy);
    const Lattice view(src);
    auto offset = [&](int j, int k, int i0) {
        return slab * size_t(k) + size_t(sx) * size_t(j) + size_t(i0);
    };
    if (scheme == AdvectionScheme::SemiLagrangian) {
        parallelFor(sz, [&](int k) {
            forEachSpan(kern, kAxis, lat, s, sx, sy, k,
                        [&](int j, int i0, int n, const float* gx, const float* gy,
                            const float* gz) {
                            float* out = dst->data() + offset(j, k, i0);
                            kern.sample(&view, 1, gx, gy, gz, n, &out);
                        });
        });
        return;
    }
    // MacCormack through whole scratch arrays (the components are traced separately, so nothing
    // is shared): forward values in mForward, lower bounds in mBackward, upper bounds in dst until
    // the correction replaces them.
    float* fwd = mForward.data();
    float* lo = mBackward.data();
    parallelFor(sz, [&](int k) {
        forEachSpan(kern, kAxis, lat, s, sx, sy, k,
                    [&](int j, int i0, int n, const float* gx, const float* gy, const float* gz) {
                        const size_t o = offset(j, k, i0);
                        float *f = fwd + o, *l = lo + o, *h = dst->data() + o;
                        kern.sampleMinMax(&view, 1, gx, gy, gz, n, &f, &l, &h);
                    });
    });
    const Lattice fwdView(fwd, sx, sy, sz);
    parallelFor(sz, [&](int k) {
        alignas(32) float back[kSpan], out[kSpan];
        forEachSpan(kern, kAxis, lat, -s, sx, sy, k,
                    [&](int j, int i0, int n, const float* gx, const float* gy, const float* gz) {
                        float* b = back;
                        kern.sample(&fwdView, 1, gx, gy, gz, n, &b);
                        const size_t o = offset(j, k, i0);
                        kern.correct(fwd + o, src.data() + o, back, lo + o, dst->data() + o, n,
                                     out);
                        std::memcpy(dst->data() + o, out, size_t(n) * sizeof(float));
                    });
    });
}

void Advector::advectVelocity(AdvectionScheme scheme, const MacVelocity& vel, float dt,
                              MacVelocity* dst)
{
    const GridSpec& g = mGrid;
    requireVelocity(g, vel, "velocity");
    if (dst == &vel) throw std::invalid_argument("advection: dst aliases the velocity");
    if (!dst->u.sameShape(vel.u) || !dst->v.sameShape(vel.v) || !dst->w.sameShape(vel.w))
        dst->resize(g);
    if (g.cellCount() == 0) return;
    // Every component travels through the same, unchanged field `vel`.
    const float s = dt / g.dx;
    advectComponent<0>(scheme, vel, s, vel.u, &dst->u);
    advectComponent<1>(scheme, vel, s, vel.v, &dst->v);
    advectComponent<2>(scheme, vel, s, vel.w, &dst->w);
}

}  // namespace stoke
