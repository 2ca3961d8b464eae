#include "solver/liquid/liquid_solver.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <istream>
#include <ostream>

#include "solver/core/errors.h"
#include "solver/core/parallel.h"
#include "solver/liquid/collider_liquid_emission.h"
#include "solver/liquid/flip_transfer.h"
#include "solver/liquid/liquid_checkpoint.h"
#include "solver/liquid/liquid_seeding.h"
#include "solver/liquid/liquid_surface.h"
#include "solver/step/forces.h"
#include "solver/liquid/velocity_extrapolation.h"

namespace stoke {
namespace {

}  // namespace

LiquidSolver::LiquidSolver(const Scene& scene)
    : mScene(scene), mColliders(makeColliders(scene)), mVel(scene.grid), mVelBefore(scene.grid),
      mSolidVelocity(scene.grid), mWeights(scene.grid), mPressureSolver(scene.grid)
{
    const GridSpec& g = scene.grid;
    mPressure.resize(g.nx, g.ny, g.nz, 0.f);
    voxelizeColliders(g, mColliders, &mFlags, &mSolidVelocity);
    for (const auto& c : mColliders) mCollidersMove |= c->moves();
    mNextId = seedLiquidRegions(scene, mFlags, &mParticles);
    mVolumeParticles = mParticles.size();
    // Liquid that only emitters bring: its first few scattered particles would measure a volume
    // per particle many times too large.
    if (mParticles.empty()) mVolumePerParticle = liquidNominalVolumePerParticle(scene);
    if (scene.liquid.whitewater.enabled) mWhitewater = std::make_unique<Whitewater>(scene.liquid.whitewater);
}

void LiquidSolver::whitewater(const StepContext& c)
{
    if (!mWhitewater) return;
    mWhitewater->step(mScene.grid, mFlags, mVel, mPhi, mScene.gravity, mScene.boundary, mColliders, c.dt, mStep);
}

float LiquidSolver::speedBound(int frame) const
{
    double best = 0.0;
    const size_t n = mParticles.size();
    constexpr size_t kChunk = 16384;
    best = parallelMax(int((n + kChunk - 1) / kChunk), [&](int c) {
        double m = 0.0;
        for (size_t p = size_t(c) * kChunk, e = std::min(n, p + kChunk); p < e; ++p)
            m = std::max(m, double(mParticles.vx[p]) * mParticles.vx[p] + double(mParticles.vy[p]) * mParticles.vy[p] +
                                double(mParticles.vz[p]) * mParticles.vz[p]);
        return m;
    });
    return liquidSpeedBound(mScene, mColliders, std::sqrt(best), frame);
}

float liquidSpeedBound(const Scene& scene, const std::vector<std::unique_ptr<Collider>>& colliders,
                       double fastestParticle, int frame)
{
    double best = fastestParticle;
    for (const LiquidSource& s : scene.liquid.sources)
        if (frame >= s.startFrame && frame <= s.endFrame) best = std::max(best, double(length(s.velocity)));
    for (const ColliderSpec& c : scene.colliders)
        if (c.emit && c.emit->liquid && frame >= c.emit->liquid->startFrame && frame <= c.emit->liquid->endFrame)
            best = std::max(best, double(length(c.emit->liquid->velocity)));
    bool move = false;
    for (const auto& c : colliders) move = move || c->moves();
    if (move) {
        const double fps = scene.time.fps, cfl = std::max(1.0, double(scene.time.cfl));
        for (const auto& c : colliders)
            best = std::max(best, cfl * double(c->maxSpeed((frame - 1) / fps, frame / fps)));
    }
    // Gravity accelerates the liquid during the substep: a falling column gains g dt.
    return float(best + double(length(scene.gravity)) * scene.frameSeconds() / std::max(1, scene.time.maxSubsteps));
}

void LiquidSolver::emitSources(int frame)
{
    const GridSpec& g = mScene.grid;
    const int ppc = mScene.liquid.particlesPerCell;
    for (size_t s = 0; s < mScene.liquid.sources.size(); ++s) {
        const LiquidSource& src = mScene.liquid.sources[s];
        if (frame < src.startFrame || frame > src.endFrame) continue;
        // Particles in the source take its velocity; source cells with too few get new ones.
        const size_t n = mParticles.size();
        parallelForChunks(n, kParticleChunk, [&](size_t b, size_t e) {
            for (size_t p = b; p < e; ++p) {
                const Vec3 x(mParticles.px[p], mParticles.py[p], mParticles.pz[p]);
                if (src.shape.signedDistance(x) < 0.f) {
                    mParticles.vx[p] = src.velocity.x;
                    mParticles.vy[p] = src.velocity.y;
                    mParticles.vz[p] = src.velocity.z;
                }
            }
        });
        mBins.build(g, mParticles);
        const std::vector<uint32_t>& count = mBins.count;
        int lo[3], hi[3];
        liquidSourceCells(g, src.shape, lo, hi);
        for (int k = lo[2]; k <= hi[2]; ++k)
            for (int j = lo[1]; j <= hi[1]; ++j)
                for (int i = lo[0]; i <= hi[0]; ++i) {
                    const size_t cell = mFlags.index(i, j, k);
                    if (isSolid(mFlags[cell]) || count[cell] >= uint32_t(ppc / 2)) continue;
                    if (src.shape.signedDistance(g.cellCentreWorld(i, j, k)) >= 0.f) continue;
                    for (int m = 0; m < ppc; ++m) {
                        const uint32_t salt = liquidEmitSalt(mStep, s) + uint32_t(m);
                        const Vec3 p =
                            g.origin +
                            Vec3(float(i) + liquidUniform(uint32_t(cell), salt * 3, mScene.liquid.seed),
                                 float(j) + liquidUniform(uint32_t(cell), salt * 3 + 1, mScene.liquid.seed),
                                 float(k) + liquidUniform(uint32_t(cell), salt * 3 + 2, mScene.liquid.seed)) *
                                g.dx;
                        mParticles.push(p.x, p.y, p.z, src.velocity.x, src.velocity.y, src.velocity.z, mNextId++);
                        ++mVolumeParticles;
                    }
                }
    }
}

void LiquidSolver::advectParticles(const StepContext& ctx)
{
    const float dt = ctx.dt;
    const GridSpec& g = mScene.grid;
    const Vec3 lo = g.origin, hi = g.maxCorner();
    const float eps = 1e-3f * g.dx;
    const size_t n = mParticles.size();
    std::vector<uint8_t> gone(n, 0);
    parallelForChunks(n, kParticleChunk, [&](size_t b, size_t e) {
        for (size_t p = b; p < e; ++p) {
            Vec3 x(mParticles.px[p], mParticles.py[p], mParticles.pz[p]);
            // RK2 (midpoint) through the projected, extrapolated grid velocity.
            const Vec3 mid = x + sampleMac(g, mVel, x) * (0.5f * dt);
            x = x + sampleMac(g, mVel, mid) * dt;
            // Out of solids along the distance gradient.
            for (const auto& col : mColliders) {
                const float d = col->signedDistance(x);
                if (d >= 0.f) continue;
                const float hh = 0.5f * g.dx;
                Vec3 grad(col->signedDistance(x + Vec3(hh, 0, 0)) - col->signedDistance(x - Vec3(hh, 0, 0)),
                          col->signedDistance(x + Vec3(0, hh, 0)) - col->signedDistance(x - Vec3(0, hh, 0)),
                          col->signedDistance(x + Vec3(0, 0, hh)) - col->signedDistance(x - Vec3(0, 0, hh)));
                const float len = length(grad);
                if (len > 0.f) x = x + grad * ((-d + eps) / len);
            }
            // Walls hold the liquid; open faces let it go.
            for (int a = 0; a < 3; ++a) {
                const bool openLo = mScene.boundary.faces[size_t(2 * a)].type == BoundaryType::Open;
                const bool openHi = mScene.boundary.faces[size_t(2 * a + 1)].type == BoundaryType::Open;
                if (x[a] < lo[a] + eps) {
                    if (openLo) gone[p] = 1;
                    x[a] = lo[a] + eps;
                }
                if (x[a] > hi[a] - eps) {
                    if (openHi) gone[p] = 1;
                    x[a] = hi[a] - eps;
                }
            }
            mParticles.px[p] = x.x;
            mParticles.py[p] = x.y;
            mParticles.pz[p] = x.z;
        }
    });
    for (uint8_t g0 : gone) mVolumeParticles -= g0;
    mParticles.removeFlagged(gone);
}

void LiquidSolver::reseed(const StepContext&)
{
    const GridSpec& g = mScene.grid;
    const uint32_t ppc = uint32_t(mScene.liquid.particlesPerCell);
    mBins.build(g, mParticles);  // the particles have moved since p2g
    std::vector<uint32_t>& count = mBins.count;
    // Crowded cells (over twice the seeding density, where the flow converges) keep their first
    // 2 ppc particles (a cell's bin is in particle order).
    std::vector<uint8_t> drop(mParticles.size(), 0);
    const size_t dropped = size_t(deterministicSum(g.nz, [&](int k) {
        double n = 0.0;
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const size_t c = mBins.cell(i, j, k);
                for (uint32_t m = 2 * ppc; m < count[c]; ++m, n += 1.0) drop[mBins.order[mBins.start[c] + m]] = 1;
                count[c] = std::min(count[c], 2 * ppc);
            }
        return n;
    }));
    if (dropped) mParticles.removeFlagged(drop);
    // Sparse cells deep in the liquid (all six neighbours liquid, under half the density) are
    // topped up to ppc with the grid's velocity (and, for APIC, no affine part), so the surface
    // does not open holes inside. How many each cell gets first, then the new particles in cell
    // order, each from its cell, its number and the step alone: the same for any thread count.
    std::vector<uint32_t> need(g.cellCount(), 0);
    parallelFor(g.nz - 2, [&](int k0) {
        const int k = k0 + 1;
        for (int j = 1; j + 1 < g.ny; ++j)
            for (int i = 1; i + 1 < g.nx; ++i) {
                const size_t c = mFlags.index(i, j, k);
                if (count[c] * 2 >= ppc || !isFluid(mFlags[c]) || isSolid(mFlags[c])) continue;
                bool deep = true;
                for (size_t nb : {c - 1, c + 1, c - size_t(g.nx), c + size_t(g.nx), c - size_t(g.nx) * size_t(g.ny),
                                  c + size_t(g.nx) * size_t(g.ny)})
                    deep = deep && isFluid(mFlags[nb]) && !isSolid(mFlags[nb]) && count[nb] > 0;
                if (deep) need[c] = ppc - count[c];
            }
    });
    std::vector<size_t> first(g.cellCount());
    size_t total = mParticles.size();
    for (size_t c = 0; c < g.cellCount(); ++c) {
        first[c] = total;
        total += need[c];
    }
    if (total == mParticles.size()) return;
    mParticles.resize(total);
    const uint32_t id0 = mNextId;
    mNextId += uint32_t(total - first[0]);
    parallelFor(g.nz, [&](int k) {
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const size_t c = mFlags.index(i, j, k);
                for (uint32_t m = count[c]; m < count[c] + need[c]; ++m) {
                    const uint32_t salt = liquidReseedSalt(mStep) + m * 3;
                    const Vec3 x =
                        g.origin + Vec3(float(i) + liquidUniform(uint32_t(c), salt, mScene.liquid.seed + 1),
                                        float(j) + liquidUniform(uint32_t(c), salt + 1, mScene.liquid.seed + 1),
                                        float(k) + liquidUniform(uint32_t(c), salt + 2, mScene.liquid.seed + 1)) *
                                       g.dx;
                    const size_t n = first[c] + (m - count[c]);
                    mParticles.set(n, x, sampleMac(g, mVel, x), id0 + uint32_t(n - first[0]));
                }
            }
    });
}

SubstepReport LiquidSolver::step(float dt, double timeEnd, int frame)
{
    SubstepReport report;
    report.dt = dt;
    mSurfaceValid = false;
    const StepContext ctx{dt, timeEnd, frame, &report};
    runStages(liquidStages(), mScene, static_cast<LiquidStageOps&>(*this), ctx, &report.ms);
    report.particles = mParticles.size();
    ++mStep;
    return report;
}

void LiquidSolver::sources(const StepContext& c)
{
    if (mCollidersMove)
        for (const auto& col : mColliders) col->update(c.timeEnd, double(c.dt));
    // Every substep: the classification below overwrites the flags of the cells that are not solid.
    voxelizeColliders(mScene.grid, mColliders, &mFlags, &mSolidVelocity);
    emitSources(c.frame);
    mVolumeParticles += emitColliderLiquid(mScene, mColliders, mFlags, c.frame, c.timeEnd, c.dt, &mNextId, &mParticles);
}

void LiquidSolver::p2g(const StepContext&)
{
    // The particles stay where they are until the advance: classify and surface read these bins too.
    mBins.build(mScene.grid, mParticles);
    particlesToGrid(mScene.grid, mParticles, mBins, &mVel, &mWeights, mScene.liquid.method == LiquidMethod::Apic);
}

void LiquidSolver::classify(const StepContext&) { classifyLiquidCells(mScene.grid, mBins, &mFlags); }

void LiquidSolver::extrapolate(const StepContext&) { extrapolateVelocity(mFlags, kLiquidExtrapolationLayers, &mVel); }

void LiquidSolver::gravity(const StepContext& c)
{
    mVelBefore = mVel;
    // On every face: the air's faces are overwritten by the extrapolation after the projection.
    addGravity(mScene.gravity, c.dt, &mVel);
}

void LiquidSolver::surface(const StepContext&)
{
    const GridSpec& g = mScene.grid;
    mTargetDivergence.resize(g.nx, g.ny, g.nz, 0.f);
    // The ghost-fluid free surface reads the level set within about a cell of the surface, and so
    // does the volume (a smoothed Heaviside a cell wide): each substep measures the drift from the
    // seeded volume per particle and prescribes the divergence that takes it back.
    buildLiquidSurface(g, mBins, mScene.liquid.surfaceRadius, mScene.liquid.surfaceSmoothing, g.dx, &mPhi);
    if (!mParticles.empty()) {
        mVolumeDivergence =
            volumeControlDivergence(stoke::liquidVolume(g, mPhi), mVolumeParticles, &mVolumePerParticle);
    }
    parallelFor(g.nz, [&](int k) {
        const size_t b = size_t(k) * g.nx * g.ny, e = b + size_t(g.nx) * g.ny;
        for (size_t c = b; c < e; ++c)
            mTargetDivergence[c] = isFluid(mFlags[c]) && !isSolid(mFlags[c]) ? mVolumeDivergence : 0.f;
    });
}

void LiquidSolver::project(const StepContext& c)
{
    c.report->pressure = mPressureSolver.project(mScene.pressure, mFlags, mScene.boundary, mSolidVelocity, c.dt,
                                                 &mVel, &mPressure, &mTargetDivergence, &mPhi);
}

void LiquidSolver::extrapolateProjected(const StepContext&)
{
    extrapolateVelocity(mFlags, kLiquidExtrapolationLayers, &mVel);
    enforceBoundaryVelocity(mFlags, mScene.boundary, mSolidVelocity, &mVel);
}

void LiquidSolver::g2p(const StepContext&)
{
    if (mScene.liquid.method == LiquidMethod::Apic)
        gridToParticlesApic(mScene.grid, mVel, &mParticles);
    else
        gridToParticles(mScene.grid, mVelBefore, mVel, mScene.liquid.flipRatio, &mParticles);
}

void LiquidSolver::checkWrites(int frame, StageId stage, unsigned writes) const
{
    if (!(writes & kWritesParticles)) return;
    for (const auto* a :
         {&mParticles.px, &mParticles.py, &mParticles.pz, &mParticles.vx, &mParticles.vy, &mParticles.vz})
        for (size_t p = 0; p < a->size(); ++p)
            if (!std::isfinite((*a)[p])) throw SimulationError(invalidParticleMessage(frame, stage, mParticles.id[p]));
}

double LiquidSolver::maxDivergence() const
{
    return stoke::maxDivergence(mScene.grid, mFlags, mVel, mTargetDivergence.size() ? &mTargetDivergence : nullptr);
}

const Array3f& LiquidSolver::liquidSurface() const
{
    if (!mSurfaceValid) {
        buildLiquidSurface(mScene.grid, mParticles, mScene.liquid.surfaceRadius, mScene.liquid.surfaceSmoothing,
                           3.f * mScene.grid.dx, &mSurface);
        mSurfaceValid = true;
    }
    return mSurface;
}

double LiquidSolver::liquidVolume() const
{
    // The same field the volume control measures (a band of one cell): the figure it holds.
    Array3f phi;
    buildLiquidSurface(mScene.grid, mParticles, mScene.liquid.surfaceRadius, mScene.liquid.surfaceSmoothing,
                       mScene.grid.dx, &phi);
    return stoke::liquidVolume(mScene.grid, phi);
}

void LiquidSolver::restore(const SolverState& state, const EmberSystem*)
{
    mVel = state.velocity;
    mPressure = state.pressure;
    mStep = state.stepIndex;
    mSurfaceValid = false;
}

void LiquidSolver::writeExtra(std::ostream& os) const
{
    writeLiquidState(os, mParticles, {mNextId, mVolumePerParticle, mVolumeParticles});
    if (mWhitewater) mWhitewater->write(os);
}

void LiquidSolver::readExtra(std::istream& is, const std::string& path)
{
    LiquidCounters c;
    readLiquidState(is, path, &mParticles, &c);
    mNextId = c.nextId;
    mVolumePerParticle = c.volumePerParticle;
    mVolumeParticles = c.volumeParticles;
    if (mWhitewater) mWhitewater->read(is, path);
    mSurfaceValid = false;
}

}  // namespace stoke
