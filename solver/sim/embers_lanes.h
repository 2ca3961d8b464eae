// The ember step (see embers.cpp) for one particle (float) or for STOKE_EMBERS_LANES consecutive
// particles (GCC vector extensions): the fluid velocity sampled trilinearly on its MAC faces, the
// RK2/RK3 stages, the cooling, and the survival test. Every lane performs exactly the scalar
// code's IEEE operations in the same order (no FMA contraction in ISO C++ mode, and none in the
// instruction sets this is compiled for; the same clamps, std::min's operand order, a true
// division by dx), so which path a particle takes never shows in its bits.
//
// embers.cpp includes this file once per instruction set, each time inside a namespace of its own
// and, for AVX2, under `#pragma GCC target("avx2")` (as advection.cpp does with interp_simd.h), so
// it has no include guard and includes nothing itself: the includer provides <immintrin.h>,
// <cstring>, <algorithm>, STOKE_EMBERS_INLINE, Lattice, LatticeAxis, Bracket, bracket(), trilinear(),
// VelocitySampler (the dense arrays' sampler), StokeEmberSubstep and ParticleSoA. The vector path
// needs lattices with nx >= 2 (a bracket's two x samples load as one 64-bit pair) and fewer than
// 2^31 samples (32-bit lane indices). Other samplers (the tiles') run their scalar sampling lane by
// lane inside the vector step.

#ifndef STOKE_EMBERS_LANES
#error "embers_lanes.h is included by embers.cpp once per instruction set (STOKE_EMBERS_LANES)"
#endif

typedef float VecF __attribute__((vector_size(4 * STOKE_EMBERS_LANES)));
typedef int VecI __attribute__((vector_size(4 * STOKE_EMBERS_LANES)));
constexpr int kLanes = STOKE_EMBERS_LANES;

// ---- lane-type primitives (a tag pointer picks the lane type) -------------------------------------

STOKE_EMBERS_INLINE float load(const float* p, float*) { return *p; }
STOKE_EMBERS_INLINE void store(float* p, float a) { *p = a; }
STOKE_EMBERS_INLINE float splat(float a, float*) { return a; }

STOKE_EMBERS_INLINE VecF load(const float* p, VecF*)
{
    VecF r;
    std::memcpy(&r, p, sizeof r);
    return r;
}
STOKE_EMBERS_INLINE void store(float* p, VecF a) { std::memcpy(p, &a, sizeof a); }
// (VecF{} + a would cost an add: 0 + a is not a for a = -0.)
STOKE_EMBERS_INLINE VecF splat(float a, VecF*)
{
    VecF r;
    for (int l = 0; l < kLanes; ++l) r[l] = a;
    return r;
}
STOKE_EMBERS_INLINE VecI splatI(int a)
{
    VecI r;
    for (int l = 0; l < kLanes; ++l) r[l] = a;
    return r;
}

// ---- the vector sampler -------------------------------------------------------------------------------

struct AxisV {
    VecF last, lastLower;
};

struct BracketV {
    VecI i;
    VecF t;
};

// bracket() lane by lane: g > 0 ? g : 0 (NaN -> 0), std::min(g, last), std::min(g, lastLower).
STOKE_EMBERS_INLINE BracketV bracketV(const AxisV& a, VecF g)
{
    const VecF zero = {};
    g = g > zero ? g : zero;
    g = a.last < g ? a.last : g;
    const VecI i = __builtin_convertvector(a.lastLower < g ? a.lastLower : g, VecI);
    return {i, g - __builtin_convertvector(i, VecF)};
}

struct LatticeV {
    const float* data;
    AxisV x, y, z;
    VecI strideY, strideZ;
    size_t yStep, zStep;  // as Lattice: 0 where the axis has one sample

    explicit LatticeV(const Lattice& f)
        : data(f.data), strideY(splatI(int(f.strideY))), strideZ(splatI(int(f.strideZ))),
          yStep(f.y.step), zStep(f.z.step)
    {
        VecF* tag = nullptr;
        x = {splat(f.x.last, tag), splat(f.x.lastLower, tag)};
        y = {splat(f.y.last, tag), splat(f.y.lastLower, tag)};
        z = {splat(f.z.last, tag), splat(f.z.lastLower, tag)};
    }
};

#if defined(__SSE2__)
STOKE_EMBERS_INLINE __m128 loadPair2(const float* p, const float* q)
{
    return _mm_loadh_pi(_mm_loadl_pi(_mm_setzero_ps(), reinterpret_cast<const __m64*>(p)),
                        reinterpret_cast<const __m64*>(q));
}

#endif

// The x-pairs (p[0], p[1]) at base + idx[l] of every lane as (lower, upper) vectors: 64-bit loads
// and one even/odd shuffle.
STOKE_EMBERS_INLINE void loadPairs(const float* base, const int* idx, VecF* lower, VecF* upper)
{
#if !defined(__SSE2__)
    for (int l = 0; l < kLanes; ++l) {
        (*lower)[l] = base[idx[l]];
        (*upper)[l] = base[idx[l] + 1];
    }
#elif STOKE_EMBERS_LANES == 4
    const __m128 a = loadPair2(base + idx[0], base + idx[1]);
    const __m128 b = loadPair2(base + idx[2], base + idx[3]);
    *lower = VecF(_mm_shuffle_ps(a, b, _MM_SHUFFLE(2, 0, 2, 0)));
    *upper = VecF(_mm_shuffle_ps(a, b, _MM_SHUFFLE(3, 1, 3, 1)));
#elif STOKE_EMBERS_LANES == 8
    const __m256 a = _mm256_set_m128(loadPair2(base + idx[4], base + idx[5]),
                                     loadPair2(base + idx[0], base + idx[1]));
    const __m256 b = _mm256_set_m128(loadPair2(base + idx[6], base + idx[7]),
                                     loadPair2(base + idx[2], base + idx[3]));
    *lower = VecF(_mm256_shuffle_ps(a, b, _MM_SHUFFLE(2, 0, 2, 0)));
    *upper = VecF(_mm256_shuffle_ps(a, b, _MM_SHUFFLE(3, 1, 3, 1)));
#else
#error "STOKE_EMBERS_LANES must be 4 or 8"
#endif
}

STOKE_EMBERS_INLINE VecF lerp(VecF a, VecF b, VecF t) { return a + t * (b - a); }

// trilinear() lane by lane.
STOKE_EMBERS_INLINE VecF trilinearV(const LatticeV& f, const BracketV& x, const BracketV& y,
                                    const BracketV& z)
{
    alignas(32) int idx[kLanes];
    const VecI at = x.i + y.i * f.strideY + z.i * f.strideZ;
    std::memcpy(idx, &at, sizeof at);
    const float* p00 = f.data;
    VecF s0, s1, s2, s3, s4, s5, s6, s7;
    loadPairs(p00, idx, &s0, &s1);
    loadPairs(p00 + f.yStep, idx, &s2, &s3);
    loadPairs(p00 + f.zStep, idx, &s4, &s5);
    loadPairs(p00 + f.zStep + f.yStep, idx, &s6, &s7);
    const VecF c00 = lerp(s0, s1, x.t);
    const VecF c10 = lerp(s2, s3, x.t);
    const VecF c01 = lerp(s4, s5, x.t);
    const VecF c11 = lerp(s6, s7, x.t);
    return lerp(lerp(c00, c10, y.t), lerp(c01, c11, y.t), z.t);
}

// VelocitySampler for kLanes particles.
struct VelocitySamplerV {
    const VelocitySampler& scalar;  // the one-particle path of the same field
    LatticeV u, v, w;
    VecF ox, oy, oz, dx, half;

    explicit VelocitySamplerV(const VelocitySampler& s)
        : scalar(s), u(s.u), v(s.v), w(s.w)
    {
        VecF* tag = nullptr;
        ox = splat(s.ox, tag);
        oy = splat(s.oy, tag);
        oz = splat(s.oz, tag);
        dx = splat(s.dx, tag);
        half = splat(0.5f, tag);
    }
    STOKE_EMBERS_INLINE void operator()(float x, float y, float z, float* ux, float* uy,
                                        float* uz) const
    {
        scalar(x, y, z, ux, uy, uz);
    }
    STOKE_EMBERS_INLINE void operator()(VecF x, VecF y, VecF z, VecF* ux, VecF* uy,
                                        VecF* uz) const
    {
        const VecF qx = (x - ox) / dx - half, qy = (y - oy) / dx - half, qz = (z - oz) / dx - half;
        const BracketV cx = bracketV(v.x, qx), fx = bracketV(u.x, qx + half);
        const BracketV cy = bracketV(u.y, qy), fy = bracketV(v.y, qy + half);
        const BracketV cz = bracketV(u.z, qz), fz = bracketV(w.z, qz + half);
        *ux = trilinearV(u, fx, cy, cz);
        *uy = trilinearV(v, cx, fy, cz);
        *uz = trilinearV(w, cx, cy, fz);
    }
};

// Any other sampler (the tiles': their samples have no fixed strides to gather with) lane by lane,
// each lane the scalar sampler's call.
template <typename Sampler>
struct LanewiseSampler {
    const Sampler& scalar;

    explicit LanewiseSampler(const Sampler& s) : scalar(s) {}
    STOKE_EMBERS_INLINE void operator()(float x, float y, float z, float* ux, float* uy, float* uz) const
    {
        scalar(x, y, z, ux, uy, uz);
    }
    STOKE_EMBERS_INLINE void operator()(VecF x, VecF y, VecF z, VecF* ux, VecF* uy, VecF* uz) const
    {
        for (int l = 0; l < kLanes; ++l) {
            float a, b, c;
            scalar(x[l], y[l], z[l], &a, &b, &c);
            (*ux)[l] = a;
            (*uy)[l] = b;
            (*uz)[l] = c;
        }
    }
};

// The vector form of a scalar sampler.
template <typename Sampler>
struct VectorSampler {
    using Type = LanewiseSampler<Sampler>;
};
template <>
struct VectorSampler<VelocitySampler> {
    using Type = VelocitySamplerV;
};

// Vectors of particles that go through the stages together (see stepParticles): one, as measured
// on a 2-core Xeon (two or three groups of 8 lanes spill registers and ran 20-30% slower).
constexpr int kGroups = 1;

// ---- the step -----------------------------------------------------------------------------------------

template <typename T>
struct LaneConstants {
    T h, h2, h3, w1, w2, w3, drag, bx, by, bz, ambientK, decayHalf, decay34, decayFull;
    T minX, minY, minZ, maxX, maxY, maxZ, deathK;

    explicit LaneConstants(const StokeEmberSubstep& c)
    {
        T* tag = nullptr;
        h = splat(c.h, tag);
        h2 = splat(c.h2, tag);
        h3 = splat(c.h3, tag);
        w1 = splat(c.w1, tag);
        w2 = splat(c.w2, tag);
        w3 = splat(c.w3, tag);
        drag = splat(c.drag, tag);
        bx = splat(c.bx, tag);
        by = splat(c.by, tag);
        bz = splat(c.bz, tag);
        ambientK = splat(c.ambientK, tag);
        decayHalf = splat(c.decayHalf, tag);
        decay34 = splat(c.decay34, tag);
        decayFull = splat(c.decayFull, tag);
        minX = splat(c.minX, tag);
        minY = splat(c.minY, tag);
        minZ = splat(c.minZ, tag);
        maxX = splat(c.maxX, tag);
        maxY = splat(c.maxY, tag);
        maxZ = splat(c.maxZ, tag);
        deathK = splat(c.deathK, tag);
    }
};

// The state of a particle (or of kLanes) as the integrator sees it.
template <typename T>
struct State {
    T x, y, z;     // m
    T sx, sy, sz;  // slip, m/s
};

// d/dt of the state at a point whose fluid velocity is (u, v, w) and excess temperature dT.
template <typename T>
STOKE_EMBERS_INLINE State<T> rate(const LaneConstants<T>& c, const State<T>& s, T u, T v, T w,
                                  T dT)
{
    return {u + s.sx, v + s.sy, w + s.sz, c.bx * dT - c.drag * s.sx, c.by * dT - c.drag * s.sy,
            c.bz * dT - c.drag * s.sz};
}

// a + h k, component by component.
template <typename T>
STOKE_EMBERS_INLINE State<T> stage(const State<T>& a, T h, const State<T>& k)
{
    return {a.x + h * k.x, a.y + h * k.y, a.z + h * k.z,
            a.sx + h * k.sx, a.sy + h * k.sy, a.sz + h * k.sz};
}

// Survival after the step, as conjunctions of ordered comparisons so that a NaN anywhere kills:
// inside the domain box, not colder than deathK, not older than the lifetime.
STOKE_EMBERS_INLINE int keepCount(const LaneConstants<float>& c, const State<float>& s, float tk,
                                  float age, float life, uint8_t* alive)
{
    const bool keep = s.x >= c.minX && s.x <= c.maxX && s.y >= c.minY && s.y <= c.maxY &&
                      s.z >= c.minZ && s.z <= c.maxZ && tk >= c.deathK && age <= life;
    *alive = keep ? 1 : 0;
    return keep ? 1 : 0;
}

STOKE_EMBERS_INLINE int keepCount(const LaneConstants<VecF>& c, const State<VecF>& s, VecF tk,
                                  VecF age, VecF life, uint8_t* alive)
{
    const VecI keep = (s.x >= c.minX) & (s.x <= c.maxX) & (s.y >= c.minY) & (s.y <= c.maxY) &
                      (s.z >= c.minZ) & (s.z <= c.maxZ) & (tk >= c.deathK) & (age <= life);
    int count = 0;
    for (int l = 0; l < kLanes; ++l) {
        alive[l] = keep[l] ? 1 : 0;
        count += keep[l] ? 1 : 0;
    }
    return count;
}

// One substep of kGroups groups of particles from index n on (a group is one particle for
// T = float, kLanes for T = VecF); marks them in alive and returns how many survive. The groups go
// through each stage together: one group's stages form a long chain of dependent latencies (each
// sample waits for the position the previous one gave), so independent groups side by side let
// the core overlap them.
template <ParticleIntegrator kScheme, int kGroups, typename T, typename Sampler>
STOKE_EMBERS_INLINE int stepParticles(ParticleSoA& p, size_t n, uint8_t* alive,
                                      const Sampler& sample, const LaneConstants<T>& c)
{
    constexpr size_t kWidth = sizeof(T) / sizeof(float);
    T* tag = nullptr;
    State<T> s0[kGroups], k1[kGroups], s1[kGroups];
    T dT0[kGroups], u[kGroups], v[kGroups], w[kGroups];
    for (int g = 0; g < kGroups; ++g) {
        const size_t m = n + size_t(g) * kWidth;
        s0[g].x = load(&p.px[m], tag);
        s0[g].y = load(&p.py[m], tag);
        s0[g].z = load(&p.pz[m], tag);
        dT0[g] = load(&p.temperatureK[m], tag) - c.ambientK;
        sample(s0[g].x, s0[g].y, s0[g].z, &u[g], &v[g], &w[g]);
    }
    for (int g = 0; g < kGroups; ++g) {
        const size_t m = n + size_t(g) * kWidth;
        // The slip in this substep's fluid (the stored v is the full velocity).
        s0[g].sx = load(&p.vx[m], tag) - u[g];
        s0[g].sy = load(&p.vy[m], tag) - v[g];
        s0[g].sz = load(&p.vz[m], tag) - w[g];
        k1[g] = rate(c, s0[g], u[g], v[g], w[g], dT0[g]);
    }
    if constexpr (kScheme == ParticleIntegrator::Rk2) {
        // Midpoint: y' = y + h f(t + h/2, y + h/2 f(t, y)).
        State<T> mid[kGroups];
        for (int g = 0; g < kGroups; ++g) {
            mid[g] = stage(s0[g], c.h2, k1[g]);
            sample(mid[g].x, mid[g].y, mid[g].z, &u[g], &v[g], &w[g]);
        }
        for (int g = 0; g < kGroups; ++g)
            s1[g] = stage(s0[g], c.h, rate(c, mid[g], u[g], v[g], w[g], dT0[g] * c.decayHalf));
    } else {
        // Ralston's RK3: stages at h/2 and 3h/4, weights 2/9, 3/9, 4/9.
        State<T> a[kGroups], k2[kGroups];
        for (int g = 0; g < kGroups; ++g) {
            a[g] = stage(s0[g], c.h2, k1[g]);
            sample(a[g].x, a[g].y, a[g].z, &u[g], &v[g], &w[g]);
        }
        for (int g = 0; g < kGroups; ++g) {
            k2[g] = rate(c, a[g], u[g], v[g], w[g], dT0[g] * c.decayHalf);
            a[g] = stage(s0[g], c.h3, k2[g]);
            sample(a[g].x, a[g].y, a[g].z, &u[g], &v[g], &w[g]);
        }
        for (int g = 0; g < kGroups; ++g) {
            const State<T> k3 = rate(c, a[g], u[g], v[g], w[g], dT0[g] * c.decay34);
            const State<T>& q = s0[g];
            const State<T>& r1 = k1[g];
            const State<T>& r2 = k2[g];
            s1[g] = {q.x + (c.w1 * r1.x + c.w2 * r2.x + c.w3 * k3.x),
                     q.y + (c.w1 * r1.y + c.w2 * r2.y + c.w3 * k3.y),
                     q.z + (c.w1 * r1.z + c.w2 * r2.z + c.w3 * k3.z),
                     q.sx + (c.w1 * r1.sx + c.w2 * r2.sx + c.w3 * k3.sx),
                     q.sy + (c.w1 * r1.sy + c.w2 * r2.sy + c.w3 * k3.sy),
                     q.sz + (c.w1 * r1.sz + c.w2 * r2.sz + c.w3 * k3.sz)};
        }
    }
    // The velocity written out is the full one at the new position.
    for (int g = 0; g < kGroups; ++g) sample(s1[g].x, s1[g].y, s1[g].z, &u[g], &v[g], &w[g]);
    int kept = 0;
    for (int g = 0; g < kGroups; ++g) {
        const size_t m = n + size_t(g) * kWidth;
        const T tk = c.ambientK + dT0[g] * c.decayFull;
        const T age = load(&p.age[m], tag) + c.h;
        store(&p.px[m], s1[g].x);
        store(&p.py[m], s1[g].y);
        store(&p.pz[m], s1[g].z);
        store(&p.vx[m], u[g] + s1[g].sx);
        store(&p.vy[m], v[g] + s1[g].sy);
        store(&p.vz[m], w[g] + s1[g].sz);
        store(&p.temperatureK[m], tk);
        store(&p.age[m], age);
        kept += keepCount(c, s1[g], tk, age, load(&p.lifetime[m], tag), alive + m);
    }
    return kept;
}

// One substep of particles [begin, end), kLanes at a time where `vector`, the rest one by one;
// marks the survivors in alive and returns their count.
template <ParticleIntegrator kScheme, typename Sampler>
size_t advanceRange(ParticleSoA& p, uint8_t* alive, size_t begin, size_t end, const Sampler& sample,
                    const StokeEmberSubstep& c, bool vector)
{
    size_t n = begin, survivors = 0;
    if (vector && end - begin >= size_t(kLanes)) {
        const typename VectorSampler<Sampler>::Type sampleV(sample);
        const LaneConstants<VecF> cv(c);
        for (; n + kGroups * kLanes <= end; n += kGroups * kLanes)
            survivors += size_t(stepParticles<kScheme, kGroups>(p, n, alive, sampleV, cv));
        for (; n + kLanes <= end; n += kLanes)
            survivors += size_t(stepParticles<kScheme, 1>(p, n, alive, sampleV, cv));
    }
    const LaneConstants<float> c1(c);
    for (; n < end; ++n) survivors += size_t(stepParticles<kScheme, 1>(p, n, alive, sample, c1));
    return survivors;
}
