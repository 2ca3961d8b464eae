// Device embers; see cl_embers.h. A substep's constants are EmberSystem::advance's (emberSubstep),
// so both backends integrate the same numbers.
#include "solver/cl/cl_embers.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace stoke {
namespace {
constexpr size_t kChunk = 64;  // particles per work-item of the advance and the compaction
constexpr size_t kGroup = 8;   // work-items per work-group of those two (fixed: see advance())

std::string floatDefine(float v)
{
    char b[32];
    std::snprintf(b, sizeof b, "%.9ef", double(v));
    return b;
}
}  // namespace

ClEmbers::ClEmbers(ClRuntime& rt, const GridSpec& grid, const EmberSettings& settings)
    : mRt(rt), mGrid(grid), mSettings(settings)
{
    EmberSystem check(grid, settings);  // the host's validation of the settings, with its messages
    (void)check;
    ClDefines d = gridDefines(grid);
    d.set("STOKE_DX", floatDefine(grid.dx))
        .set("STOKE_OX", floatDefine(grid.origin.x))
        .set("STOKE_OY", floatDefine(grid.origin.y))
        .set("STOKE_OZ", floatDefine(grid.origin.z))
        .set("STOKE_EMBER_CHUNK", (long long)kChunk)
        .set("STOKE_EMBER_RK3", settings.integrator == ParticleIntegrator::Rk3 ? 1 : 0);
    mProgram = std::make_unique<ClProgram>(rt, std::vector<std::string>{"random.h", "params.h", "embers.cl"}, d);
    mCount = mProgram->kernel("ember_count");
    mPrefix = mProgram->kernel("ember_prefix");
    mEmit = mProgram->kernel("ember_emit");
    mAdvance = mProgram->kernel("ember_advance");
    mCompact = mProgram->kernel("ember_compact");
    mSliceCount = ClBuffer<cl_ulong>(rt, size_t(grid.nz));
    mSliceOffset = ClBuffer<cl_ulong>(rt, size_t(grid.nz));
    mTotal = ClBuffer<cl_ulong>(rt, 1);
    mConstants = ClBytes(rt, sizeof(StokeEmberSubstep));
    reserve(1024);
}

void ClEmbers::reserve(size_t n)
{
    if (n <= mCapacity) return;
    const size_t cap = std::max(n, 2 * mCapacity);
    Arrays a, b;
    for (int f = 0; f < 9; ++f) {
        a.f[f] = ClFloats(mRt, cap);
        b.f[f] = ClFloats(mRt, cap);
        if (mSize) mRt.queue().enqueueCopyBuffer(mA.f[f].get(), a.f[f].get(), 0, 0, mSize * sizeof(float));
    }
    a.id = ClBuffer<uint32_t>(mRt, cap);
    b.id = ClBuffer<uint32_t>(mRt, cap);
    if (mSize) mRt.queue().enqueueCopyBuffer(mA.id.get(), a.id.get(), 0, 0, mSize * sizeof(uint32_t));
    const size_t chunks = (cap + kChunk - 1) / kChunk;
    mChunkCount = ClBuffer<cl_ulong>(mRt, chunks);
    mChunkOffset = ClBuffer<cl_ulong>(mRt, chunks);
    mAlive = ClBytes(mRt, cap);
    mA = std::move(a);
    mB = std::move(b);
    mCapacity = cap;
}

void ClEmbers::bind(cl::Kernel& k, int first, Arrays& a)
{
    for (int f = 0; f < 9; ++f) k.setArg(cl_uint(first + f), a.f[f].get());
    k.setArg(cl_uint(first + 9), a.id.get());
}

uint64_t ClEmbers::readTotal()
{
    cl_ulong t = 0;
    mTotal.download(mRt, &t);
    return uint64_t(t);
}

void ClEmbers::emit(const ClFloats& burned, const ClFloats& temperatureK, const ClMac& vel, uint64_t stepIndex)
{
    const EmberSettings& s = mSettings;
    const cl_ulong cap = cl_ulong(s.maxParticles);
    launch(mRt, mCount, cl::NDRange(size_t(mGrid.nz)), burned.get(), mSliceCount.get(), cl_uint(s.seed),
           cl_ulong(stepIndex), s.rate, cap);
    launch(mRt, mPrefix, cl::NDRange(1), mSliceCount.get(), mSliceOffset.get(), cl_ulong(mGrid.nz), mTotal.get());
    const size_t total = size_t(readTotal());
    const size_t room = s.maxParticles > mSize ? s.maxParticles - mSize : 0;
    const size_t kept = std::min(total, room);
    mDropped += uint64_t(total - kept);
    if (kept == 0) return;
    reserve(mSize + kept);
    cl::Kernel& k = mEmit;
    cl_uint a = 0;
    const cl::Buffer* in[] = {&burned.get(), &temperatureK.get(), &vel.u.get(), &vel.v.get(), &vel.w.get(),
                              &mSliceOffset.get()};
    for (const cl::Buffer* b : in) k.setArg(a++, *b);
    k.setArg(a++, cl_ulong(mSize));
    k.setArg(a++, cl_ulong(kept));
    k.setArg(a++, cl_uint(mNextId));
    k.setArg(a++, cl_uint(s.seed));
    k.setArg(a++, cl_ulong(stepIndex));
    k.setArg(a++, s.rate);
    k.setArg(a++, cap);
    k.setArg(a++, s.speedJitter);
    k.setArg(a++, s.lifetime);
    bind(k, int(a), mA);
    launch(mRt, k, cl::NDRange(size_t(mGrid.nz)));
    mNextId += uint32_t(kept);
    mSize += kept;
}

void ClEmbers::advance(const ClMac& vel, float ambientK, const Vec3& up, float dt)
{
    if (mSize == 0) return;
    const EmberSettings& s = mSettings;
    const StokeEmberSubstep c = emberSubstep(s, mGrid, ambientK, up, dt);
    mRt.queue().enqueueWriteBuffer(mConstants.get(), CL_FALSE, 0, sizeof c, &c);

    const size_t chunks = (mSize + kChunk - 1) / kChunk;
    bind(mAdvance, 0, mA);
    cl_uint a = 10;
    mAdvance.setArg(a++, cl_ulong(mSize));
    mAdvance.setArg(a++, vel.u.get());
    mAdvance.setArg(a++, vel.v.get());
    mAdvance.setArg(a++, vel.w.get());
    mAdvance.setArg(a++, mConstants.get());
    mAdvance.setArg(a++, mAlive.get());
    mAdvance.setArg(a++, mChunkCount.get());
    // The particle count changes every substep; a fixed work-group size over a range rounded up to
    // it means one compiled specialisation (PoCL compiles again for every new work-group shape: at
    // 64^3 that cost ~100 ms a substep of the standard fire step until its cache held them all).
    const size_t global = (chunks + kGroup - 1) / kGroup * kGroup;
    launchLocal(mRt, mAdvance, cl::NDRange(global), cl::NDRange(kGroup));
    launch(mRt, mPrefix, cl::NDRange(1), mChunkCount.get(), mChunkOffset.get(), cl_ulong(chunks), mTotal.get());
    const size_t survivors = size_t(readTotal());
    if (survivors == mSize) return;
    bind(mCompact, 0, mA);
    bind(mCompact, 10, mB);
    mCompact.setArg(20, mAlive.get());
    mCompact.setArg(21, mChunkOffset.get());
    mCompact.setArg(22, cl_ulong(mSize));
    launchLocal(mRt, mCompact, cl::NDRange(global), cl::NDRange(kGroup));
    std::swap(mA, mB);
    mSize = survivors;
}

void ClEmbers::download(EmberSystem* host) const
{
    ParticleSoA& p = host->particles();
    p.resize(mSize);
    std::vector<float>* arrays[9] = {&p.px, &p.py, &p.pz, &p.vx, &p.vy, &p.vz, &p.temperatureK, &p.age, &p.lifetime};
    if (mSize) {
        for (int f = 0; f < 9; ++f)
            mRt.queue().enqueueReadBuffer(mA.f[f].get(), CL_FALSE, 0, mSize * sizeof(float), arrays[f]->data());
        mRt.queue().enqueueReadBuffer(mA.id.get(), CL_TRUE, 0, mSize * sizeof(uint32_t), p.id.data());
    }
    host->setNextId(mNextId);
    host->setDroppedCount(mDropped);
}

void ClEmbers::upload(const EmberSystem& host)
{
    const ParticleSoA& p = host.particles();
    if (!p.consistent()) throw std::invalid_argument("embers: the particle arrays have different lengths.");
    mSize = 0;
    reserve(p.size());
    const std::vector<float>* arrays[9] = {&p.px, &p.py,           &p.pz,  &p.vx,      &p.vy,
                                           &p.vz, &p.temperatureK, &p.age, &p.lifetime};
    if (p.size()) {
        for (int f = 0; f < 9; ++f)
            mRt.queue().enqueueWriteBuffer(mA.f[f].get(), CL_FALSE, 0, p.size() * sizeof(float), arrays[f]->data());
        mRt.queue().enqueueWriteBuffer(mA.id.get(), CL_TRUE, 0, p.size() * sizeof(uint32_t), p.id.data());
    }
    mSize = p.size();
    mNextId = host.nextId();
    mDropped = host.droppedCount();
}

}  // namespace stoke
