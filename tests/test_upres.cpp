// Up-res (issue 18): wavelet noise, wavelet turbulence on the fine grid, and the up-res stage in a
// run: the detail it adds (spectrum), the mass it keeps, strength 0, determinism and resume.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <numeric>

#include <tbb/global_control.h>

#include "solver/core/volume_integral.h"
#include "solver/sim/gas_upres.h"
#include "solver/sim/simulation.h"
#include "solver/sim/smoke_solver.h"
#include "solver/step/advection.h"
#include "solver/step/wavelet_noise.h"
#include "solver/step/wavelet_turbulence.h"
#include "solver/io/vdb_cache.h"
#include "solver/sim/checkpoint.h"
#include "tests/run_test_support.h"
#include "tests/sim_test_scenes.h"
#include "tests/spectrum.h"

namespace stoke {
namespace {

// scenes/plume_upres.json on a 2x coarser grid (0.0625 m cells, 32 x 48 x 32; fine 64 x 96 x 64).
Scene coarsePlumeUpres() { return test::shippedPlumeAtHalfResolution("plume_upres.json"); }

// Steps `solver` through frames 1..last with the frame loop's substep planner, calling
// perFrame(frame) after each.
template <typename PerFrame>
void runFrames(SmokeSolver* solver, int last, const PerFrame& perFrame)
{
    const Scene& sc = solver->scene();
    double t = 0.0;
    for (int frame = 1; frame <= last; ++frame) {
        const double tEnd = sc.frameEndTime(frame);
        int substeps = 0;
        while (t < tEnd - 1e-12) {
            const double next = nextSubstepEnd(sc, t, tEnd, solver->speedBound(frame), sc.time.maxSubsteps - substeps);
            solver->step(float(next - t), next, frame);
            t = next;
            ++substeps;
        }
        perFrame(frame);
    }
}

TEST(WaveletNoise, TheTileIsBandLimitedToItsTopOctave)
{
    const int n = 32;
    const std::vector<float> tile = waveletNoiseTile(n, 5);
    double mean = 0.0, sumSq = 0.0;
    for (float v : tile) {
        mean += v;
        sumSq += double(v) * v;
    }
    mean /= double(tile.size());
    EXPECT_LT(std::fabs(mean), 0.02 * std::sqrt(sumSq / double(tile.size()))) << "zero mean";
    // The 3D spectrum's energy below half the lattice's Nyquist frequency (|k| < n/4 cycles a
    // tile): wavelet noise removes the lower octaves, leaving a few percent (Cook and DeRose, fig. 5).
    Array3f a(n, n, n);
    for (size_t s = 0; s < tile.size(); ++s) a[s] = tile[s];
    double width = 0.0;
    const std::vector<double> e = test::shellSpectrum(a, 1.0, &width);
    const double total = std::accumulate(e.begin(), e.end(), 0.0);
    double low = 0.0;
    for (size_t b = 0; b < size_t(n / 4); ++b) low += e[b];
    EXPECT_LT(low / total, 0.1) << "energy below the top octave";
}

TEST(WaveletNoise, TheVectorRowGivesTheScalarSamplesBits)
{
    // sampleRow (curl_noise_rows.cpp, 4 or 8 lanes) against sample() at points of all kinds:
    // within lattice cells, on lattice planes, past the tile (it wraps), for two sets and two
    // octaves with weights and per-cell amplitudes.
    const CurlNoiseTile tile(16, 9);
    const int n = 37;  // not a multiple of the lanes
    const int padded = 40;
    std::vector<float> tex[2][3], amp(padded, 0.f), out[3];
    for (auto& set : tex)
        for (auto& t : set) t.assign(padded, 0.f);
    for (auto& o : out) o.assign(padded, 0.f);
    for (int m = 0; m < n; ++m) {
        for (int s = 0; s < 2; ++s)
            for (int a = 0; a < 3; ++a)
                tex[s][a][size_t(m)] =
                    m % 5 == 0 ? float(m + a) : 0.37f * float(m) + 1.91f * float(a + 3 * s) + 40.f * s;
        amp[size_t(m)] = 0.1f + 0.01f * float(m);
    }
    CurlNoiseTile::Row row;
    row.weight[0] = 0.3f;
    row.weight[1] = 0.7f;
    row.octaves = 2;
    row.frequency[0] = 2.f;
    row.frequency[1] = 1.f;
    row.gain[0] = 0.56f;
    row.gain[1] = 1.f;
    for (int s = 0; s < 2; ++s)
        for (int a = 0; a < 3; ++a) row.tex[s][a] = tex[s][a].data();
    row.amplitude = amp.data();
    row.n = padded;
    for (int a = 0; a < 3; ++a) row.out[a] = out[a].data();
    tile.sampleRow(row);
    for (int m = 0; m < n; ++m) {
        float t[3] = {0.f, 0.f, 0.f};
        for (int s = 0; s < 2; ++s)
            for (int o = 0; o < 2; ++o) {
                const float f = row.frequency[o];
                const Vec3 c =
                    tile.sample(tex[s][0][size_t(m)] * f, tex[s][1][size_t(m)] * f, tex[s][2][size_t(m)] * f);
                const float w = row.weight[s] * row.gain[o];
                for (int a = 0; a < 3; ++a) t[a] += w * c[a];
            }
        for (int a = 0; a < 3; ++a)
            EXPECT_EQ(t[a] * amp[size_t(m)], out[a][size_t(m)]) << "cell " << m << " axis " << a;
    }
}

TEST(WaveletNoise, TheCurlTileIsUnitAndDivergenceFree)
{
    const CurlNoiseTile tile(32, 9);
    double sumSq = 0.0;
    int count = 0;
    for (int z = 0; z < 40; ++z)
        for (int y = 0; y < 40; ++y)
            for (int x = 0; x < 40; ++x) {
                const Vec3 c = tile.sample(0.37f + 1.3f * x, 0.11f + 1.3f * y, 0.73f + 1.3f * z);
                sumSq += double(c.x) * c.x + double(c.y) * c.y + double(c.z) * c.z;
                ++count;
            }
    EXPECT_NEAR(1.0, std::sqrt(sumSq / (3.0 * count)), 0.05) << "unit RMS per component";
    // Divergence-free: the net flux out of boxes not aligned with the lattice (midpoint rule on
    // each face) against the absolute flux through their surface. The field is piecewise smooth
    // (its tangential components jump across lattice faces), so the midpoint rule converges
    // slowly: 3% of the gross flux at 16 x 16 points a face, 0.1% at 128 x 128.
    const int q = 128;
    for (int box = 0; box < 4; ++box) {
        const Vec3 lo(3.1f + 5.3f * box, 7.7f + 2.9f * box, 1.9f + 4.1f * box);
        const float side = 2.3f;
        double net = 0.0, gross = 0.0;
        for (int axis = 0; axis < 3; ++axis)
            for (int end = 0; end < 2; ++end) {
                double flux = 0.0;
                for (int b = 0; b < q; ++b)
                    for (int a = 0; a < q; ++a) {
                        Vec3 p = lo;
                        p[axis] += end * side;
                        p[(axis + 1) % 3] += (a + 0.5f) * side / q;
                        p[(axis + 2) % 3] += (b + 0.5f) * side / q;
                        const double f = tile.sample(p.x, p.y, p.z)[axis] * (side / q) * (side / q);
                        flux += f;
                        gross += std::fabs(f);
                    }
                net += end ? flux : -flux;
            }
        EXPECT_LT(std::fabs(net), 4e-3 * gross) << "box " << box;
    }
}

// A coarse velocity: a solid-body swirl about the y axis plus an updraft (m/s).
MacVelocity swirl(const GridSpec& g)
{
    MacVelocity v(g);
    for (int axis = 0; axis < 3; ++axis) {
        Array3f& c = v.component(axis);
        for (int k = 0; k < c.nz(); ++k)
            for (int j = 0; j < c.ny(); ++j)
                for (int i = 0; i < c.nx(); ++i) {
                    const Vec3 p = g.faceCentreWorld(axis, i, j, k) - Vec3(0.5f, 0.5f, 0.5f);
                    const Vec3 u(-p.z * 2.f, 0.3f, p.x * 2.f);
                    c(i, j, k) = u[axis];
                }
    }
    return v;
}

Array3f blob(const GridSpec& g)
{
    Array3f d(g.nx, g.ny, g.nz, 0.f);
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const Vec3 p = g.cellCentreWorld(i, j, k) - Vec3(0.65f, 0.4f, 0.5f);
                d(i, j, k) = std::exp(-dot(p, p) / (2 * 0.08f * 0.08f));
            }
    return d;
}

TEST(WaveletTurbulence, StrengthZeroIsPlainFineAdvection)
{
    const GridSpec coarse{16, 16, 16, 1.f / 16, Vec3(0.f, 0.f, 0.f)};
    const MacVelocity vel = swirl(coarse);
    UpresSettings s;
    s.enabled = true;
    s.strength = 0.f;
    WaveletTurbulence a(coarse, s, false, 293.15f);
    const GridSpec fine = a.fineGrid();
    a.density() = blob(fine);
    // The same with other noise settings: with no turbulence they cannot matter.
    s.seed = 11;
    s.scale = 3.f;
    s.timeScale = 0.05f;
    WaveletTurbulence b(coarse, s, false, 293.15f);
    b.density() = blob(fine);
    // The reference: the fine grid's own semi-Lagrangian advection through the coarse velocity
    // sampled at the fine faces.
    MacVelocity fineVel(fine);
    for (int axis = 0; axis < 3; ++axis) {
        Array3f& c = fineVel.component(axis);
        for (int k = 0; k < c.nz(); ++k)
            for (int j = 0; j < c.ny(); ++j)
                for (int i = 0; i < c.nx(); ++i)
                    c(i, j, k) = sampleVelocity(coarse, vel, fine.faceCentreWorld(axis, i, j, k))[axis];
    }
    Advector adv(fine);
    Array3f ref = blob(fine);
    const float dt = 0.02f;
    for (int n = 0; n < 10; ++n) {
        a.advect(vel, dt, dt * (n + 1));
        b.advect(vel, dt, dt * (n + 1));
        adv.advectScalar(AdvectionScheme::SemiLagrangian, fineVel, dt, ref, &ref);
    }
    double diff = 0.0, norm = 0.0, ab = 0.0;
    for (size_t n = 0; n < ref.size(); ++n) {
        diff += std::fabs(a.density()[n] - ref[n]);
        norm += std::fabs(ref[n]);
        ab = std::max(ab, double(std::fabs(a.density()[n] - b.density()[n])));
    }
    std::printf("strength 0: L1 against plain fine advection %.3g of the field's\n", diff / norm);
    // MacCormack: the fine grid's own MacCormack advection traces back from each cell again, where
    // the up-res one reuses the forward displacement, and limits by the source's samples, where the
    // up-res one limits by the forward result's neighbours: close, not equal.
    WaveletTurbulence mc(coarse, s, false, 293.15f, AdvectionScheme::MacCormack);
    mc.density() = blob(fine);
    Array3f refMc = blob(fine);
    for (int n = 0; n < 10; ++n) {
        mc.advect(vel, dt, dt * (n + 1));
        adv.advectScalar(AdvectionScheme::MacCormack, fineVel, dt, refMc, &refMc);
    }
    double diffMc = 0.0, normMc = 0.0, diffSl = 0.0;
    for (size_t n = 0; n < refMc.size(); ++n) {
        diffMc += std::fabs(mc.density()[n] - refMc[n]);
        diffSl += std::fabs(a.density()[n] - refMc[n]);
        normMc += std::fabs(refMc[n]);
    }
    std::printf("strength 0, MacCormack: L1 against the fine MacCormack advection %.3g (semi-Lagrangian's: %.3g)\n",
                diffMc / normMc, diffSl / normMc);
    // Measured 0.019 against 0.16: 8 times closer than the semi-Lagrangian up-res.
    EXPECT_LT(diffMc / normMc, 0.2 * diffSl / normMc) << "the up-res MacCormack is a MacCormack";
    EXPECT_EQ(0.0, ab) << "strength 0: the noise settings change nothing";
    // The coarse RK2 displacement interpolated to the fine cells against RK2 through the fine faces:
    // the same for this swirl, linear in space, but for rounding.
    EXPECT_LT(diff / norm, 1e-5) << "L1 against plain fine advection (measured 1.9e-6)";
    EXPECT_EQ(0.f, a.maxTurbulenceSpeed());
}

TEST(WaveletTurbulence, TurbulenceFollowsTheUnresolvedEnergy)
{
    // A uniform wind has no unresolved band: no turbulence. A shear layer does.
    const GridSpec coarse{16, 16, 16, 1.f / 16, Vec3(0.f, 0.f, 0.f)};
    UpresSettings s;
    s.enabled = true;
    WaveletTurbulence calm(coarse, s, false, 293.15f);
    calm.density() = blob(calm.fineGrid());
    MacVelocity wind(coarse);
    wind.u.fill(0.5f);
    calm.advect(wind, 0.02f, 0.02);
    EXPECT_LT(calm.maxTurbulenceSpeed(), 1e-6f);
    WaveletTurbulence sheared(coarse, s, false, 293.15f);
    sheared.density() = blob(sheared.fineGrid());
    MacVelocity shear(coarse);
    for (int k = 0; k < shear.u.nz(); ++k)
        for (int j = 0; j < shear.u.ny(); ++j)
            for (int i = 0; i < shear.u.nx(); ++i) shear.u(i, j, k) = (j / 2) % 2 ? 0.5f : -0.5f;
    sheared.advect(shear, 0.02f, 0.02);
    EXPECT_GT(sheared.maxTurbulenceSpeed(), 0.1f);
}

// The slope of log E over log k over bins [b0, b1) (a least-squares fit).
double logSlope(const std::vector<double>& e, size_t b0, size_t b1)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int m = 0;
    for (size_t b = b0; b < b1; ++b) {
        const double x = std::log(double(b) + 0.5), y = std::log(e[b]);
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
        ++m;
    }
    return (m * sxy - sx * sy) / (m * sxx - sx * sx);
}

TEST(Upres, SameBytesForAnyThreadCount)
{
    // The in-place sweeps commit slabs in parallel with later ones' sweeps (slab_ring.h): the
    // fine fields must not depend on how the slabs fall to threads.
    auto run = [](int threads) {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, size_t(threads));
        SmokeSolver s(coarsePlumeUpres());
        runFrames(&s, 6, [](int) {});
        const WaveletTurbulence& w = s.upres()->fields();
        std::vector<float> out(w.density().data(), w.density().data() + w.density().size());
        out.insert(out.end(), w.temperature().data(), w.temperature().data() + w.temperature().size());
        return out;
    };
    const std::vector<float> one = run(1), two = run(2), three = run(3);
    ASSERT_EQ(one.size(), two.size());
    EXPECT_EQ(0, std::memcmp(one.data(), two.data(), one.size() * sizeof(float))) << "1 and 2 threads";
    EXPECT_EQ(0, std::memcmp(one.data(), three.data(), one.size() * sizeof(float))) << "1 and 3 threads";
    EXPECT_GT(*std::max_element(one.begin(), one.begin() + std::ptrdiff_t(one.size() / 2)), 0.1f) << "smoke to compare";
}

TEST(Upres, AddsEnergyAboveTheCoarseNyquistAndKeepsTheRest)
{
    const Scene sc = coarsePlumeUpres();
    SmokeSolver solver(sc);
    std::vector<double> coarseTotal, fineTotal;
    runFrames(&solver, 24, [&](int) {
        coarseTotal.push_back(solver.totalDensity());
        fineTotal.push_back(solver.upres()->totalDensity());
    });
    double worst = 0.0;
    for (size_t f = 0; f < coarseTotal.size(); ++f) {
        worst = std::max(worst, std::fabs(fineTotal[f] / coarseTotal[f] - 1.0));
        // (The issue asks 2%; the fine total is matched after both advections, so only rounding is
        // left: measured 6e-8.)
        EXPECT_NEAR(1.0, fineTotal[f] / coarseTotal[f], 1e-4) << "frame " << f + 1 << ": the up-res adds no mass";
    }
    std::printf("fine over coarse density total: at most %.2g from 1 over 24 frames\n", worst);
    double wc = 0.0, wf = 0.0;
    const std::vector<double> ec = test::shellSpectrum(solver.density(), sc.grid.dx, &wc);
    const GridSpec& fine = solver.upres()->fineGrid();
    const std::vector<double> ef = test::shellSpectrum(solver.upres()->fields().density(), fine.dx, &wf);
    ASSERT_DOUBLE_EQ(wc, wf);
    const size_t nyquist = size_t(0.5 / sc.grid.dx / wc);  // the coarse grid's, in bins
    double below = 0.0, belowFine = 0.0;
    for (size_t b = 1; b < nyquist / 2; ++b) {
        below += ec[b];
        belowFine += ef[b];
    }
    EXPECT_NEAR(1.0, belowFine / below, 0.1) << "below half the coarse Nyquist the spectra agree";
    double above = 0.0, aboveFine = 0.0;
    for (size_t b = nyquist; b < std::min(ec.size(), 2 * nyquist); ++b) above += ec[b];
    for (size_t b = nyquist; b < 2 * nyquist; ++b) aboveFine += ef[b];
    EXPECT_GT(aboveFine, 2.0 * above) << "the fine grid carries more energy above the coarse Nyquist";
    // The slope of the added octave against the coarse grid's own top octave. Kolmogorov's -5/3
    // is what the synthetic velocity's bands follow; the density's spectrum there falls faster
    // (-2.5 measured against the coarse top octave's -3.8), because the fine semi-Lagrangian
    // transport damps the last octave before the fine Nyquist (docs/scenes.md, Up-res).
    const double slope = logSlope(ef, nyquist, 2 * nyquist), coarseSlope = logSlope(ec, nyquist / 2, nyquist);
    std::printf("up-res spectrum: slope %.2f over the added octave (coarse %.2f over its top octave); energy above "
                "the coarse Nyquist %.3g (coarse %.3g), below half of it %.4g (coarse %.4g)\n",
                slope, coarseSlope, aboveFine, above, belowFine, below);
    EXPECT_LT(slope, 0.0) << "the added octave falls off";
    EXPECT_GT(slope, coarseSlope + 0.5) << "and falls slower than the coarse grid's own top octave";
}

using UpresRunTest = test::RunDirTest;

// The small plume with up-res at factor 2 (12 x 18 x 12 coarse, 24 x 36 x 24 fine).
Scene smallPlumeUpres()
{
    Scene sc = test::smallPlume(12);
    sc.gas.upres.enabled = true;
    sc.time.cfl = 0.5f;  // several substeps a frame, so that the cut falls inside frame 3
    return sc;
}

TEST_F(UpresRunTest, TheCacheHoldsTheFineScalarsAndTheCoarseVelocity)
{
    const Scene sc = smallPlumeUpres();
    RunOptions o;
    o.outDir = dir("a");
    o.lastFrame = 2;
    runSimulation(sc, o);
    const GridSpec fine = upresGrid(sc.grid, 2);
    for (const VdbGridInfo& g : listVdbGrids(cacheFramePath(dir("a"), sc.name, 2))) {
        const float want = g.name == "vel" ? sc.grid.dx : fine.dx;
        EXPECT_NEAR(want, g.voxelSize, 1e-6 * want) << g.name;
        const Vec3 origin = g.name == "vel" ? sc.grid.cellCentreWorld(0, 0, 0) : fine.cellCentreWorld(0, 0, 0);
        EXPECT_NEAR(origin.x, g.indexToWorldOrigin.x, 1e-5f) << g.name;
    }
    const Array3f d = readVdbFloatGrid(cacheFramePath(dir("a"), sc.name, 2), "density", fine);
    EXPECT_GT(volumeIntegral(fine, d), 0.0);
    const auto stats = test::readStats(dir("a"));
    ASSERT_EQ(2u, stats.size());
    EXPECT_TRUE(stats[1]["stage_ms"].contains("upres"));
    EXPECT_NEAR(1.0, stats[1]["upres_total_density"].get<double>() / stats[1]["total_density"].get<double>(), 0.02);
}

TEST_F(UpresRunTest, AResumedRunEqualsTheStraightOne)
{
    const Scene sc = smallPlumeUpres();
    RunOptions straight;
    straight.outDir = dir("straight");
    straight.lastFrame = 4;
    runSimulation(sc, straight);
    std::atomic<bool> cancel{false};
    RunOptions cut = test::stoppingDuringFrame(straight, 3, &cancel);
    cut.outDir = dir("resumed");
    EXPECT_TRUE(runSimulation(sc, cut).cancelled);
    RunOptions resume;
    resume.outDir = dir("resumed");
    resume.lastFrame = 4;
    resume.resume = true;
    runSimulation(sc, resume);
    for (int f = 1; f <= 4; ++f)
        EXPECT_EQ(test::readBytes(cacheFramePath(dir("straight"), sc.name, f)),
                  test::readBytes(cacheFramePath(dir("resumed"), sc.name, f)))
            << "frame " << f << ": the checkpoint holds the fine fields and the noise coordinates";
}

TEST(Upres, AFineFlameCannotOutliveItsFuel)
{
    // Fire at factor 2 with the fuel shut off after frame 3: the fine grid burns by the coarse rules
    // on its own fuel (never topped up), so it makes no fuel and its flame goes out with the burning.
    Scene sc = test::smallPlume(12);
    sc.fire.enabled = true;
    sc.sources[0].fuel = 3.f;
    sc.sources[0].temperature = 1200.f;
    sc.sources[0].endFrame = 3;
    sc.gas.upres.enabled = true;
    SmokeSolver solver(sc);
    const GridSpec& fine = solver.upres()->fineGrid();
    const WaveletTurbulence& w = solver.upres()->fields();
    double peakFlame = 0.0, lastFuel = 0.0, mostGain = 0.0;
    std::vector<double> flame;
    runFrames(&solver, 40, [&](int frame) {
        const double fineFuel = volumeIntegral(fine, w.fuel());
        flame.push_back(volumeIntegral(fine, w.flame()));
        peakFlame = std::max(peakFlame, flame.back());
        // Once the source is off the fine fuel only burns: it may not grow, but for the fine
        // MacCormack advection's own error.
        if (frame > 3) {
            mostGain = std::max(mostGain, fineFuel / lastFuel - 1.0);
            EXPECT_LT(fineFuel, 1.001 * lastFuel + 1e-12) << "frame " << frame << ": no fuel is made (measured 0)";
        }
        lastFuel = fineFuel;
    });
    std::printf("fine fuel after the source: largest gain in a frame %.3g\n", mostGain);
    // What fuel is left has risen and cooled below ignition: the flames, coarse and fine, are out.
    std::printf("fine flame: peak %.3g, at frame 40 %.3g; coarse at frame 40 %.3g\n", peakFlame, flame.back(),
                volumeIntegral(sc.grid, solver.flame()));
    EXPECT_LT(flame.back(), 0.02 * peakFlame) << "the fine flame died with the burning";
}

}  // namespace
}  // namespace stoke
