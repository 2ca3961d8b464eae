// Advection tests: invariants (a constant field stays constant, a linear field samples exactly,
// MacCormack stays inside the source's range), accuracy (solid-body rotation, Selle et al. 2008,
// sec. 6) and the observed order of convergence under refinement at fixed CFL.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <random>

#include "solver/step/advection.h"
#include "solver/step/interp_trilinear.h"

using namespace stoke;

namespace {

const double kPi = 3.14159265358979323846;

GridSpec makeGrid(int nx, int ny, int nz, float dx, Vec3 origin = Vec3())
{
    GridSpec g;
    g.nx = nx;
    g.ny = ny;
    g.nz = nz;
    g.dx = dx;
    g.origin = origin;
    return g;
}

// Sets every face of component `axis` to f(world position of the face).
void setFaces(const GridSpec& g, int axis, MacVelocity* vel, const std::function<float(Vec3)>& f)
{
    Array3f& c = vel->component(axis);
    for (int k = 0; k < c.nz(); ++k)
        for (int j = 0; j < c.ny(); ++j)
            for (int i = 0; i < c.nx(); ++i) c(i, j, k) = f(g.faceCentreWorld(axis, i, j, k));
}

void setCells(const GridSpec& g, Array3f* a, const std::function<float(Vec3)>& f)
{
    a->resize(g.nx, g.ny, g.nz);
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) (*a)(i, j, k) = f(g.cellCentreWorld(i, j, k));
}

// A divergence-free (to rounding, on the MAC grid) swirling flow: u and v from a stream function
// psi sampled at the z-edges, so the discrete divergence cancels exactly; w depends on x and y
// only. Peak speed about `speed` m/s.
MacVelocity swirlingFlow(const GridSpec& g, float speed)
{
    MacVelocity vel(g);
    const double lx = g.nx * g.dx, ly = g.ny * g.dx, lz = g.nz * g.dx;
    auto psi = [&](int i, int j, int k) {
        const double x = i * g.dx, y = j * g.dx, z = (k + 0.5) * g.dx;
        return speed * lx / kPi * std::sin(kPi * x / lx) * std::sin(kPi * y / ly) *
            (1.0 + 0.3 * std::cos(2.0 * kPi * z / lz));
    };
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i <= g.nx; ++i)
                vel.u(i, j, k) = float((psi(i, j + 1, k) - psi(i, j, k)) / g.dx);
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j <= g.ny; ++j)
            for (int i = 0; i < g.nx; ++i)
                vel.v(i, j, k) = float(-(psi(i + 1, j, k) - psi(i, j, k)) / g.dx);
    setFaces(g, 2, &vel, [&](Vec3 p) {
        return float(0.5 * speed * std::sin(2.0 * kPi * (p.x - g.origin.x) / lx) *
                     std::cos(kPi * (p.y - g.origin.y) / ly));
    });
    return vel;
}

double maxRelativeDeviation(const Array3f& a, float value)
{
    double worst = 0.0;
    for (size_t n = 0; n < a.size(); ++n)
        worst = std::max(worst, std::abs(double(a[n]) - value) / std::abs(double(value)));
    return worst;
}

const AdvectionScheme kSchemes[] = {AdvectionScheme::SemiLagrangian, AdvectionScheme::MacCormack};
const char* schemeName(AdvectionScheme s)
{
    return s == AdvectionScheme::MacCormack ? "MacCormack" : "semi-Lagrangian";
}

}  // namespace

TEST(Advection, ConstantScalarStaysConstantThroughSwirl)
{
    const GridSpec g = makeGrid(24, 20, 16, 0.05f);
    const MacVelocity vel = swirlingFlow(g, 2.f);
    const float dt = 0.05f;  // about 2 cells per step at the peak speed
    for (AdvectionScheme scheme : kSchemes) {
        Advector adv(g);
        Array3f phi(g.nx, g.ny, g.nz, 3.7f), out;
        for (int step = 0; step < 5; ++step) {
            adv.advectScalar(scheme, vel, dt, phi, &out);
            phi.swap(out);
        }
        // Tolerance: 1e-6 relative (the trilinear lerps reproduce a constant exactly).
        EXPECT_LE(maxRelativeDeviation(phi, 3.7f), 1e-6) << schemeName(scheme);
    }
}

TEST(Advection, ThinAndTinyGridsKeepAConstant)
{
    // One-cell-thick and tiny grids take the generic scalar path or leave only row remainders.
    const int shapes[][3] = {{1, 6, 5}, {2, 3, 4}, {5, 1, 1}, {3, 2, 1}};
    for (const auto& s : shapes) {
        const GridSpec g = makeGrid(s[0], s[1], s[2], 0.1f);
        MacVelocity vel(g), out;
        for (int a = 0; a < 3; ++a)
            setFaces(g, a, &vel,
                     [&](Vec3 p) { return std::sin(3.f * p.x + a) + std::cos(2.f * p.y); });
        for (AdvectionScheme scheme : kSchemes) {
            Advector adv(g);
            Array3f phi(g.nx, g.ny, g.nz, 0.25f), res;
            adv.advectScalar(scheme, vel, 0.07f, phi, &res);
            EXPECT_LE(maxRelativeDeviation(res, 0.25f), 1e-6)
                << schemeName(scheme) << " on " << s[0] << " x " << s[1] << " x " << s[2];
            MacVelocity uniform(g);
            uniform.fill(0.5f);
            adv.advectVelocity(scheme, uniform, 0.07f, &out);
            for (int a = 0; a < 3; ++a)
                EXPECT_LE(maxRelativeDeviation(out.component(a), 0.5f), 1e-6)
                    << schemeName(scheme) << " component " << a;
        }
    }
}

TEST(Advection, ConstantVelocityStaysConstant)
{
    // A uniform velocity carried along itself, departure points leaving the domain included.
    const GridSpec g = makeGrid(20, 16, 12, 0.1f);
    const Vec3 u0(1.3f, -0.7f, 0.4f);
    for (AdvectionScheme scheme : kSchemes) {
        MacVelocity vel(g), out;
        vel.u.fill(u0.x);
        vel.v.fill(u0.y);
        vel.w.fill(u0.z);
        Advector adv(g);
        for (int step = 0; step < 4; ++step) {
            adv.advectVelocity(scheme, vel, 0.2f, &out);  // 2.6 cells a step along x
            vel.swap(out);
        }
        // Tolerance: 1e-6 relative, per component.
        EXPECT_LE(maxRelativeDeviation(vel.u, u0.x), 1e-6) << schemeName(scheme);
        EXPECT_LE(maxRelativeDeviation(vel.v, u0.y), 1e-6) << schemeName(scheme);
        EXPECT_LE(maxRelativeDeviation(vel.w, u0.z), 1e-6) << schemeName(scheme);
    }
}

TEST(Advection, ShearFlowIsSteadyUnderSelfAdvection)
{
    // u = f(y), v = w = 0 solves u . grad u = 0: advecting it along itself changes nothing.
    const GridSpec g = makeGrid(16, 24, 8, 0.1f);
    for (AdvectionScheme scheme : kSchemes) {
        MacVelocity vel(g), out;
        setFaces(g, 0, &vel, [](Vec3 p) { return 1.f + std::sin(2.5f * p.y); });
        const Array3f u0 = vel.u;
        Advector adv(g);
        adv.advectVelocity(scheme, vel, 0.13f, &out);
        double worst = 0.0;
        for (size_t n = 0; n < u0.size(); ++n)
            worst = std::max(worst, std::abs(double(out.u[n]) - u0[n]));
        EXPECT_LE(worst, 1e-6) << schemeName(scheme) << ": tolerance 1e-6 m/s";
        for (size_t n = 0; n < out.v.size(); ++n) ASSERT_EQ(out.v[n], 0.f);
        for (size_t n = 0; n < out.w.size(); ++n) ASSERT_EQ(out.w[n], 0.f);
    }
}

TEST(Advection, WholeCellShiftIsExactForEverySampleLayout)
{
    // A uniform stream of 2 m/s along one axis, dt = dx / 2: every departure point lies one cell
    // upstream (the transverse components vary only along the stream, so their own drift samples
    // a constant), and semi-Lagrangian must reproduce the shifted field exactly. This pins the
    // half-cell offsets of the cell-centred layout and of the faces across their axis.
    const GridSpec g = makeGrid(12, 10, 6, 0.1f);
    const float dt = g.dx / 2.f;
    Advector adv(g);
    for (int axis = 0; axis < 2; ++axis) {
        MacVelocity vel(g), out;
        vel.component(axis).fill(2.f);
        const int other = 1 - axis;
        setFaces(g, other, &vel, [&](Vec3 p) { return std::sin(7.f * p[axis]); });
        setFaces(g, 2, &vel, [&](Vec3 p) { return 0.5f * std::cos(5.f * p[axis]); });
        Array3f rho, rhoOut;
        setCells(g, &rho,
                 [&](Vec3 p) { return std::exp(-10.f * (p[axis] - 0.6f) * (p[axis] - 0.6f)); });
        adv.advectScalar(AdvectionScheme::SemiLagrangian, vel, dt, rho, &rhoOut);
        adv.advectVelocity(AdvectionScheme::SemiLagrangian, vel, dt, &out);
        double worst = 0.0;
        auto check = [&](const Array3f& got, const Array3f& src) {
            for (int k = 0; k < got.nz(); ++k)
                for (int j = 0; j < got.ny(); ++j)
                    for (int i = 0; i < got.nx(); ++i) {
                        const int is = axis == 0 ? i - 1 : i, js = axis == 1 ? j - 1 : j;
                        if (is < 0 || js < 0) continue;
                        worst = std::max(worst, double(std::abs(got(i, j, k) - src(is, js, k))));
                    }
        };
        check(rhoOut, rho);
        check(out.component(other), vel.component(other));
        check(out.w, vel.w);
        EXPECT_LE(worst, 1e-6) << "stream along axis " << axis << ": tolerance 1e-6";
    }
}

TEST(Advection, SamplingALinearFieldIsExact)
{
    const GridSpec g = makeGrid(10, 12, 14, 0.1f, Vec3(-0.3f, 0.2f, 1.0f));
    auto lin = [](Vec3 p, int a) {
        const float c[3][4] = {
            {0.5f, 1.1f, -0.3f, 0.7f}, {-0.2f, 0.4f, 0.9f, -1.2f}, {1.f, -0.6f, 0.2f, 0.3f}};
        return c[a][0] + c[a][1] * p.x + c[a][2] * p.y + c[a][3] * p.z;
    };
    MacVelocity vel(g);
    for (int a = 0; a < 3; ++a) setFaces(g, a, &vel, [&](Vec3 p) { return lin(p, a); });
    Array3f phi;
    setCells(g, &phi, [&](Vec3 p) { return 2.f - p.x + 0.5f * p.y + 0.25f * p.z; });

    // Every component is linear in the box of cell centres, where no clamping applies.
    std::mt19937 rng(12345);
    const Vec3 lo = g.origin + Vec3(0.5f, 0.5f, 0.5f) * g.dx;
    const Vec3 hi = g.maxCorner() - Vec3(0.5f, 0.5f, 0.5f) * g.dx;
    std::uniform_real_distribution<float> ux(lo.x, hi.x), uy(lo.y, hi.y), uz(lo.z, hi.z);
    double worst = 0.0;
    for (int n = 0; n < 2000; ++n) {
        const Vec3 p(ux(rng), uy(rng), uz(rng));
        const Vec3 s = sampleVelocity(g, vel, p);
        for (int a = 0; a < 3; ++a) worst = std::max(worst, double(std::abs(s[a] - lin(p, a))));
        const float exact = 2.f - p.x + 0.5f * p.y + 0.25f * p.z;
        worst = std::max(worst, double(std::abs(sampleCellCentred(g, phi, p) - exact)));
    }
    EXPECT_LE(worst, 1e-5) << "tolerance 1e-5 m/s (values of order 1)";

    // Outside, the nearest boundary value: constant extrapolation.
    const Vec3 outside = g.maxCorner() + Vec3(0.7f, 0.3f, 0.2f);
    EXPECT_FLOAT_EQ(sampleCellCentred(g, phi, outside), phi(g.nx - 1, g.ny - 1, g.nz - 1));
    EXPECT_FLOAT_EQ(sampleVelocity(g, vel, outside).x, vel.u(g.nx, g.ny - 1, g.nz - 1));
}

namespace {

// One full revolution of a smoothed sphere of density about the z axis through the domain centre.
// Returns L1 error / L1 norm of the exact (initial) field.
struct RotationResult {
    double relL1 = 0.0;
    float peak = 0.f, minValue = 0.f;
};

RotationResult rotateSphere(AdvectionScheme scheme)
{
    const int n = 40;
    const GridSpec g = makeGrid(n, n, 16, 1.f / n);
    const double omega = 2.0 * kPi;  // rad/s: one revolution per second
    const float cx = 0.5f, cy = 0.5f;
    MacVelocity vel(g);
    setFaces(g, 0, &vel, [&](Vec3 p) { return float(-omega * (p.y - cy)); });
    setFaces(g, 1, &vel, [&](Vec3 p) { return float(omega * (p.x - cx)); });
    const float zc = 0.5f * g.nz * g.dx, radius = 5.5f * g.dx;
    Array3f rho0, rho, out;
    setCells(g, &rho0, [&](Vec3 p) {
        const float r = length(p - Vec3(cx + 0.22f, cy, zc));
        return 0.5f * (1.f - std::tanh((r - radius) / g.dx));
    });
    rho = rho0;
    const int steps = 120;  // CFL about 0.8 at the sphere's outer edge
    const float dt = 1.f / steps;
    Advector adv(g);
    for (int s = 0; s < steps; ++s) {
        adv.advectScalar(scheme, vel, dt, rho, &out);
        rho.swap(out);
    }
    RotationResult r;
    double err = 0.0, norm = 0.0;
    r.minValue = rho[0];
    for (size_t m = 0; m < rho.size(); ++m) {
        err += std::abs(double(rho[m]) - rho0[m]);
        norm += std::abs(double(rho0[m]));
        r.peak = std::max(r.peak, rho[m]);
        r.minValue = std::min(r.minValue, rho[m]);
    }
    r.relL1 = err / norm;
    return r;
}

}  // namespace

TEST(Advection, RotatingSphereMacCormackBeatsSemiLagrangian)
{
    const RotationResult sl = rotateSphere(AdvectionScheme::SemiLagrangian);
    const RotationResult mc = rotateSphere(AdvectionScheme::MacCormack);
    std::printf(
        "[ figures  ] rotation: relative L1 error SL %.4f, MC %.4f; peak SL %.4f, MC %.4f\n",
        sl.relL1, mc.relL1, sl.peak, mc.peak);
    // MacCormack is second order, so after one revolution its error must be clearly smaller.
    EXPECT_LT(mc.relL1, 0.7 * sl.relL1);
    EXPECT_GT(mc.peak, sl.peak);
    // The limiter keeps the result within the initial range [0, 1] (no new extrema), to 1e-6.
    EXPECT_GE(mc.minValue, -1e-6f);
    EXPECT_LE(mc.peak, 1.f + 1e-6f);
}

namespace {

// A C3 bump of half-width w centred at c: cos^4 inside, 0 outside.
double bump(double x, double c, double w)
{
    const double s = (x - c) / w;
    if (std::abs(s) >= 1.0) return 0.0;
    const double q = std::cos(0.5 * kPi * s);
    return q * q * q * q;
}

// Advects the bump along x at u = 1 m/s, CFL 0.5, for 0.25 s on an n x 4 x 4 grid (1 m long);
// returns the L1 error per unit cross-section against the exact translated bump.
double translationError(AdvectionScheme scheme, int n)
{
    const GridSpec g = makeGrid(n, 4, 4, 1.f / n);
    MacVelocity vel(g);
    vel.u.fill(1.f);
    const double x0 = 0.3, w = 0.25, time = 0.25;
    Array3f phi, out;
    setCells(g, &phi, [&](Vec3 p) { return float(bump(p.x, x0, w)); });
    const int steps = n / 2;
    const float dt = float(time / steps);
    Advector adv(g);
    for (int s = 0; s < steps; ++s) {
        adv.advectScalar(scheme, vel, dt, phi, &out);
        phi.swap(out);
    }
    double err = 0.0;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const double x = g.cellCentreWorld(i, j, k).x;
                err += std::abs(phi(i, j, k) - bump(x, x0 + time, w)) * g.dx;
            }
    return err / (g.ny * g.nz);
}

}  // namespace

TEST(Advection, ObservedOrderOfConvergence)
{
    for (AdvectionScheme scheme : kSchemes) {
        const double e1 = translationError(scheme, 64), e2 = translationError(scheme, 128),
                     e3 = translationError(scheme, 256);
        const double p1 = std::log2(e1 / e2), p2 = std::log2(e2 / e3);
        std::printf("[ figures  ] %s: L1 errors %.3e %.3e %.3e, orders %.2f %.2f\n",
                    schemeName(scheme), e1, e2, e3, p1, p2);
        // Semi-Lagrangian with linear interpolation is first order (numerical diffusion
        // ~ dx c (1 - c) / 2); MacCormack second.
        const double required = scheme == AdvectionScheme::MacCormack ? 1.5 : 0.7;
        EXPECT_GT(p1, required) << schemeName(scheme);
        EXPECT_GT(p2, required) << schemeName(scheme);
    }
}

TEST(Advection, MacCormackIsBitIdenticalAcrossThreadCounts)
{
    const GridSpec g = makeGrid(32, 24, 20, 0.05f);
    const MacVelocity vel = swirlingFlow(g, 3.f);
    Array3f rho(g.nx, g.ny, g.nz);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> uni(0.f, 1.f);
    for (size_t n = 0; n < rho.size(); ++n) rho[n] = uni(rng);

    auto run = [&](int threads, Array3f* rhoOut, MacVelocity* velOut) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
        Advector adv(g);
        adv.advectScalar(AdvectionScheme::MacCormack, vel, 0.04f, rho, rhoOut);
        adv.advectVelocity(AdvectionScheme::MacCormack, vel, 0.04f, velOut);
    };
    Array3f r1, r2;
    MacVelocity v1, v2;
    run(1, &r1, &v1);
    run(2, &r2, &v2);
    EXPECT_EQ(0, std::memcmp(r1.data(), r2.data(), r1.size() * sizeof(float)));
    for (int a = 0; a < 3; ++a)
        EXPECT_EQ(0,
                  std::memcmp(v1.component(a).data(), v2.component(a).data(),
                              v1.component(a).size() * sizeof(float)))
            << "component " << a;
}

TEST(Advection, FourWidePathMatchesTheScalarReferenceBitForBit)
{
    // The sweeps run four samples at a time where they can and one at a time at the row ends; both
    // must give the bits of this plain scalar restatement of the RK2 backtrace (same operations,
    // same order), so the split point never shows in the result. nx = 13 leaves a remainder.
    // nx = 13 leaves a remainder; the gentle drift on a wider grid makes most vectors read runs
    // of consecutive cells (the kernels' plain-load path), the swirl almost none.
    for (int flow = 0; flow < 2; ++flow) {
    const GridSpec g = flow == 0 ? makeGrid(13, 9, 7, 0.05f) : makeGrid(40, 12, 10, 0.05f);
    MacVelocity vel = swirlingFlow(g, 3.f);
    if (flow == 1) {
        // 0.3 cells a step along x and a little along y, varying slowly.
        for (size_t n = 0; n < vel.u.size(); ++n) vel.u[n] = 0.375f + 0.02f * vel.u[n];
        for (size_t n = 0; n < vel.v.size(); ++n) vel.v[n] = 0.1f + 0.02f * vel.v[n];
        for (size_t n = 0; n < vel.w.size(); ++n) vel.w[n] = 0.02f * vel.w[n];
    }
    Array3f rho(g.nx, g.ny, g.nz);
    std::mt19937 rng(99);
    std::uniform_real_distribution<float> uni(0.f, 1.f);
    for (size_t n = 0; n < rho.size(); ++n) rho[n] = uni(rng);
    const float dt = 0.04f, s = dt / g.dx, halfS = 0.5f * s;
    const interp::VelocityLattice lat(vel);
    const interp::Lattice src(rho);
    // Departure point of cell (i, j, k) through vel over dt * sign.
    auto departure = [&](int i, int j, int k, float sign, float* gx, float* gy, float* gz) {
        using interp::lerp;
        const float ss = sign * s, hs = sign * halfS;
        const float ux = lerp(vel.u(i, j, k), vel.u(i + 1, j, k), 0.5f);
        const float uy = lerp(vel.v(i, j, k), vel.v(i, j + 1, k), 0.5f);
        const float uz = lerp(vel.w(i, j, k), vel.w(i, j, k + 1), 0.5f);
        float mx, my, mz;
        interp::velocityAtCellIndex(lat, float(i) - hs * ux, float(j) - hs * uy, float(k) - hs * uz,
                                    &mx, &my, &mz);
        *gx = float(i) - ss * mx;
        *gy = float(j) - ss * my;
        *gz = float(k) - ss * mz;
    };
    Array3f sl, mc, fwd(g.nx, g.ny, g.nz), lo(g.nx, g.ny, g.nz), hi(g.nx, g.ny, g.nz);
    Advector adv(g);
    adv.advectScalar(AdvectionScheme::SemiLagrangian, vel, dt, rho, &sl);
    adv.advectScalar(AdvectionScheme::MacCormack, vel, dt, rho, &mc);
    int slMismatch = 0, mcMismatch = 0;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                float gx, gy, gz;
                departure(i, j, k, 1.f, &gx, &gy, &gz);
                const float want = interp::sampleAt(src, gx, gy, gz);
                fwd(i, j, k) = interp::trilinearMinMax(
                    src, interp::bracket(src.x, gx), interp::bracket(src.y, gy),
                    interp::bracket(src.z, gz), &lo(i, j, k), &hi(i, j, k));
                slMismatch += std::memcmp(&want, &sl(i, j, k), sizeof(float)) != 0;
            }
    const interp::Lattice fwdLat(fwd);
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                float gx, gy, gz;
                departure(i, j, k, -1.f, &gx, &gy, &gz);
                const float back = interp::sampleAt(fwdLat, gx, gy, gz);
                const float phi = fwd(i, j, k) + 0.5f * (rho(i, j, k) - back);
                const float want = (phi < lo(i, j, k) || phi > hi(i, j, k)) ? fwd(i, j, k) : phi;
                mcMismatch += std::memcmp(&want, &mc(i, j, k), sizeof(float)) != 0;
            }
    // In place (the solver's way: rings of slabs instead of whole scratch fields) gives the same.
    Array3f inPlace = rho;
    adv.advectScalars(AdvectionScheme::MacCormack, vel, dt, {&inPlace}, {&inPlace});
    int inPlaceMismatch = 0;
    for (size_t n = 0; n < mc.size(); ++n) inPlaceMismatch += std::memcmp(&mc[n], &inPlace[n], sizeof(float)) != 0;
    EXPECT_EQ(slMismatch, 0) << "semi-Lagrangian samples that differ from the scalar reference, flow " << flow;
    EXPECT_EQ(mcMismatch, 0) << "MacCormack samples that differ from the scalar reference, flow " << flow;
    EXPECT_EQ(inPlaceMismatch, 0) << "in-place MacCormack samples that differ, flow " << flow;
    }
}

TEST(Advection, RejectsMismatchedShapes)
{
    const GridSpec g = makeGrid(8, 8, 8, 0.1f);
    Advector adv(g);
    MacVelocity vel(g);
    Array3f wrong(8, 8, 7), out;
    EXPECT_THROW(adv.advectScalar(AdvectionScheme::MacCormack, vel, 0.1f, wrong, &out),
                 std::invalid_argument);
}
