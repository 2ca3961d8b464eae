// Vector twins of the samplers in interp_trilinear.h (Stam 1999, sec. 3.2) and the row kernels of
// advection built on them (RK2 departure points, trilinear sampling of several fields with shared
// weights, MacCormack's limited correction, Selle et al. 2008), for STOKE_SIMD_LANES consecutive
// samples along x, written once in GCC vector extensions. Each lane performs exactly the scalar
// code's IEEE operations in the same order (no FMA, same clamps, std::min's and std::max's operand
// order), so every lane count gives the scalar bits and the paths may be mixed within a row.
//
// advection.cpp includes this file once per instruction set, each time inside a namespace of its
// own and, for AVX2, under `#pragma GCC target("avx2")` (the per-target re-inclusion of Google
// Highway's foreach_target.h), so it has no include guard and includes nothing itself: the
// includer provides <immintrin.h>, <algorithm>, <cstring>, interp_trilinear.h and `Kernels`.
// Requires lattices with nx >= 2 (a bracket's two x samples load as one 64-bit pair) and fewer
// than 2^31 samples (32-bit lane indices).

#ifndef STOKE_SIMD_LANES
#error "interp_simd.h is included by advection.cpp once per instruction set (STOKE_SIMD_LANES)"
#endif

typedef float VecF __attribute__((vector_size(4 * STOKE_SIMD_LANES)));
typedef int VecI __attribute__((vector_size(4 * STOKE_SIMD_LANES)));
constexpr int kLanes = STOKE_SIMD_LANES;

using interp::Axis;
using interp::Bracket;
using interp::Lattice;
using interp::RingLattice;
using interp::VelocityLattice;

// (VecF{} + v would cost an add: 0 + v is not v for v = -0.)
STOKE_INTERP_INLINE VecF splat(float v)
{
    VecF r;
    for (int l = 0; l < kLanes; ++l) r[l] = v;
    return r;
}

STOKE_INTERP_INLINE VecI splatI(int v)
{
    VecI r;
    for (int l = 0; l < kLanes; ++l) r[l] = v;
    return r;
}

STOKE_INTERP_INLINE VecF loadV(const float* p)
{
    VecF r;
    std::memcpy(&r, p, sizeof r);
    return r;
}

STOKE_INTERP_INLINE void storeV(float* p, VecF v)
{
    std::memcpy(p, &v, sizeof v);
}

// 0, 1, ..., kLanes - 1.
STOKE_INTERP_INLINE VecF laneOffsets()
{
    VecF r = {};
    for (int l = 0; l < kLanes; ++l) r[l] = float(l);
    return r;
}

STOKE_INTERP_INLINE VecF lerpV(VecF a, VecF b, VecF t)
{
    return a + t * (b - a);
}

STOKE_INTERP_INLINE VecF minV(VecF a, VecF b)
{
    return b < a ? b : a;  // std::min(a, b)
}

STOKE_INTERP_INLINE VecF maxV(VecF a, VecF b)
{
    return a < b ? b : a;  // std::max(a, b)
}

struct BracketV {
    VecI i;
    VecF t;
};

// An Axis's clamp bounds as vectors, made once per row rather than per sample.
struct AxisV {
    VecF last, lastLower;
    explicit AxisV(const Axis& a) : last(splat(float(a.last))), lastLower(splat(float(a.lastLower)))
    {
    }
};

STOKE_INTERP_INLINE BracketV bracketV(const AxisV& a, VecF g)
{
    const VecF zero = {};
    g = g > zero ? g : zero;  // NaN -> 0, as the scalar code
    g = minV(g, a.last);
    const VecI i = __builtin_convertvector(minV(g, a.lastLower), VecI);
    return {i, g - __builtin_convertvector(i, VecF)};
}

// A lattice's bounds and strides as vectors.
struct LatticeV {
    AxisV x, y, z;
    VecI yStride, zStride;
    explicit LatticeV(const Lattice& f)
        : x(f.x), y(f.y), z(f.z), yStride(splatI(int(f.y.stride))), zStride(splatI(int(f.z.stride)))
    {
    }
};

// The x-pairs (p[0], p[1]) at p = base + idx[l] of every lane, split into (lower, upper) vectors:
// 64-bit loads and one even/odd shuffle (measured faster than the AVX2 gathers on AMD Zen 4).
STOKE_INTERP_INLINE __m128 loadPair2(const float* p, const float* q)
{
    return _mm_loadh_pi(_mm_loadl_pi(_mm_setzero_ps(), reinterpret_cast<const __m64*>(p)),
                        reinterpret_cast<const __m64*>(q));
}

STOKE_INTERP_INLINE void loadPairs(const float* base, const int* idx, VecF* lower, VecF* upper)
{
#if STOKE_SIMD_LANES == 4
    const __m128 a = loadPair2(base + idx[0], base + idx[1]);
    const __m128 b = loadPair2(base + idx[2], base + idx[3]);
    *lower = VecF(_mm_shuffle_ps(a, b, _MM_SHUFFLE(2, 0, 2, 0)));
    *upper = VecF(_mm_shuffle_ps(a, b, _MM_SHUFFLE(3, 1, 3, 1)));
#elif STOKE_SIMD_LANES == 8
    const __m256 a = _mm256_set_m128(loadPair2(base + idx[4], base + idx[5]),
                                     loadPair2(base + idx[0], base + idx[1]));
    const __m256 b = _mm256_set_m128(loadPair2(base + idx[6], base + idx[7]),
                                     loadPair2(base + idx[2], base + idx[3]));
    *lower = VecF(_mm256_shuffle_ps(a, b, _MM_SHUFFLE(2, 0, 2, 0)));
    *upper = VecF(_mm256_shuffle_ps(a, b, _MM_SHUFFLE(3, 1, 3, 1)));
#else
#error "STOKE_SIMD_LANES must be 4 or 8"
#endif
}

STOKE_INTERP_INLINE void laneIndices(VecI v, int* out)
{
    std::memcpy(out, &v, sizeof v);
}

// The 8 corner samples in the scalar order (x-pairs of rows y0z0, y1z0, y0z1, y1z1). The lanes'
// offsets are shared by every field of the lattice's shape; `data` picks the field.
// `run`: the lanes' brackets are consecutive cells of one row (lane l at z0[0] + l), as they are
// wherever the flow barely changes over the vector's cells (most of a smoke domain): then a row's
// lower and upper samples are two plain vector loads, the same values the pairs would give.
struct CornerIndex {
    alignas(32) int z0[kLanes];
    alignas(32) int z1[kLanes];
    bool run;
};

STOKE_INTERP_INLINE VecI laneOffsetsI()
{
    VecI r = {};
    for (int l = 0; l < kLanes; ++l) r[l] = l;
    return r;
}

STOKE_INTERP_INLINE bool consecutive(VecI idx)
{
    const VecI d = (idx - laneOffsetsI()) == splatI(idx[0]);
    bool all = true;
    for (int l = 0; l < kLanes; ++l) all = all && d[l] != 0;
    return all;
}

STOKE_INTERP_INLINE void cornerIndex(const LatticeV& f, const BracketV& x, const BracketV& y,
                                     const BracketV& z, CornerIndex* c)
{
    const VecI idx = x.i + y.i * f.yStride + z.i * f.zStride;
    laneIndices(idx, c->z0);
    c->run = consecutive(idx);
}

// A row's samples at the lanes' brackets and one cell up, as (lower, upper) vectors.
STOKE_INTERP_INLINE void rowSamples(const float* row, const int* idx, bool run, VecF* lower, VecF* upper)
{
    if (run) {
        *lower = loadV(row + idx[0]);
        *upper = loadV(row + idx[0] + 1);
    } else {
        loadPairs(row, idx, lower, upper);
    }
}

STOKE_INTERP_INLINE void corners(const float* data, const Lattice& f, const CornerIndex& c,
                                 VecF s[8])
{
    const float* z1 = data + f.z.step;
    rowSamples(data, c.z0, c.run, &s[0], &s[1]);
    rowSamples(data + f.y.step, c.z0, c.run, &s[2], &s[3]);
    rowSamples(z1, c.z0, c.run, &s[4], &s[5]);
    rowSamples(z1 + f.y.step, c.z0, c.run, &s[6], &s[7]);
}

// A ring's two z rows sit at independent slots.
struct RingLatticeV {
    LatticeV shape;
    VecI slab, slotMask, zStep;
    explicit RingLatticeV(const RingLattice& f)
        : shape(f.shape), slab(splatI(int(f.slab))), slotMask(splatI(f.slotMask)),
          zStep(splatI(f.shape.z.step != 0 ? 1 : 0))
    {
    }
};

STOKE_INTERP_INLINE void cornerIndex(const RingLatticeV& f, const BracketV& x, const BracketV& y,
                                     const BracketV& z, CornerIndex* c)
{
    const VecI row = x.i + y.i * f.shape.yStride;
    const VecI i0 = row + (z.i & f.slotMask) * f.slab, i1 = row + ((z.i + f.zStep) & f.slotMask) * f.slab;
    laneIndices(i0, c->z0);
    laneIndices(i1, c->z1);
    // Consecutive in both z rows: one z (so one slot) for every lane and consecutive rows.
    c->run = consecutive(i0) && consecutive(i1);
}

STOKE_INTERP_INLINE void corners(const float* data, const RingLattice& f, const CornerIndex& c,
                                 VecF s[8])
{
    const size_t ys = f.shape.y.step;
    rowSamples(data, c.z0, c.run, &s[0], &s[1]);
    rowSamples(data + ys, c.z0, c.run, &s[2], &s[3]);
    rowSamples(data, c.z1, c.run, &s[4], &s[5]);
    rowSamples(data + ys, c.z1, c.run, &s[6], &s[7]);
}

STOKE_INTERP_INLINE VecF blend8(const VecF s[8], const BracketV& x, const BracketV& y,
                                const BracketV& z)
{
    const VecF c00 = lerpV(s[0], s[1], x.t);
    const VecF c10 = lerpV(s[2], s[3], x.t);
    const VecF c01 = lerpV(s[4], s[5], x.t);
    const VecF c11 = lerpV(s[6], s[7], x.t);
    return lerpV(lerpV(c00, c10, y.t), lerpV(c01, c11, y.t), z.t);
}

STOKE_INTERP_INLINE VecF trilinearV(const Lattice& f, const LatticeV& fv, const BracketV& x,
                                    const BracketV& y, const BracketV& z)
{
    CornerIndex c;
    cornerIndex(fv, x, y, z, &c);
    VecF s[8];
    corners(f.data, f, c, s);
    return blend8(s, x, y, z);
}

// The velocity lattices' bounds and strides as vectors.
struct VelocityLatticeV {
    LatticeV u, v, w;
    explicit VelocityLatticeV(const VelocityLattice& vel) : u(vel.u), v(vel.v), w(vel.w) { }
};

// Velocity at points q in cell-index space, each component from its own faces (the scalar
// velocityAtCellIndex, lane by lane).
STOKE_INTERP_INLINE void velocityAtCellIndexV(const VelocityLattice& vel,
                                              const VelocityLatticeV& vv, VecF qx, VecF qy,
                                              VecF qz, VecF* ux, VecF* uy, VecF* uz)
{
    const VecF half = splat(0.5f);
    const BracketV cx = bracketV(vv.v.x, qx), fx = bracketV(vv.u.x, qx + half);
    const BracketV cy = bracketV(vv.u.y, qy), fy = bracketV(vv.v.y, qy + half);
    const BracketV cz = bracketV(vv.u.z, qz), fz = bracketV(vv.w.z, qz + half);
    *ux = trilinearV(vel.u, vv.u, fx, cy, cz);
    *uy = trilinearV(vel.v, vv.v, cx, fy, cz);
    *uz = trilinearV(vel.w, vv.w, cx, cy, fz);
}

// interp::velocityAtSample for the samples i .. i + kLanes - 1 of a row; for kAxis = 0 the caller
// keeps the lanes inside 1 <= i, i + kLanes <= nx, where no index needs clamping.
template <int kAxis>
STOKE_INTERP_INLINE void velocityAtSampleV(const VelocityLattice& vel, int i, int j, int k,
                                           VecF* ux, VecF* uy, VecF* uz)
{
    const int nx = vel.v.nx, ny = vel.u.ny, nz = vel.u.nz;
    auto pu = [&](int a, int b, int c) { return vel.u.data + stoke_face_index(0, a, b, c, nx, ny); };
    auto pv = [&](int a, int b, int c) { return vel.v.data + stoke_face_index(1, a, b, c, nx, ny); };
    auto pw = [&](int a, int b, int c) { return vel.w.data + stoke_face_index(2, a, b, c, nx, ny); };
    const VecF half = splat(0.5f);
    auto mean2 = [&](const float* a, const float* b) { return lerpV(loadV(a), loadV(b), half); };
    auto mean4 = [&](const float* a, const float* b, const float* c, const float* d) {
        return lerpV(mean2(a, b), mean2(c, d), half);
    };
    if constexpr (kAxis < 0) {
        *ux = mean2(pu(i, j, k), pu(i + 1, j, k));
        *uy = mean2(pv(i, j, k), pv(i, j + 1, k));
        *uz = mean2(pw(i, j, k), pw(i, j, k + 1));
    } else if constexpr (kAxis == 0) {
        *ux = loadV(pu(i, j, k));
        *uy = mean4(pv(i - 1, j, k), pv(i, j, k), pv(i - 1, j + 1, k), pv(i, j + 1, k));
        *uz = mean4(pw(i - 1, j, k), pw(i, j, k), pw(i - 1, j, k + 1), pw(i, j, k + 1));
    } else if constexpr (kAxis == 1) {
        const int jm = std::max(j - 1, 0), jp = std::min(j, ny - 1);
        *ux = mean4(pu(i, jm, k), pu(i + 1, jm, k), pu(i, jp, k), pu(i + 1, jp, k));
        *uy = loadV(pv(i, j, k));
        *uz = mean4(pw(i, jm, k), pw(i, jm, k + 1), pw(i, jp, k), pw(i, jp, k + 1));
    } else {
        const int km = std::max(k - 1, 0), kp = std::min(k, nz - 1);
        *ux = mean4(pu(i, j, km), pu(i + 1, j, km), pu(i, j, kp), pu(i + 1, j, kp));
        *uy = mean4(pv(i, j, km), pv(i, j + 1, km), pv(i, j, kp), pv(i, j + 1, kp));
        *uz = loadV(pw(i, j, k));
    }
}

// Runs vectorAt(i) on whole vectors of [i, end) and scalarAt(i) on the rest. A span of at least
// one vector ends with a vector that overlaps the previous one: it recomputes the same bits, so
// the kernels below use it wherever their outputs do not feed their inputs.
template <bool kVector, typename Scalar, typename Vector>
STOKE_INTERP_INLINE void sweep(int i, int end, const Scalar& scalarAt, const Vector& vectorAt)
{
    if constexpr (kVector) {
        if (end - i >= kLanes) {
            for (; i + kLanes <= end; i += kLanes) vectorAt(i);
            if (i < end) vectorAt(end - kLanes);
            return;
        }
    }
    for (; i < end; ++i) scalarAt(i);
}

// Departure points (the field's own index space) of samples i0 .. i0 + n - 1 of row (j, k) of a
// field laid out as component kAxis (-1: cell centred), travelling s cells per (m/s).
template <int kAxis, bool kVector>
void departureRow(const VelocityLattice& vel, float s, int j, int k, int i0, int n, float* gx,
                  float* gy, float* gz)
{
    const float halfS = 0.5f * s;
    auto scalarAt = [&](int i) {
        const int m = i - i0;
        interp::departureAt<kAxis, kVector>(vel, s, halfS, i, j, k, gx + m, gy + m, gz + m);
    };
    const VecF sV = splat(s), halfSV = splat(halfS), lanes = laneOffsets();
    const VecF offX = splat(kAxis == 0 ? -0.5f : 0.f);
    const VecF qy0 = splat(float(j) + (kAxis == 1 ? -0.5f : 0.f));
    const VecF qz0 = splat(float(k) + (kAxis == 2 ? -0.5f : 0.f));
    const VecF fj = splat(float(j)), fk = splat(float(k));
    const VelocityLatticeV vv(vel);
    auto vectorAt = [&](int i) {
        const VecF fi = splat(float(i)) + lanes;
        VecF ux, uy, uz, mx, my, mz;
        velocityAtSampleV<kAxis>(vel, i, j, k, &ux, &uy, &uz);
        velocityAtCellIndexV(vel, vv, (fi + offX) - halfSV * ux, qy0 - halfSV * uy,
                             qz0 - halfSV * uz, &mx, &my, &mz);
        const int m = i - i0;
        storeV(gx + m, fi - sV * mx);
        storeV(gy + m, fj - sV * my);
        storeV(gz + m, fk - sV * mz);
    };
    int i = i0, end = i0 + n;
    if constexpr (kAxis == 0 && kVector) {
        // u-faces 0 and nx clamp their neighbours' indices: they take the scalar path.
        const int nx = vel.v.nx;
        if (i == 0) scalarAt(i++);
        if (end == nx + 1) scalarAt(--end);
    }
    sweep<kVector>(i, end, scalarAt, vectorAt);
}

// out[c][m] = fields[c] at departure point m, for `count` fields of one shape (brackets and
// corner offsets computed once for all).
template <bool kVector>
void sampleRow(const Lattice* fields, int count, const float* gx, const float* gy, const float* gz,
               int n, float* const* out)
{
    const Lattice& f = fields[0];
    auto scalarAt = [&](int m) {
        const Bracket x = interp::bracket(f.x, gx[m]), y = interp::bracket(f.y, gy[m]),
                      z = interp::bracket(f.z, gz[m]);
        for (int c = 0; c < count; ++c) out[c][m] = interp::trilinear<kVector>(fields[c], x, y, z);
    };
    const LatticeV fv(f);
    auto vectorAt = [&](int m) {
        const BracketV x = bracketV(fv.x, loadV(gx + m)), y = bracketV(fv.y, loadV(gy + m)),
                       z = bracketV(fv.z, loadV(gz + m));
        CornerIndex ci;
        cornerIndex(fv, x, y, z, &ci);
        for (int c = 0; c < count; ++c) {
            VecF s[8];
            corners(fields[c].data, f, ci, s);
            storeV(out[c] + m, blend8(s, x, y, z));
        }
    };
    sweep<kVector>(0, n, scalarAt, vectorAt);
}

// sampleRow plus the extrema of the 8 samples each value read (MacCormack's limiter bounds).
template <bool kVector>
void sampleMinMaxRow(const Lattice* fields, int count, const float* gx, const float* gy,
                     const float* gz, int n, float* const* out, float* const* lo, float* const* hi)
{
    const Lattice& f = fields[0];
    auto scalarAt = [&](int m) {
        const Bracket x = interp::bracket(f.x, gx[m]), y = interp::bracket(f.y, gy[m]),
                      z = interp::bracket(f.z, gz[m]);
        for (int c = 0; c < count; ++c)
            out[c][m] =
                interp::trilinearMinMax<kVector>(fields[c], x, y, z, &lo[c][m], &hi[c][m]);
    };
    const LatticeV fv(f);
    auto vectorAt = [&](int m) {
        const BracketV x = bracketV(fv.x, loadV(gx + m)), y = bracketV(fv.y, loadV(gy + m)),
                       z = bracketV(fv.z, loadV(gz + m));
        CornerIndex ci;
        cornerIndex(fv, x, y, z, &ci);
        for (int c = 0; c < count; ++c) {
            VecF s[8];
            corners(fields[c].data, f, ci, s);
            storeV(lo[c] + m, minV(minV(minV(s[0], s[1]), minV(s[2], s[3])),
                                   minV(minV(s[4], s[5]), minV(s[6], s[7]))));
            storeV(hi[c] + m, maxV(maxV(maxV(s[0], s[1]), maxV(s[2], s[3])),
                                   maxV(maxV(s[4], s[5]), maxV(s[6], s[7]))));
            storeV(out[c] + m, blend8(s, x, y, z));
        }
    };
    sweep<kVector>(0, n, scalarAt, vectorAt);
}

// sampleRow for fields kept as rings of slabs.
template <bool kVector>
void sampleRingRow(const RingLattice* fields, int count, const float* gx, const float* gy,
                   const float* gz, int n, float* const* out)
{
    const RingLattice& f = fields[0];
    auto scalarAt = [&](int m) {
        const Bracket x = interp::bracket(f.shape.x, gx[m]), y = interp::bracket(f.shape.y, gy[m]),
                      z = interp::bracket(f.shape.z, gz[m]);
        for (int c = 0; c < count; ++c) out[c][m] = interp::trilinear<kVector>(fields[c], x, y, z);
    };
    const RingLatticeV fv(f);
    auto vectorAt = [&](int m) {
        const BracketV x = bracketV(fv.shape.x, loadV(gx + m)),
                       y = bracketV(fv.shape.y, loadV(gy + m)),
                       z = bracketV(fv.shape.z, loadV(gz + m));
        CornerIndex ci;
        cornerIndex(fv, x, y, z, &ci);
        for (int c = 0; c < count; ++c) {
            VecF s[8];
            corners(fields[c].shape.data, f, ci, s);
            storeV(out[c] + m, blend8(s, x, y, z));
        }
    };
    sweep<kVector>(0, n, scalarAt, vectorAt);
}

// MacCormack's correction from the backward step, limited to the forward step's bounds: outside
// them the correction has created a new extremum, and the stable forward value is kept. `out`
// must not be any input (the overlapping last vector rereads them).
template <bool kVector>
void correctRow(const float* fwd, const float* src, const float* back, const float* lo,
                const float* hi, int n, float* out)
{
    auto scalarAt = [&](int m) { out[m] = interp::macCormack(fwd[m], src[m], back[m], lo[m], hi[m]); };
    auto vectorAt = [&](int m) {
        const VecF f = loadV(fwd + m);
        const VecF phi = f + splat(0.5f) * (loadV(src + m) - loadV(back + m));
        storeV(out + m, ((phi < loadV(lo + m)) | (phi > loadV(hi + m))) ? f : phi);
    };
    sweep<kVector>(0, n, scalarAt, vectorAt);
}

// The largest |p[m]| of n samples, or +inf where one is not finite.
template <bool kVector>
float maxAbs(const float* p, size_t n)
{
    const float kHuge = 3.402823466e+38f;
    float m = 0.f;
    bool finite = true;
    size_t i = 0;
    if constexpr (kVector) {
        VecF mv = {};
        VecI ok = splatI(-1);
        const VecI absMask = splatI(0x7fffffff);
        for (; i + kLanes <= n; i += kLanes) {
            const VecF a = VecF(VecI(loadV(p + i)) & absMask);
            mv = maxV(mv, a);
            ok &= a <= splat(kHuge);
        }
        for (int l = 0; l < kLanes; ++l) {
            m = std::max(m, mv[l]);
            finite = finite && ok[l] != 0;
        }
    }
    for (; i < n; ++i) {
        const float a = std::fabs(p[i]);
        m = std::max(m, a);
        finite = finite && a <= kHuge;
    }
    return finite ? m : __builtin_inff();
}

template <bool kVector>
Kernels makeKernels()
{
    Kernels k;
    k.departures[0] = &departureRow<-1, kVector>;
    k.departures[1] = &departureRow<0, kVector>;
    k.departures[2] = &departureRow<1, kVector>;
    k.departures[3] = &departureRow<2, kVector>;
    k.sample = &sampleRow<kVector>;
    k.sampleMinMax = &sampleMinMaxRow<kVector>;
    k.sampleRing = &sampleRingRow<kVector>;
    k.correct = &correctRow<kVector>;
    k.maxAbs = &maxAbs<kVector>;
    return k;
}
