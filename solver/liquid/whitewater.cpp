// Spray, foam and bubbles on the liquid's grid (see whitewater.h).
#include "solver/liquid/whitewater.h"

#include <algorithm>
#include <cmath>
#include <istream>
#include <ostream>

#include "kernels/random.h"
#include "solver/core/boundary.h"
#include "solver/core/errors.h"
#include "solver/core/parallel.h"
#include "solver/io/frame_fields.h"
#include "solver/liquid/flip_transfer.h"
#include "solver/liquid/liquid_particles.h"
#include "solver/sim/collider.h"

namespace stoke {
namespace {

// The salt of substep `step`'s random numbers (cell c draws salt + 4 m .. for its particle m).
uint32_t whitewaterSalt(uint64_t step) { return uint32_t(step * 7907u + 12345u); }

float clampPotential(float value, const PotentialClamp& c)
{
    return (std::min(value, c.max) - std::min(value, c.min)) / (c.max - c.min);
}

// The level set's trilinear value at cell-index coordinates (cell centres at integers), clamped.
float samplePhi(const Array3f& phi, const Vec3& q)
{
    float t[3];
    int i0[3], i1[3];
    const int n[3] = {phi.nx(), phi.ny(), phi.nz()};
    for (int a = 0; a < 3; ++a) {
        const float g = std::min(std::max(q[a], 0.f), float(n[a] - 1));
        i0[a] = std::min(int(g), std::max(n[a] - 2, 0));
        i1[a] = std::min(i0[a] + 1, n[a] - 1);
        t[a] = g - float(i0[a]);
    }
    auto at = [&](int x, int y, int z) { return phi(x ? i1[0] : i0[0], y ? i1[1] : i0[1], z ? i1[2] : i0[2]); };
    const float c00 = at(0, 0, 0) + t[0] * (at(1, 0, 0) - at(0, 0, 0));
    const float c10 = at(0, 1, 0) + t[0] * (at(1, 1, 0) - at(0, 1, 0));
    const float c01 = at(0, 0, 1) + t[0] * (at(1, 0, 1) - at(0, 0, 1));
    const float c11 = at(0, 1, 1) + t[0] * (at(1, 1, 1) - at(0, 1, 1));
    const float c0 = c00 + t[1] * (c10 - c00), c1 = c01 + t[1] * (c11 - c01);
    return c0 + t[2] * (c1 - c0);
}

Vec3 cellVelocity(const MacVelocity& vel, int i, int j, int k)
{
    return Vec3(0.5f * (vel.u(i, j, k) + vel.u(i + 1, j, k)), 0.5f * (vel.v(i, j, k) + vel.v(i, j + 1, k)),
                0.5f * (vel.w(i, j, k) + vel.w(i, j, k + 1)));
}

Vec3 unit(const Vec3& v)
{
    const float l = length(v);
    return l > 0.f ? v / l : Vec3();
}

}  // namespace

Whitewater::Whitewater(const WhitewaterSettings& settings) : mSettings(settings) {}

std::array<size_t, 3> Whitewater::counts() const
{
    std::array<size_t, 3> c{0, 0, 0};
    for (uint32_t k : mParticles.kind) ++c[std::min<size_t>(k, 2)];
    return c;
}

void Whitewater::step(const GridSpec& g, const FlagGrid& flags, const MacVelocity& vel, const Array3f& phi,
                      const Vec3& gravity, const DomainBoundary& boundary,
                      const std::vector<std::unique_ptr<Collider>>& colliders, float dt, uint64_t stepIndex)
{
    const WhitewaterSettings& s = mSettings;
    const int nx = g.nx, ny = g.ny, nz = g.nz;
    auto liquid = [&](int i, int j, int k) {
        if (i < 0 || j < 0 || k < 0 || i >= nx || j >= ny || k >= nz) return false;
        const uint8_t f = flags(i, j, k);
        return isFluid(f) && !isSolid(f);
    };
    auto air = [&](int i, int j, int k) {
        if (i < 0 || j < 0 || k < 0 || i >= nx || j >= ny || k >= nz) return false;
        const uint8_t f = flags(i, j, k);
        return !isFluid(f) && !isSolid(f);
    };
    auto surfaceCell = [&](int i, int j, int k) {
        return liquid(i, j, k) && (air(i - 1, j, k) || air(i + 1, j, k) || air(i, j - 1, k) || air(i, j + 1, k) ||
                                   air(i, j, k - 1) || air(i, j, k + 1));
    };
    auto normal = [&](int i, int j, int k) {
        auto p = [&](int a, int b, int c) {
            return phi(std::min(std::max(a, 0), nx - 1), std::min(std::max(b, 0), ny - 1),
                       std::min(std::max(c, 0), nz - 1));
        };
        return unit(Vec3(p(i + 1, j, k) - p(i - 1, j, k), p(i, j + 1, k) - p(i, j - 1, k),
                         p(i, j, k + 1) - p(i, j, k - 1)));
    };

    // 1. How many each liquid cell makes.
    const uint32_t salt = whitewaterSalt(stepIndex);
    std::vector<uint32_t> make(g.cellCount(), 0);
    parallelFor(nz, [&](int k) {
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                if (!liquid(i, j, k)) continue;
                const Vec3 u = cellVelocity(vel, i, j, k);
                const float kinetic = clampPotential(0.5f * dot(u, u), s.kinetic);
                if (!(kinetic > 0.f)) continue;
                float trapped = 0.f;
                const int off[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
                for (const auto& o : off) {
                    if (!liquid(i + o[0], j + o[1], k + o[2])) continue;
                    const Vec3 du = u - cellVelocity(vel, i + o[0], j + o[1], k + o[2]);
                    // x_c - x_n is minus the offset: rushing together is du along -offset.
                    const Vec3 dx(-float(o[0]), -float(o[1]), -float(o[2]));
                    trapped += length(du) * (1.f - dot(unit(du), dx));
                }
                float crest = 0.f;
                if (surfaceCell(i, j, k)) {
                    const Vec3 n = normal(i, j, k);
                    if (dot(unit(u), n) >= 0.6f) {
                        for (int c = -1; c <= 1; ++c)
                            for (int b = -1; b <= 1; ++b)
                                for (int a = -1; a <= 1; ++a) {
                                    if ((a | b | c) == 0 || !surfaceCell(i + a, j + b, k + c)) continue;
                                    if (dot(Vec3(float(a), float(b), float(c)), n) >= 0.f) continue;
                                    crest += 1.f - dot(n, normal(i + a, j + b, k + c));
                                }
                    }
                }
                const float mean = kinetic *
                                   (s.trappedAirRate * clampPotential(trapped, s.trappedAir) +
                                    s.waveCrestRate * clampPotential(crest, s.waveCrest)) *
                                   dt;
                const size_t cell = flags.index(i, j, k);
                const float whole = std::floor(mean);
                const float draw = stoke_uniform(uint32_t(cell), salt, s.seed);
                make[cell] = uint32_t(whole) + (draw < mean - whole ? 1u : 0u);
            }
    });

    // 2. Made in cell order, up to the cap.
    const size_t before = mParticles.size();
    std::vector<size_t> first(g.cellCount());
    size_t total = before;
    for (size_t c = 0; c < g.cellCount(); ++c) {
        first[c] = total;
        const size_t room = s.maxParticles > total ? s.maxParticles - total : 0;
        const size_t take = std::min<size_t>(make[c], room);
        mDropped += make[c] - take;
        make[c] = uint32_t(take);
        total += take;
    }
    WhitewaterParticles& w = mParticles;
    for (std::vector<float>* a : w.floatArrays()) a->resize(total, 0.f);
    w.kind.resize(total, uint32_t(WhitewaterKind::Foam));
    parallelFor(nz, [&](int k) {
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const size_t cell = flags.index(i, j, k);
                for (uint32_t m = 0; m < make[cell]; ++m) {
                    const uint32_t r = salt + 1u + 4u * m;
                    const Vec3 x = g.origin + Vec3(float(i) + stoke_uniform(uint32_t(cell), r, s.seed),
                                                   float(j) + stoke_uniform(uint32_t(cell), r + 1u, s.seed),
                                                   float(k) + stoke_uniform(uint32_t(cell), r + 2u, s.seed)) *
                                                  g.dx;
                    const Vec3 u = sampleMac(g, vel, x);
                    const size_t n = first[cell] + m;
                    w.px[n] = x.x;
                    w.py[n] = x.y;
                    w.pz[n] = x.z;
                    w.vx[n] = u.x;
                    w.vy[n] = u.y;
                    w.vz[n] = u.z;
                }
            }
    });

    // 3. Classified and moved; the dead flagged.
    const Vec3 lo = g.origin, hi = g.maxCorner();
    const float eps = 1e-3f * g.dx, half = 0.5f * g.dx;
    const float bubbleKeep = std::exp(-s.bubbleDrag * dt), sprayKeep = std::exp(-s.sprayDrag * dt);
    std::vector<uint8_t> dead(total, 0);
    parallelForChunks(total, kParticleChunk, [&](size_t b, size_t e) {
        for (size_t n = b; n < e; ++n) {
            Vec3 x(w.px[n], w.py[n], w.pz[n]), v(w.vx[n], w.vy[n], w.vz[n]);
            const float d = samplePhi(phi, g.worldToCellIndex(x));
            const WhitewaterKind kind =
                d > half ? WhitewaterKind::Spray : (d < -half ? WhitewaterKind::Bubble : WhitewaterKind::Foam);
            if (kind == WhitewaterKind::Spray) {
                v = (v + gravity * dt) * sprayKeep;
            } else if (kind == WhitewaterKind::Foam) {
                v = sampleMac(g, vel, x);
                w.foamTime[n] += dt;
            } else {
                const Vec3 u = sampleMac(g, vel, x);
                v = v - gravity * (s.bubbleBuoyancy * dt);
                v = u + (v - u) * bubbleKeep;
            }
            x = x + v * dt;
            w.age[n] += dt;
            bool gone = kind == WhitewaterKind::Foam && w.foamTime[n] > s.foamLifetime;
            for (int a = 0; a < 3; ++a) {
                const bool below = x[a] < lo[a] + eps, above = x[a] > hi[a] - eps;
                if (!below && !above) continue;
                if (boundary.face(a, above).type == BoundaryType::Open) gone = true;
                x[a] = below ? lo[a] + eps : hi[a] - eps;
                v[a] = 0.f;
            }
            for (const auto& col : colliders) gone = gone || col->signedDistance(x) < 0.f;
            w.px[n] = x.x;
            w.py[n] = x.y;
            w.pz[n] = x.z;
            w.vx[n] = v.x;
            w.vy[n] = v.y;
            w.vz[n] = v.z;
            w.kind[n] = uint32_t(kind);
            dead[n] = gone ? 1 : 0;
        }
    });

    // 4. The dead removed, the order kept.
    size_t kept = 0;
    for (size_t n = 0; n < total; ++n) {
        if (dead[n]) continue;
        if (kept != n) {
            for (std::vector<float>* a : w.floatArrays()) (*a)[kept] = (*a)[n];
            w.kind[kept] = w.kind[n];
        }
        ++kept;
    }
    for (std::vector<float>* a : w.floatArrays()) a->resize(kept);
    w.kind.resize(kept);
}

PointsField Whitewater::pointsField() const
{
    const WhitewaterParticles& w = mParticles;
    PointsField f;
    f.name = "whitewater";
    f.count = w.size();
    f.px = w.px.data();
    f.py = w.py.data();
    f.pz = w.pz.data();
    f.vec3Attributes.push_back({"v", {w.vx.data(), w.vy.data(), w.vz.data()}});
    f.floatAttributes.push_back({"age", w.age.data()});
    f.uintAttributes.push_back({"kind", w.kind.data()});
    return f;
}

void Whitewater::write(std::ostream& os) const
{
    const WhitewaterParticles& w = mParticles;
    const uint64_t n = w.size();
    os.write(reinterpret_cast<const char*>(&n), sizeof n);
    os.write(reinterpret_cast<const char*>(&mDropped), sizeof mDropped);
    for (const std::vector<float>* a : w.floatArrays())
        os.write(reinterpret_cast<const char*>(a->data()), std::streamsize(n * sizeof(float)));
    os.write(reinterpret_cast<const char*>(w.kind.data()), std::streamsize(n * sizeof(uint32_t)));
}

void Whitewater::read(std::istream& is, const std::string& path)
{
    WhitewaterParticles& w = mParticles;
    uint64_t n = 0;
    is.read(reinterpret_cast<char*>(&n), sizeof n);
    is.read(reinterpret_cast<char*>(&mDropped), sizeof mDropped);
    if (!is || n > uint64_t(mSettings.maxParticles))
        throw IoError(path + ": checkpoint is truncated or damaged (whitewater particles)");
    for (std::vector<float>* a : w.floatArrays()) {
        a->resize(size_t(n));
        is.read(reinterpret_cast<char*>(a->data()), std::streamsize(n * sizeof(float)));
    }
    w.kind.resize(size_t(n));
    is.read(reinterpret_cast<char*>(w.kind.data()), std::streamsize(n * sizeof(uint32_t)));
    if (!is) throw IoError(path + ": checkpoint is truncated (whitewater particles)");
}

}  // namespace stoke
