// Google Benchmark micro-benchmarks of the CPU step's stages, one field layout at a time, beside
// `stoke bench` (which times whole steps against a STREAM triad). Fields are analytic, smooth and
// fast enough to move a few cells a step, as in the standard smoke step at 128^3.
//   build/stage_bench --benchmark_filter=Advect     (STOKE_THREADS=1 for one thread)
#include <benchmark/benchmark.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <vector>

#include "solver/step/advection.h"
#include "solver/step/forces.h"
#include "solver/step/pressure.h"
#include "solver/step/wavelet_noise.h"
#include "solver/step/wavelet_turbulence.h"

namespace stoke {
namespace {

constexpr float kPi = 3.14159265f;

GridSpec cube(int res) { return {res, res, res, 1.f / float(res), Vec3(0.f, 0.f, 0.f)}; }

// A swirl about the y axis plus an updraft, at most about 1.5 m/s: 2 to 4 cells a step.
MacVelocity swirl(const GridSpec& g)
{
    MacVelocity v(g);
    auto fill = [&](Array3f& a, int axis) {
        for (int k = 0; k < a.nz(); ++k)
            for (int j = 0; j < a.ny(); ++j)
                for (int i = 0; i < a.nx(); ++i) {
                    const Vec3 p = g.faceCentreWorld(axis, i, j, k);
                    const float x = p.x - 0.5f, y = p.y, z = p.z - 0.5f;
                    const float s = std::sin(kPi * y);
                    a(i, j, k) = axis == 0 ? -z * s : axis == 2 ? x * s : 1.f - 4.f * (x * x + z * z);
                }
    };
    fill(v.u, 0);
    fill(v.v, 1);
    fill(v.w, 2);
    return v;
}

Array3f blob(const GridSpec& g, float base, float amp)
{
    Array3f a(g.nx, g.ny, g.nz, 0.f);
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const Vec3 p = g.cellCentreWorld(i, j, k) - Vec3(0.5f, 0.3f, 0.5f);
                a(i, j, k) = base + amp * std::exp(-20.f * dot(p, p));
            }
    return a;
}

constexpr float kDt = 1.f / 48.f;  // the standard step: half a frame at 24 fps

void setCells(benchmark::State& state, const GridSpec& g)
{
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(g.cellCount()));
}

void BM_AdvectVelocity(benchmark::State& state)
{
    const GridSpec g = cube(int(state.range(0)));
    const auto scheme = state.range(1) ? AdvectionScheme::MacCormack : AdvectionScheme::SemiLagrangian;
    const MacVelocity vel = swirl(g);
    MacVelocity out(g);
    Advector adv(g);
    for (auto _ : state) {
        adv.advectVelocity(scheme, vel, kDt, &out);
        benchmark::DoNotOptimize(out.u.data());
    }
    setCells(state, g);
}
BENCHMARK(BM_AdvectVelocity)->Args({128, 1})->Args({128, 0})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_AdvectScalars(benchmark::State& state)
{
    const GridSpec g = cube(int(state.range(0)));
    const auto scheme = state.range(1) ? AdvectionScheme::MacCormack : AdvectionScheme::SemiLagrangian;
    const MacVelocity vel = swirl(g);
    Array3f density = blob(g, 0.f, 1.f), temperature = blob(g, 300.f, 400.f);
    Advector adv(g);
    for (auto _ : state) {
        adv.advectScalars(scheme, vel, kDt, {&density, &temperature}, {&density, &temperature});
        benchmark::DoNotOptimize(density.data());
    }
    setCells(state, g);
}
BENCHMARK(BM_AdvectScalars)->Args({128, 1})->Args({128, 0})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Buoyancy(benchmark::State& state)
{
    const GridSpec g = cube(int(state.range(0)));
    MacVelocity vel = swirl(g);
    const Array3f density = blob(g, 0.f, 1.f), temperature = blob(g, 300.f, 400.f);
    FlagGrid flags(g.nx, g.ny, g.nz, kCellFluid);
    for (auto _ : state) {
        addBuoyancy(g, flags, density, temperature, 300.f, 0.1f, 0.001f, Vec3(0.f, 1.f, 0.f), kDt, &vel);
        benchmark::DoNotOptimize(vel.v.data());
    }
    setCells(state, g);
}
BENCHMARK(BM_Buoyancy)->Arg(128)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_VorticityConfinement(benchmark::State& state)
{
    const GridSpec g = cube(int(state.range(0)));
    MacVelocity vel = swirl(g);
    FlagGrid flags(g.nx, g.ny, g.nz, kCellFluid);
    VorticityConfinement conf(g);
    for (auto _ : state) {
        conf.apply(flags, 0.2f, kDt, &vel);
        benchmark::DoNotOptimize(vel.u.data());
    }
    setCells(state, g);
}
BENCHMARK(BM_VorticityConfinement)->Arg(128)->Unit(benchmark::kMillisecond)->UseRealTime();

// One MGPCG projection to 1e-5 from a zero initial pressure, of the swirl with a divergent updraft
// (a hot blob's expansion), open at the top: the standard smoke step's solve, without its warm start.
void BM_PressureProject(benchmark::State& state)
{
    const GridSpec g = cube(int(state.range(0)));
    MacVelocity start = swirl(g);
    const Array3f b = blob(g, 0.f, 1.f);
    for (int k = 0; k < g.nz; ++k)
        for (int j = 1; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) start.v(i, j, k) += 0.5f * (b(i, j, k) - b(i, j - 1, k));
    FlagGrid flags(g.nx, g.ny, g.nz, kCellFluid);
    DomainBoundary boundary;
    boundary.faces[kYPlus].type = BoundaryType::Open;
    MacVelocity solid(g), vel(g);
    solid.fill(0.f);
    Array3f pressure(g.nx, g.ny, g.nz, 0.f);
    PressureSettings settings;
    settings.solver = state.range(1) ? PressureSolverType::Mgpcg : PressureSolverType::Pcg;
    settings.tolerance = 1e-5;
    PressureSolver solver(g);
    int iterations = 0;
    for (auto _ : state) {
        state.PauseTiming();
        vel = start;
        pressure.fill(0.f);
        state.ResumeTiming();
        iterations = solver.project(settings, flags, boundary, solid, kDt, &vel, &pressure).iterations;
    }
    state.counters["iterations"] = iterations;
    setCells(state, g);
}
BENCHMARK(BM_PressureProject)->Args({128, 1})->Unit(benchmark::kMillisecond)->UseRealTime();


// One up-res substep at factor 2 over a coarse res^3 grid (a (2 res)^3 fine one), with smoke in
// every fine cell so that the sweep visits them all: the stage's worst case, per fine cell; at
// strength 1 and at strength 0 (the transport without the noise), semi-Lagrangian (0) and
// MacCormack (1).
void BM_UpresAdvect(benchmark::State& state)
{
    const GridSpec g = cube(int(state.range(0)));
    const MacVelocity vel = swirl(g);
    UpresSettings settings;
    settings.enabled = true;
    settings.factor = 2;
    settings.strength = float(state.range(1));  // 0: the fine advection alone, without the noise
    const auto scheme = state.range(2) ? AdvectionScheme::MacCormack : AdvectionScheme::SemiLagrangian;
    WaveletTurbulence wt(g, settings, false, 300.f, scheme);
    const GridSpec& f = wt.fineGrid();
    wt.density() = blob(f, 0.01f, 1.f);
    wt.temperature() = blob(f, 300.f, 400.f);
    double t = 0.0;
    for (auto _ : state) {
        wt.advect(vel, kDt, t += kDt);
        benchmark::DoNotOptimize(wt.density().data());
    }
    setCells(state, f);
}
BENCHMARK(BM_UpresAdvect)
    ->Args({64, 1, 0})
    ->Args({64, 0, 0})
    ->Args({64, 1, 1})
    ->Args({128, 1, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

// The up-res sweep's noise alone: the curl of two texture-coordinate sets for rows of 256 cells
// (CurlNoiseTile::sampleRow), the coordinates a swirl's, per cell.
void BM_CurlNoiseRow(benchmark::State& state)
{
    const CurlNoiseTile tile(32, 3);
    constexpr int n = 256, rows = 64;
    std::vector<float> tex[2][3], amp(n, 1.f), out[3];
    for (auto& set : tex)
        for (auto& t : set) t.resize(size_t(n) * rows);
    for (auto& o : out) o.resize(n);
    for (int r = 0; r < rows; ++r)
        for (int i = 0; i < n; ++i)
            for (int s = 0; s < 2; ++s)
                for (int a = 0; a < 3; ++a)
                    tex[s][a][size_t(r * n + i)] = float(a == 0 ? i : r) * 2.f + 0.3f * std::sin(0.1f * i + s + a);
    CurlNoiseTile::Row row;
    row.weight[0] = 0.4f;
    row.weight[1] = 0.6f;
    row.frequency[0] = 2.f;
    row.gain[0] = 0.56f;
    row.amplitude = amp.data();
    row.n = n;
    for (int a = 0; a < 3; ++a) row.out[a] = out[a].data();
    for (auto _ : state) {
        for (int r = 0; r < rows; ++r) {
            for (int s = 0; s < 2; ++s)
                for (int a = 0; a < 3; ++a) row.tex[s][a] = tex[s][a].data() + size_t(r * n);
            tile.sampleRow(row);
        }
        benchmark::DoNotOptimize(out[0].data());
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * n * rows);
}
BENCHMARK(BM_CurlNoiseRow)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace stoke

// STOKE_THREADS=N caps the worker threads (a one-thread run times the kernels alone, which a busy
// machine disturbs least).
int main(int argc, char** argv)
{
    std::unique_ptr<tbb::global_control> threads;
    if (const char* n = std::getenv("STOKE_THREADS"))
        threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                        size_t(std::max(1, std::atoi(n))));
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
