// Trilinear interpolation on a regular lattice of samples (Stam 1999, "Stable Fluids", sec. 3.2),
// shared by advection and the samplers, and the RK2 (midpoint) departure point of one sample.
// Coordinates are in sample-index space (sample n at n); points outside the lattice read the
// nearest boundary sample (constant extrapolation). This is the scalar reference: the vector
// kernels in interp_simd.h reproduce its bits lane by lane.
#pragma once

#include <algorithm>
#include <cstddef>

#include "kernels/layout.h"
#include "solver/core/array3.h"
#include "solver/core/mac_grid.h"

// The samplers sit in the innermost loops of every advection sweep; GCC will not inline them on
// its own heuristics, and the calls cost more than the arithmetic.
#if defined(__GNUC__)
#define STOKE_INTERP_INLINE inline __attribute__((always_inline))
#else
#define STOKE_INTERP_INLINE inline
#endif

namespace stoke {
namespace interp {

// One axis of a lattice, with what the inner loop needs precomputed. The bounds are ints, not
// floats, so that stores to a float output cannot alias them and they stay in registers.
struct Axis {
    int last = 0;  // n - 1: coordinates are clamped to [0, n - 1]
    int lastLower = 0;  // max(n - 2, 0): the highest lower sample of a bracket
    size_t stride = 0;  // linear distance between neighbouring samples along the axis
    size_t step = 0;  // stride, or 0 where n = 1 (both bracket samples are sample 0)

    Axis() = default;
    Axis(int n, size_t s)
        : last(n - 1), lastLower(n > 1 ? n - 2 : 0), stride(s), step(n > 1 ? s : 0)
    {
    }
};

// A read-only view of nx by ny by nz samples, x fastest. Lets MacCormack's scratch storage, sized
// once for the largest velocity component, be read with any component's shape.
struct Lattice {
    const float* data = nullptr;
    int nx = 0, ny = 0, nz = 0;
    Axis x, y, z;

    Lattice() = default;
    Lattice(const float* d, int sx, int sy, int sz)
        : data(d), nx(sx), ny(sy), nz(sz), x(sx, 1), y(sy, size_t(sx)),
          z(sz, size_t(sx) * size_t(sy))
    {
    }
    explicit Lattice(const Array3f& a) : Lattice(a.data(), a.nx(), a.ny(), a.nz()) { }
};

// The lower sample of the pair bracketing a coordinate, and the weight of the upper one.
struct Bracket {
    int i = 0;
    float t = 0.f;
};

STOKE_INTERP_INLINE Bracket bracket(const Axis& a, float g)
{
    // Written so that a NaN coordinate reads sample 0 instead of an out-of-range index.
    g = g > 0.f ? g : 0.f;
    g = std::min(g, float(a.last));
    // floor(min(g, n - 2)) = min(floor(g), n - 2): at g = n - 1 the bracket is (n - 2, n - 1), t
    // = 1.
    const int i = int(std::min(g, float(a.lastLower)));
    return {i, g - float(i)};
}

// a + t (b - a) returns a exactly when a == b, so a constant field stays bit-exact.
STOKE_INTERP_INLINE float lerp(float a, float b, float t)
{
    return a + t * (b - a);
}

// The 8 samples around a point, as four x-pairs: (y0 z0), (y1 z0), (y0 z1), (y1 z1). kUnitX
// promises nx >= 2, so the x neighbour is the next float: fewer live strides in the inner loops.
template <bool kUnitX>
struct Corners {
    const float *p00, *p10, *p01, *p11;
    size_t sx;

    STOKE_INTERP_INLINE Corners(const Lattice& f, const Bracket& x, const Bracket& y,
                                const Bracket& z)
    {
        p00 = f.data + stoke_linear_index(x.i, y.i, z.i, f.nx, f.ny);
        p10 = p00 + f.y.step;
        p01 = p00 + f.z.step;
        p11 = p01 + f.y.step;
        sx = kUnitX ? 1 : f.x.step;
    }
};

template <bool kUnitX = false>
STOKE_INTERP_INLINE float trilinear(const Lattice& f, const Bracket& x, const Bracket& y,
                                    const Bracket& z)
{
    const Corners<kUnitX> c(f, x, y, z);
    const float c00 = lerp(c.p00[0], c.p00[c.sx], x.t);
    const float c10 = lerp(c.p10[0], c.p10[c.sx], x.t);
    const float c01 = lerp(c.p01[0], c.p01[c.sx], x.t);
    const float c11 = lerp(c.p11[0], c.p11[c.sx], x.t);
    return lerp(lerp(c00, c10, y.t), lerp(c01, c11, y.t), z.t);
}

// trilinear() plus the extrema of the 8 samples it read (MacCormack's limiter bounds).
template <bool kUnitX = false>
STOKE_INTERP_INLINE float trilinearMinMax(const Lattice& f, const Bracket& x, const Bracket& y,
                                          const Bracket& z, float* lo, float* hi)
{
    const Corners<kUnitX> c(f, x, y, z);
    const float s0 = c.p00[0], s1 = c.p00[c.sx], s2 = c.p10[0], s3 = c.p10[c.sx];
    const float s4 = c.p01[0], s5 = c.p01[c.sx], s6 = c.p11[0], s7 = c.p11[c.sx];
    *lo = std::min(std::min(std::min(s0, s1), std::min(s2, s3)),
                   std::min(std::min(s4, s5), std::min(s6, s7)));
    *hi = std::max(std::max(std::max(s0, s1), std::max(s2, s3)),
                   std::max(std::max(s4, s5), std::max(s6, s7)));
    const float c00 = lerp(s0, s1, x.t);
    const float c10 = lerp(s2, s3, x.t);
    const float c01 = lerp(s4, s5, x.t);
    const float c11 = lerp(s6, s7, x.t);
    return lerp(lerp(c00, c10, y.t), lerp(c01, c11, y.t), z.t);
}

template <bool kUnitX = false>
STOKE_INTERP_INLINE float sampleAt(const Lattice& f, float gx, float gy, float gz)
{
    return trilinear<kUnitX>(f, bracket(f.x, gx), bracket(f.y, gy), bracket(f.z, gz));
}

// MacCormack's correction from the backward step, limited to the forward step's bounds: outside
// them the correction has created a new extremum, and the stable forward value is kept.
STOKE_INTERP_INLINE float macCormack(float fwd, float src, float back, float lo, float hi)
{
    const float phi = fwd + 0.5f * (src - back);
    return (phi < lo || phi > hi) ? fwd : phi;
}

// The three face lattices of a MAC velocity.
struct VelocityLattice {
    Lattice u, v, w;
    VelocityLattice() = default;
    explicit VelocityLattice(const MacVelocity& vel) : u(vel.u), v(vel.v), w(vel.w) { }
};

// Velocity (in the field's own units) at a point q in cell-index space (cell centres at integers),
// each component from its own faces: u-face i sits at cell-index x = i - 1/2. The cell-space and
// face-space brackets along each axis are shared between the components that use them.
template <bool kUnitX = false>
STOKE_INTERP_INLINE void velocityAtCellIndex(const VelocityLattice& vel, float qx, float qy, float qz, float* ux,
                                             float* uy, float* uz)
{
    const Bracket cx = bracket(vel.v.x, qx), fx = bracket(vel.u.x, qx + 0.5f);
    const Bracket cy = bracket(vel.u.y, qy), fy = bracket(vel.v.y, qy + 0.5f);
    const Bracket cz = bracket(vel.u.z, qz), fz = bracket(vel.w.z, qz + 0.5f);
    *ux = trilinear<true>(vel.u, fx, cy, cz);  // u has nx + 1 >= 2 samples in x
    *uy = trilinear<kUnitX>(vel.v, cx, fy, cz);
    *uz = trilinear<kUnitX>(vel.w, cx, cy, fz);
}

// A field of which only a window of z-slabs is stored, slab z in slot z mod 2^n of a ring, as
// MacCormack's pipelined sweeps keep it: brackets use the whole field's shape, addresses the ring.
struct RingLattice {
    Lattice shape;  // the whole field's shape; shape.data is the ring's first slot
    size_t slab = 0;  // floats per slot (nx * ny)
    int slotMask = 0;  // 2^n - 1

    RingLattice() = default;
    RingLattice(const float* ring, int nx, int ny, int nz, int slots)
        : shape(ring, nx, ny, nz), slab(size_t(nx) * size_t(ny)), slotMask(slots - 1)
    {
    }
};

template <bool kUnitX = false>
STOKE_INTERP_INLINE float trilinear(const RingLattice& f, const Bracket& x, const Bracket& y,
                                    const Bracket& z)
{
    const Lattice& s = f.shape;
    const int z1 = z.i + (s.z.step != 0 ? 1 : 0);
    const float* p00 = s.data + stoke_linear_index(x.i, y.i, z.i & f.slotMask, s.nx, s.ny);
    const float* p01 = s.data + stoke_linear_index(x.i, y.i, z1 & f.slotMask, s.nx, s.ny);
    const float* p10 = p00 + s.y.step;
    const float* p11 = p01 + s.y.step;
    const size_t sx = kUnitX ? 1 : s.x.step;
    const float c00 = lerp(p00[0], p00[sx], x.t);
    const float c10 = lerp(p10[0], p10[sx], x.t);
    const float c01 = lerp(p01[0], p01[sx], x.t);
    const float c11 = lerp(p11[0], p11[sx], x.t);
    return lerp(lerp(c00, c10, y.t), lerp(c01, c11, y.t), z.t);
}

// Velocity at sample (i, j, k) of a field laid out as component kAxis (-1: cell centred), without
// the general sampler: at a cell centre each component is the mean of 2 faces, at a face its own
// component is stored there and the other two are the mean of 4 faces (indices clamped as the
// sampler would).
// Face sample (i, j, k) of component kAxis of a dense velocity.
template <int kAxis>
STOKE_INTERP_INLINE float faceSample(const VelocityLattice& vel, int i, int j, int k)
{
    const Lattice& c = kAxis == 0 ? vel.u : (kAxis == 1 ? vel.v : vel.w);
    return c.data[stoke_face_index(kAxis, i, j, k, vel.v.nx, vel.u.ny)];
}

template <int kAxis>
STOKE_INTERP_INLINE void velocityAtSample(const VelocityLattice& vel, int i, int j, int k, float* ux, float* uy,
                                          float* uz)
{
    const int nx = vel.v.nx, ny = vel.u.ny, nz = vel.u.nz;
    auto u = [&](int a, int b, int c) { return faceSample<0>(vel, a, b, c); };
    auto v = [&](int a, int b, int c) { return faceSample<1>(vel, a, b, c); };
    auto w = [&](int a, int b, int c) { return faceSample<2>(vel, a, b, c); };
    auto mean4 = [](float a, float b, float c, float d) { return lerp(lerp(a, b, 0.5f), lerp(c, d, 0.5f), 0.5f); };
    if constexpr (kAxis < 0) {
        *ux = lerp(u(i, j, k), u(i + 1, j, k), 0.5f);
        *uy = lerp(v(i, j, k), v(i, j + 1, k), 0.5f);
        *uz = lerp(w(i, j, k), w(i, j, k + 1), 0.5f);
    } else if constexpr (kAxis == 0) {
        const int im = std::max(i - 1, 0), ip = std::min(i, nx - 1);
        *ux = u(i, j, k);
        *uy = mean4(v(im, j, k), v(ip, j, k), v(im, j + 1, k), v(ip, j + 1, k));
        *uz = mean4(w(im, j, k), w(ip, j, k), w(im, j, k + 1), w(ip, j, k + 1));
    } else if constexpr (kAxis == 1) {
        const int jm = std::max(j - 1, 0), jp = std::min(j, ny - 1);
        *ux = mean4(u(i, jm, k), u(i + 1, jm, k), u(i, jp, k), u(i + 1, jp, k));
        *uy = v(i, j, k);
        *uz = mean4(w(i, jm, k), w(i, jm, k + 1), w(i, jp, k), w(i, jp, k + 1));
    } else {
        const int km = std::max(k - 1, 0), kp = std::min(k, nz - 1);
        *ux = mean4(u(i, j, km), u(i + 1, j, km), u(i, j, kp), u(i + 1, j, kp));
        *uy = mean4(v(i, j, km), v(i, j + 1, km), v(i, j, kp), v(i, j + 1, kp));
        *uz = w(i, j, k);
    }
}

// The RK2 departure point of sample (i, j, k) of a field laid out as component kAxis, in that
// field's own sample-index space, after travelling s = dt / dx cells per (m/s) of velocity: the
// velocity at the sample carries it half way back, the velocity there the whole way. halfS must be
// 0.5f * s (passed in so that the sweeps compute it once).
template <int kAxis, bool kUnitX = false>
STOKE_INTERP_INLINE void departureAt(const VelocityLattice& vel, float s, float halfS, int i, int j, int k, float* gx,
                                     float* gy, float* gz)
{
    // A face sample sits half a cell below its index along its axis, in cell-index space.
    const float qx = float(i) + (kAxis == 0 ? -0.5f : 0.f);
    const float qy = float(j) + (kAxis == 1 ? -0.5f : 0.f);
    const float qz = float(k) + (kAxis == 2 ? -0.5f : 0.f);
    float ux, uy, uz;
    velocityAtSample<kAxis>(vel, i, j, k, &ux, &uy, &uz);
    float mx, my, mz;
    velocityAtCellIndex<kUnitX>(vel, qx - halfS * ux, qy - halfS * uy, qz - halfS * uz, &mx, &my, &mz);
    // The departure point shifted back by the face offset: the field's index space.
    *gx = float(i) - s * mx;
    *gy = float(j) - s * my;
    *gz = float(k) - s * mz;
}

}  // namespace interp
}  // namespace stoke
