// The device liquid solver: the operations of the liquid stage list (solver/liquid/liquid_stages.h)
// as kernels; the stage runner drains the queue after each (finishStage) so its time is its own.
#include "solver/cl/cl_liquid_solver.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <istream>
#include <limits>
#include <numeric>
#include <ostream>
#include <stdexcept>

#include "kernels/params.h"
#include "solver/core/errors.h"
#include "solver/core/parallel.h"
#include "solver/liquid/liquid_checkpoint.h"
#include "solver/liquid/liquid_seeding.h"
#include "solver/liquid/liquid_solver.h"
#include "solver/liquid/collider_liquid_emission.h"
#include "solver/liquid/liquid_surface.h"
#include "solver/step/pressure.h"

namespace stoke {
namespace {

StokeLiquidGrid gridArg(const GridSpec& g) { return {g.origin.x, g.origin.y, g.origin.z, g.dx}; }

ClBytes shapeBuffer(ClRuntime& rt, const std::vector<StokeShape>& shapes)
{
    ClBytes b(rt, std::max<size_t>(1, shapes.size()) * sizeof(StokeShape));
    if (!shapes.empty())
        rt.queue().enqueueWriteBuffer(b.get(), CL_TRUE, 0, shapes.size() * sizeof(StokeShape), shapes.data());
    return b;
}

// A primitive collider's shape in its own frame and its pose (the identity for a static one); null
// for a mesh collider, which the device reads as a sampled distance.
const Shape* primitiveShape(const Collider& c, RigidPose* pose)
{
    if (const auto* s = dynamic_cast<const ShapeCollider*>(&c)) {
        *pose = RigidPose{};
        return &s->shape();
    }
    if (const auto* k = dynamic_cast<const KeyframedCollider*>(&c)) {
        *pose = k->pose();
        return &k->shape();
    }
    return nullptr;
}

}  // namespace

ClLiquidSolver::ClLiquidSolver(const Scene& scene, int deviceIndex) : mScene(scene)
{
    if (!scene.liquid.enabled) throw SimulationError("ClLiquidSolver runs liquid scenes only (\"" + scene.path + "\")");
    if (scene.liquid.whitewater.enabled) mWhitewater = std::make_unique<Whitewater>(scene.liquid.whitewater);
    const GridSpec& g = scene.grid;
    mColliders = makeColliders(scene);
    // Primitives, static or keyframed, are measured exactly on the device (their local shape and
    // pose); mesh colliders, static or skinned, through their distance sampled at cell centres.
    std::vector<StokeShape> colliderShapes;
    for (const auto& c : mColliders) {
        mCollidersMove = mCollidersMove || c->moves();
        RigidPose pose;
        if (const Shape* shape = primitiveShape(*c, &pose))
            colliderShapes.push_back(shape->block());
        else
            mSampledColliders = true;
    }
    mRt = std::make_unique<ClRuntime>(deviceIndex);
    try {
        mReducer = std::make_unique<ClReducer>(*mRt);
        voxelizeColliders(g, mColliders, &mFlags, &mHostSolid);
        LiquidParticles seeded;
        mNextId = seedLiquidRegions(scene, mFlags, &seeded);
        mVolumeParticles = seeded.size();
        if (seeded.empty()) mVolumePerParticle = liquidNominalVolumePerParticle(scene);  // as LiquidSolver
        const bool apic = scene.liquid.method == LiquidMethod::Apic;
        mParticles = std::make_unique<ClLiquidParticles>(*mRt, g, apic);
        mParticles->upload(seeded);

        const size_t n = g.cellCount();
        // Host views first: on a CPU device the buffers below are made over them (one copy).
        mHostVel.resize(g);
        mHostPressure.resize(g.nx, g.ny, g.nz);
        mHostTarget.resize(g.nx, g.ny, g.nz);
        mFlagsDev = ClBytes(*mRt, n, mFlags.data());
        mFlagsDev.upload(*mRt, mFlags.data());
        size_t faces = 0;
        for (int a = 0; a < 3; ++a) faces = std::max(faces, faceCount(g, a));
        mKnown = ClBytes(*mRt, faces);
        mSolid = ClMac(*mRt, g, &mHostSolid);
        mSolid.upload(*mRt, mHostSolid);
        mVel = ClMac(*mRt, g, &mHostVel);
        for (ClMac* m : {&mVelBefore, &mScratch, &mFaceScale}) *m = ClMac(*mRt, g);
        for (ClMac* m : {&mVel, &mVelBefore, &mScratch, &mFaceScale})
            for (int a = 0; a < 3; ++a) m->component(a).fill(*mRt, 0.f);
        mPressure = ClFloats(*mRt, n, mHostPressure.data());
        mTarget = ClFloats(*mRt, n, mHostTarget.data());
        for (ClFloats* f : {&mPhi, &mPhi2, &mHeaviside, &mExtraDiagonal}) *f = ClFloats(*mRt, n);
        for (ClFloats* f : {&mPressure, &mPhi, &mPhi2, &mHeaviside, &mExtraDiagonal, &mTarget}) f->fill(*mRt, 0.f);
        mWant = ClBuffer<uint32_t>(*mRt, n);
        mRank = ClBuffer<uint32_t>(*mRt, n);
        mFirst = ClBuffer<uint32_t>(*mRt, 1);
        mColliderCount = int(colliderShapes.size());
        mColliderPhi = ClFloats(*mRt, n);
        mColliderPhi.fill(*mRt, 1.f);
        const size_t poseBytes = mRt->info().fp64 ? sizeof(double) : sizeof(float);
        mColliderPoses = ClBytes(*mRt, std::max(1, mColliderCount) * STOKE_POSE_REALS * poseBytes);
        uploadColliders();
        mColliderShapes = shapeBuffer(*mRt, colliderShapes);
        for (const LiquidSource& s : scene.liquid.sources)
            mSourceShapes.push_back(shapeBuffer(*mRt, {s.shape.block()}));
        for (int f = 0; f < 6; ++f)
            if (scene.boundary.faces[size_t(f)].type == BoundaryType::Open) mOpenFaces |= 1 << f;

        ClDefines d = gridDefines(g);
        d.set("STOKE_PF", mParticles->floats()).set("STOKE_APIC", apic ? 1 : 0);
        mProgram = std::make_unique<ClProgram>(
            *mRt, std::vector<std::string>{"params.h", "random.h", "shape_distance.h", "flip.cl", "liquid_surface.cl"},
            d);
        const char* axes = "uvw";
        for (int a = 0; a < 3; ++a) {
            const std::string s(1, axes[a]);
            mP2g[a] = mProgram->kernel(((mRt->rows() ? "p2g_phase_" : "p2g_") + s).c_str());
            mExtrapolateInit[a] = mProgram->kernel(("extrapolate_init_" + s).c_str());
            mExtrapolateLayer[a] = mProgram->kernel(("extrapolate_layer_" + s).c_str());
            mGhostFaces[a] = mProgram->kernel(("ghost_faces_" + s).c_str());
        }
        if (mRt->rows()) mP2gNormalise = mProgram->kernel("p2g_normalise");
        mMarkLiquid = mProgram->kernel("mark_liquid");
        mAddConstant = mProgram->kernel("add_constant");
        mGridToParticles = mProgram->kernel("grid_to_particles");
        mAdvect = mProgram->kernel("advect_particles");
        mEmitVelocity = mProgram->kernel("emit_velocity");
        mEmitCells = mProgram->kernel("emit_cells");
        mEmitParticles = mProgram->kernel("emit_particles");
        mReseedCells = mProgram->kernel("reseed_cells");
        mReseedParticles = mProgram->kernel("reseed_particles");
        mInvalid = mProgram->kernel("particles_invalid");
        mParticleSpeed = mProgram->kernel("particle_speed");
        mSurfaceGather = mProgram->kernel("surface_gather");
        mSurfaceSmooth = mProgram->kernel("surface_smooth");
        mSurfaceFinish = mProgram->kernel("surface_finish");
        mGhostCells = mProgram->kernel("ghost_cells");
        mPressureSolver = std::make_unique<ClPressure>(*mRt, *mReducer, g, mFlags, scene.boundary);
        mRt->finish();
    } catch (const cl::Error& e) {
        rethrowClError(e, "setting up the liquid solver for \"" + scene.path + "\"");
    }
}

ClLiquidSolver::~ClLiquidSolver() = default;

void ClLiquidSolver::uploadColliders()
{
    // Each primitive's pose as KeyframedCollider::signedDistance reads it (identity for a static
    // one), in the device's stoke_real.
    std::vector<double> poses;
    for (const auto& c : mColliders) {
        RigidPose pose;
        if (!primitiveShape(*c, &pose)) continue;
        const double minScale = std::min({std::fabs(pose.scale.x), std::fabs(pose.scale.y), std::fabs(pose.scale.z)});
        double p[STOKE_POSE_REALS] = {};
        const double t[3] = {pose.translate.x, pose.translate.y, pose.translate.z};
        const double sc[3] = {pose.scale.x, pose.scale.y, pose.scale.z};
        for (int a = 0; a < 3; ++a) {
            p[STOKE_POSE_T + a] = t[a];
            p[STOKE_POSE_S + a] = sc[a];
        }
        p[STOKE_POSE_Q] = pose.rotate.w;
        p[STOKE_POSE_Q + 1] = pose.rotate.x;
        p[STOKE_POSE_Q + 2] = pose.rotate.y;
        p[STOKE_POSE_Q + 3] = pose.rotate.z;
        p[STOKE_POSE_MIN_SCALE] = minScale;
        poses.insert(poses.end(), p, p + STOKE_POSE_REALS);
    }
    if (!poses.empty()) {
        if (mRt->info().fp64) {
            mRt->queue().enqueueWriteBuffer(mColliderPoses.get(), CL_TRUE, 0, poses.size() * sizeof(double),
                                            poses.data());
        } else {
            const std::vector<float> f(poses.begin(), poses.end());
            mRt->queue().enqueueWriteBuffer(mColliderPoses.get(), CL_TRUE, 0, f.size() * sizeof(float), f.data());
        }
    }
    if (!mSampledColliders) return;
    // The mesh colliders' distance at the cell centres of their cell boxes grown by two cells
    // (what a particle's push-out and its gradient stencil can read); beyond, the margin.
    const GridSpec& g = mScene.grid;
    constexpr int kMargin = 2;
    mHostColliderPhi.resize(g.nx, g.ny, g.nz);
    std::fill(mHostColliderPhi.data(), mHostColliderPhi.data() + mHostColliderPhi.size(), float(kMargin) * g.dx);
    for (const auto& c : mColliders) {
        RigidPose pose;
        if (primitiveShape(*c, &pose)) continue;
        int lo[3], hi[3];
        c->cellBounds(g, lo, hi);
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::max(0, lo[a] - kMargin);
            hi[a] = std::min(g.count(a) - 1, hi[a] + kMargin);
        }
        if (lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2]) continue;
        parallelFor(hi[2] - lo[2] + 1, [&](int kk) {
            const int k = lo[2] + kk;
            for (int j = lo[1]; j <= hi[1]; ++j)
                for (int i = lo[0]; i <= hi[0]; ++i) {
                    float& d = mHostColliderPhi(i, j, k);
                    d = std::min(d, c->signedDistance(g.cellCentreWorld(i, j, k)));
                }
        });
    }
    mColliderPhi.upload(*mRt, mHostColliderPhi.data());
}

void ClLiquidSolver::invalidateHost()
{
    mHostParticlesValid = mHostVelValid = mHostPressureValid = mSurfaceValid = false;
}

float ClLiquidSolver::speedBound(int frame) const
{
    const size_t n = mParticles->size();
    double fastest = 0.0;
    if (n) {
        if (mSpeed.count() < mParticles->capacity()) mSpeed = ClFloats(*mRt, mParticles->capacity());
        mParticles->launchItems(mParticleSpeed, n, mParticles->data().get(), cl_uint(mParticles->capacity()),
                                cl_uint(n), mSpeed.get());
        fastest = mReducer->maxAbs(mSpeed, n);
    }
    return liquidSpeedBound(mScene, mColliders, fastest, frame);
}

void ClLiquidSolver::emitSources(int frame)
{
    const GridSpec& g = mScene.grid;
    const StokeLiquidGrid ga = gridArg(g);
    const uint32_t ppc = uint32_t(mScene.liquid.particlesPerCell);
    ClLiquidParticles& P = *mParticles;
    for (size_t s = 0; s < mScene.liquid.sources.size(); ++s) {
        const LiquidSource& src = mScene.liquid.sources[s];
        if (frame < src.startFrame || frame > src.endFrame) continue;
        // Every particle's cell counted, as the CPU does before each source.
        P.sort(std::numeric_limits<uint32_t>::max());
        mBinsValid = true;
        P.launchItems(mEmitVelocity, P.size(), P.data().get(), cl_uint(P.capacity()), cl_uint(P.size()),
                      mSourceShapes[s].get(), src.velocity.x, src.velocity.y, src.velocity.z);
        int lo[3], hi[3];
        liquidSourceCells(g, src.shape, lo, hi);
        if (hi[0] < lo[0] || hi[1] < lo[1] || hi[2] < lo[2]) continue;
        const int i0 = lo[0], j0 = lo[1], k0 = lo[2];
        const int bx = hi[0] - lo[0] + 1, by = hi[1] - lo[1] + 1, bz = hi[2] - lo[2] + 1;
        const cl_uint boxCells = cl_uint(bx * by * bz);
        P.launchItems(mEmitCells, boxCells, mSourceShapes[s].get(), i0, j0, k0, bx, by, boxCells, P.cellCount().get(),
                      mFlagsDev.get(), cl_uint(ppc / 2), ga, mWant.get());
        const uint32_t cells = P.scan(mWant, boxCells, &mRank);
        if (cells == 0) continue;
        const size_t added = size_t(cells) * ppc, n0 = P.size();
        P.reserve(n0 + added);
        const uint32_t saltBase = liquidEmitSalt(mStep, s);
        P.launchItems(mEmitParticles, boxCells, P.data().get(), P.ids().get(), cl_uint(P.capacity()), cl_uint(n0),
                      cl_uint(mNextId), i0, j0, k0, bx, by, boxCells, mWant.get(), mRank.get(), cl_uint(ppc), saltBase,
                      cl_uint(mScene.liquid.seed), ga, src.velocity.x, src.velocity.y, src.velocity.z);
        P.grow(n0 + added);
        mNextId += uint32_t(added);
        mVolumeParticles += added;
        mBinsValid = false;
    }
}

void ClLiquidSolver::extrapolateFaces(ClMac* vel)
{
    const GridSpec& g = mScene.grid;
    for (int a = 0; a < 3; ++a) {
        const cl::NDRange faces = mRt->samples(g.nx + (a == 0), g.ny + (a == 1), g.nz + (a == 2));
        launch(*mRt, mExtrapolateInit[a], faces, mFlagsDev.get(), mKnown.get());
        for (int layer = 1; layer <= kLiquidExtrapolationLayers; ++layer)
            launch(*mRt, mExtrapolateLayer[a], faces, vel->component(a).get(), mKnown.get(), cl_int(layer));
    }
}

void ClLiquidSolver::p2g(const StepContext&)
{
    const GridSpec& g = mScene.grid;
    const StokeLiquidGrid ga = gridArg(g);
    ClLiquidParticles& P = *mParticles;
    if (!mBinsValid) P.sort(std::numeric_limits<uint32_t>::max());
    mBinsValid = true;
    for (int a = 0; a < 3; ++a) {
        ClFloats& sum = mVel.component(a);
        ClFloats& weight = mScratch.component(a);
        if (!mRt->rows()) {
            launch(*mRt, mP2g[a], faceRange(g, a), P.data().get(), cl_uint(P.capacity()), P.cellStart().get(),
                   P.cellCount().get(), ga, sum.get(), weight.get());
            continue;
        }
        // The scatter in nine launches of cell rows three apart (kernels/flip.cl).
        sum.fill(*mRt, 0.f);
        weight.fill(*mRt, 0.f);
        const cl::NDRange rows(size_t((g.ny + 2) / 3), size_t((g.nz + 2) / 3));
        for (int py = 0; py < 3; ++py)
            for (int pz = 0; pz < 3; ++pz)
                launch(*mRt, mP2g[a], rows, P.data().get(), cl_uint(P.capacity()), P.cellStart().get(),
                       P.cellCount().get(), ga, sum.get(), weight.get(), cl_int(py), cl_int(pz));
        launch(*mRt, mP2gNormalise, cl::NDRange(faceCount(g, a)), sum.get(), weight.get());
    }
}

double ClLiquidSolver::buildSurface()
{
    // buildLiquidSurface with a band of one cell (what the free surface and the volume read).
    const GridSpec& g = mScene.grid;
    const StokeLiquidGrid ga = gridArg(g);
    const float band = g.dx;
    const SurfaceKernel sk = surfaceKernel(g, mScene.liquid.surfaceRadius, band);
    ClLiquidParticles& P = *mParticles;
    launch(*mRt, mSurfaceGather, cellRange(g), P.data().get(), cl_uint(P.capacity()), P.cellStart().get(),
           P.cellCount().get(), ga, sk.radius, sk.kernelRadius, band, cl_int(sk.reachCells), mPhi.get());
    for (int pass = 0; pass < mScene.liquid.surfaceSmoothing; ++pass) {
        launch(*mRt, mSurfaceSmooth, cellRange(g), mPhi.get(), band, mPhi2.get());
        mPhi.swap(mPhi2);
    }
    launch(*mRt, mSurfaceFinish, cl::NDRange(g.cellCount()), mPhi.get(), band, g.dx, mHeaviside.get());
    return mReducer->sum(mHeaviside, g.cellCount()) * double(g.dx) * g.dx * g.dx;
}

void ClLiquidSolver::reseed(const StepContext&)
{
    // LiquidSolver::reseed: crowded cells keep their lowest 2 ppc ids (the sort's cap), sparse deep
    // cells are topped up to ppc at the grid's velocity, with ids in cell order.
    const GridSpec& g = mScene.grid;
    const StokeLiquidGrid ga = gridArg(g);
    const uint32_t ppc = uint32_t(mScene.liquid.particlesPerCell);
    ClLiquidParticles& P = *mParticles;
    const size_t before = P.size();
    const ClLiquidParticles::SortResult sorted = P.sort(2 * ppc);
    mVolumeParticles -= before - sorted.binned;  // gone through open faces
    mBinsValid = true;
    launch(*mRt, mReseedCells, cellRange(g), P.cellCount().get(), mFlagsDev.get(), cl_uint(ppc), mWant.get());
    const uint32_t added = P.scan(mWant, g.cellCount(), &mRank);
    if (added == 0) return;
    const size_t n0 = P.size();
    P.reserve(n0 + added);
    launch(*mRt, mReseedParticles, cellRange(g), P.data().get(), P.ids().get(), cl_uint(P.capacity()), cl_uint(n0),
           cl_uint(mNextId), P.cellCount().get(), mWant.get(), mRank.get(), cl_uint(liquidReseedSalt(mStep)),
           cl_uint(mScene.liquid.seed + 1), mVel.u.get(), mVel.v.get(), mVel.w.get(), ga);
    P.grow(n0 + added);
    mNextId += added;
    mBinsValid = false;
}

void ClLiquidSolver::checkWrites(int frame, StageId stage, unsigned writes) const
{
    ClLiquidParticles& P = *mParticles;
    if (!(writes & kWritesParticles) || P.size() == 0) return;
    const uint32_t none = std::numeric_limits<uint32_t>::max();
    mFirst.upload(*mRt, &none);
    P.launchItems(mInvalid, P.size(), P.data().get(), cl_uint(P.capacity()), cl_uint(P.size()), mFirst.get());
    uint32_t first = none;
    mFirst.download(*mRt, &first);
    if (first == none) return;
    uint32_t id = 0;
    mRt->queue().enqueueReadBuffer(P.ids().get(), CL_TRUE, first * sizeof(uint32_t), sizeof(uint32_t), &id);
    throw SimulationError(invalidParticleMessage(frame, stage, id));
}

SubstepReport ClLiquidSolver::step(float dt, double timeEnd, int frame)
{
    SubstepReport report;
    report.dt = dt;
    invalidateHost();
    const StepContext ctx{dt, timeEnd, frame, &report};
    try {
        runStages(liquidStages(), mScene, static_cast<LiquidStageOps&>(*this), ctx, &report.ms);
    } catch (const cl::Error& e) {
        rethrowClError(e, "frame " + std::to_string(frame) + " of \"" + mScene.path + "\"");
    }
    report.particles = mParticles->size();
    ++mStep;
    return report;
}

void ClLiquidSolver::finishStage() { mRt->finish(); }

void ClLiquidSolver::sources(const StepContext& c)
{
    if (mCollidersMove) {
        // Posed at the substep's end, voxelised, uploaded (as the CPU liquid and ClSmokeSolver).
        for (const auto& col : mColliders) col->update(c.timeEnd, double(c.dt));
        mRt->finish();  // the host flags and solid velocities are the buffers' memory on a CPU device
        voxelizeColliders(mScene.grid, mColliders, &mFlags, &mHostSolid);
        mFlagsDev.upload(*mRt, mFlags.data());
        mSolid.upload(*mRt, mHostSolid);
        uploadColliders();
    }
    emitSources(c.frame);
    // The colliders' liquid, made on the host as the CPU solver makes it (collider_liquid_emission.h).
    LiquidParticles poured;
    const size_t n = emitColliderLiquid(mScene, mColliders, mFlags, c.frame, c.timeEnd, c.dt, &mNextId, &poured);
    if (n) {
        mParticles->append(poured);
        mVolumeParticles += n;
        mBinsValid = false;
    }
}

void ClLiquidSolver::classify(const StepContext&)
{
    launch(*mRt, mMarkLiquid, cl::NDRange(mScene.grid.cellCount()), mParticles->cellCount().get(), mFlagsDev.get());
}

void ClLiquidSolver::extrapolate(const StepContext&) { extrapolateFaces(&mVel); }

void ClLiquidSolver::gravity(const StepContext& c)
{
    const GridSpec& g = mScene.grid;
    if (mScene.liquid.method != LiquidMethod::Apic)
        for (int a = 0; a < 3; ++a) mVelBefore.component(a).copyFrom(*mRt, mVel.component(a));
    for (int a = 0; a < 3; ++a) {
        const float dv = mScene.gravity[a] * c.dt;
        if (dv != 0.f) launch(*mRt, mAddConstant, cl::NDRange(faceCount(g, a)), mVel.component(a).get(), dv);
    }
}

void ClLiquidSolver::surface(const StepContext&)
{
    if (mParticles->size())
        mVolumeDivergence = volumeControlDivergence(buildSurface(), mVolumeParticles, &mVolumePerParticle);
    else
        mPhi.fill(*mRt, mScene.grid.dx);
}

void ClLiquidSolver::project(const StepContext& c)
{
    const GridSpec& g = mScene.grid;
    launch(*mRt, mGhostCells, cellRange(g), mFlagsDev.get(), mPhi.get(), mVolumeDivergence, mExtraDiagonal.get(),
           mTarget.get());
    for (int a = 0; a < 3; ++a)
        launch(*mRt, mGhostFaces[a], faceRange(g, a), mFlagsDev.get(), mPhi.get(), mFaceScale.component(a).get());
    mFlagsDev.download(*mRt, mFlags.data());
    mPressureSolver->setFlags(mFlags);
    const ClGhostFluid ghost{&mExtraDiagonal, &mFaceScale};
    c.report->pressure =
        mPressureSolver->project(mScene.pressure, mFlagsDev, mSolid, c.dt, &mVel, &mPressure, &mTarget, &ghost);
}

void ClLiquidSolver::extrapolateProjected(const StepContext&)
{
    extrapolateFaces(&mVel);
    mPressureSolver->enforceBoundary(mFlagsDev, mSolid, &mVel);
}

void ClLiquidSolver::g2p(const StepContext&)
{
    ClLiquidParticles& P = *mParticles;
    if (!P.size()) return;
    P.launchItems(mGridToParticles, P.size(), P.data().get(), cl_uint(P.capacity()), cl_uint(P.size()), mVel.u.get(),
                  mVel.v.get(), mVel.w.get(), mVelBefore.u.get(), mVelBefore.v.get(), mVelBefore.w.get(),
                  gridArg(mScene.grid), mScene.liquid.flipRatio);
}

void ClLiquidSolver::advectParticles(const StepContext& c)
{
    ClLiquidParticles& P = *mParticles;
    if (!P.size()) return;
    P.launchItems(mAdvect, P.size(), P.data().get(), cl_uint(P.capacity()), cl_uint(P.size()), mVel.u.get(),
                  mVel.v.get(), mVel.w.get(), gridArg(mScene.grid), c.dt, mColliderShapes.get(),
                  mColliderPoses.get(), cl_int(mColliderCount), mColliderPhi.get(),
                  cl_int(mSampledColliders ? 1 : 0), cl_int(mOpenFaces), P.keys().get());
}

const MacVelocity& ClLiquidSolver::velocity() const
{
    if (!mHostVelValid) {
        mVel.download(*mRt, &mHostVel);
        mHostVelValid = true;
    }
    return mHostVel;
}

const Array3f& ClLiquidSolver::pressure() const
{
    if (!mHostPressureValid) {
        mPressure.download(*mRt, mHostPressure.data());
        mHostPressureValid = true;
    }
    return mHostPressure;
}

double ClLiquidSolver::maxDivergence() const
{
    mTarget.download(*mRt, mHostTarget.data());
    return stoke::maxDivergence(mScene.grid, mFlags, velocity(), &mHostTarget);
}

const LiquidParticles* ClLiquidSolver::liquidParticles() const
{
    if (!mHostParticlesValid) {
        mParticles->download(&mHostParticles);
        mHostParticlesValid = true;
    }
    return &mHostParticles;
}

const Array3f& ClLiquidSolver::liquidSurface() const
{
    // What a frame caches: the CPU's builder over the particles read back (band 3 cells).
    if (!mSurfaceValid) {
        buildLiquidSurface(mScene.grid, *liquidParticles(), mScene.liquid.surfaceRadius, mScene.liquid.surfaceSmoothing,
                           3.f * mScene.grid.dx, &mSurface);
        mSurfaceValid = true;
    }
    return mSurface;
}

double ClLiquidSolver::liquidVolume() const
{
    Array3f phi;
    buildLiquidSurface(mScene.grid, *liquidParticles(), mScene.liquid.surfaceRadius, mScene.liquid.surfaceSmoothing,
                       mScene.grid.dx, &phi);
    return stoke::liquidVolume(mScene.grid, phi);
}

void ClLiquidSolver::restore(const SolverState& state, const EmberSystem*)
{
    const GridSpec& g = mScene.grid;
    auto fits = [&](const Array3f& a, int ex, int ey, int ez) {
        return a.nx() == g.nx + ex && a.ny() == g.ny + ey && a.nz() == g.nz + ez;
    };
    if (!fits(state.velocity.u, 1, 0, 0) || !fits(state.velocity.v, 0, 1, 0) || !fits(state.velocity.w, 0, 0, 1) ||
        !fits(state.pressure, 0, 0, 0))
        throw std::invalid_argument("restore: the state's grid does not match the solver's");
    try {
        mVel.upload(*mRt, state.velocity);
        mPressure.upload(*mRt, state.pressure.data());
    } catch (const cl::Error& e) {
        rethrowClError(e, "restoring the liquid's velocity and pressure");
    }
    mStep = state.stepIndex;
    invalidateHost();
}

// The CPU solver's checkpoint layout (liquid_checkpoint.h), so either backend resumes the other's.
void ClLiquidSolver::whitewater(const StepContext& c)
{
    if (!mWhitewater) return;
    const GridSpec& g = mScene.grid;
    mHostPhi.resize(g.nx, g.ny, g.nz);
    mPhi.download(*mRt, mHostPhi.data());
    mFlagsDev.download(*mRt, mFlags.data());
    mWhitewater->step(g, mFlags, velocity(), mHostPhi, mScene.gravity, mScene.boundary, mColliders, c.dt, mStep);
}

void ClLiquidSolver::writeExtra(std::ostream& os) const
{
    // In id order, the CPU solver's: its reseeding keeps a crowded cell's first particles by array
    // position, which are the lowest ids only while its arrays are in id order.
    const LiquidParticles& p = *liquidParticles();
    std::vector<uint32_t> order(p.size());
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return p.id[a] < p.id[b]; });
    LiquidParticles sorted;
    const std::vector<const std::vector<float>*> from = p.floatArrays();
    const std::vector<std::vector<float>*> to = sorted.floatArrays();
    for (size_t a = 0; a < from.size(); ++a) {
        to[a]->resize(p.size());
        for (size_t n = 0; n < p.size(); ++n) (*to[a])[n] = (*from[a])[order[n]];
    }
    sorted.id.resize(p.size());
    for (size_t n = 0; n < p.size(); ++n) sorted.id[n] = p.id[order[n]];
    writeLiquidState(os, sorted, {mNextId, mVolumePerParticle, mVolumeParticles});
    if (mWhitewater) mWhitewater->write(os);
}

void ClLiquidSolver::readExtra(std::istream& is, const std::string& path)
{
    LiquidParticles p;
    LiquidCounters c;
    readLiquidState(is, path, &p, &c);
    mNextId = c.nextId;
    mVolumePerParticle = c.volumePerParticle;
    mVolumeParticles = c.volumeParticles;
    try {
        mParticles->upload(p);
    } catch (const cl::Error& e) {
        rethrowClError(e, "restoring the liquid particles from " + path);
    }
    if (mWhitewater) mWhitewater->read(is, path);
    mBinsValid = false;
    invalidateHost();
}

}  // namespace stoke
