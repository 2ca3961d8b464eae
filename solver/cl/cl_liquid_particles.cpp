#include "solver/cl/cl_liquid_particles.h"

#include <algorithm>
#include <string>

#include "solver/core/errors.h"

#include "solver/cl/cl_grid.h"

namespace stoke {

ClLiquidParticles::ClLiquidParticles(ClRuntime& rt, const GridSpec& grid, bool apic)
    : mRt(rt), mGrid(grid), mFloats(apic ? 15 : 6)
{
    ClDefines d = gridDefines(grid);
    d.set("STOKE_PF", mFloats).set("STOKE_SCAN_BLOCK", static_cast<long long>(kScanBlock));
    mProgram = std::make_unique<ClProgram>(rt, std::vector<std::string>{"particle_bins.cl"}, d);
    mCount = mProgram->kernel("bin_count");
    mScanBlocks = mProgram->kernel("scan_blocks");
    mScanSums = mProgram->kernel("scan_sums");
    mScanAdd = mProgram->kernel("scan_add");
    mScatter = mProgram->kernel("bin_scatter");
    mSortCells = mProgram->kernel("bin_sort_cells");
    mGather = mProgram->kernel("bin_gather");
    const size_t cells = grid.cellCount();
    for (ClBuffer<uint32_t>* b : {&mCount_, &mStart, &mCursor, &mKeep, &mKeptStart}) {
        *b = ClBuffer<uint32_t>(rt, cells);
        b->fill(rt, 0u);
    }
    mBlockSums = ClBuffer<uint32_t>(rt, (cells + kScanBlock - 1) / kScanBlock);
    mTotal = ClBuffer<uint32_t>(rt, 1);
    reserve(1024);
}

void ClLiquidParticles::reserve(size_t n)
{
    if (n <= mCapacity) return;
    // The kernels index the particle arrays with 32-bit offsets (array a of particle p at a cap + p).
    const size_t limit = size_t(kGone) / size_t(mFloats);
    if (n >= limit)
        throw SimulationError("the liquid has " + std::to_string(n) + " particles; the OpenCL solver holds at most " +
                              std::to_string(limit - 1) + " with this transfer (" + std::to_string(mFloats) +
                              " floats a particle)");
    const size_t cap = std::min(limit - 1, std::max(n, mCapacity * 2));
    if (size_t(mFloats) * cap * sizeof(float) > mRt.info().maxAllocBytes)
        throw SimulationError("the liquid's " + std::to_string(n) + " particles need a " +
                              std::to_string(size_t(mFloats) * cap * sizeof(float) >> 20) +
                              " MiB buffer; the OpenCL device allocates at most " +
                              std::to_string(mRt.info().maxAllocBytes >> 20) + " MiB at once");
    ClFloats f(mRt, size_t(mFloats) * cap), f2(mRt, size_t(mFloats) * cap);
    ClBuffer<uint32_t> id(mRt, cap), id2(mRt, cap), key(mRt, cap), order(mRt, cap);
    key.fill(mRt, 0u);
    if (mSize) {
        for (int a = 0; a < mFloats; ++a)
            mRt.queue().enqueueCopyBuffer(mF.get(), f.get(), size_t(a) * mCapacity * sizeof(float),
                                          size_t(a) * cap * sizeof(float), mSize * sizeof(float));
        mRt.queue().enqueueCopyBuffer(mId.get(), id.get(), 0, 0, mSize * sizeof(uint32_t));
        mRt.queue().enqueueCopyBuffer(mKey.get(), key.get(), 0, 0, mSize * sizeof(uint32_t));
    }
    mF.swap(f);
    mF2.swap(f2);
    mId.swap(id);
    mId2.swap(id2);
    mKey.swap(key);
    mOrder.swap(order);
    mCapacity = cap;
    mRt.finish();
}

uint32_t ClLiquidParticles::scan(const ClBuffer<uint32_t>& in, size_t n, ClBuffer<uint32_t>* out)
{
    if (n == 0) return 0;
    const size_t blocks = (n + kScanBlock - 1) / kScanBlock;
    launchItems(mScanBlocks, blocks, in.get(), cl_uint(n), out->get(), mBlockSums.get());
    launch(mRt, mScanSums, cl::NDRange(1), mBlockSums.get(), cl_uint(blocks), mTotal.get());
    launchItems(mScanAdd, n, out->get(), cl_uint(n), mBlockSums.get());
    uint32_t total = 0;
    mTotal.download(mRt, &total);
    return total;
}

ClLiquidParticles::SortResult ClLiquidParticles::sort(uint32_t keepCap)
{
    const size_t cells = mGrid.cellCount();
    const GridSpec& g = mGrid;
    mCount_.fill(mRt, 0u);
    mCursor.fill(mRt, 0u);
    const cl_uint cap = cl_uint(mCapacity), n = cl_uint(mSize);
    launchItems(mCount, mSize, mF.get(), cap, n, g.origin.x, g.origin.y, g.origin.z, g.dx, mKey.get(), mCount_.get());
    SortResult r;
    r.binned = scan(mCount_, cells, &mStart);
    launchItems(mScatter, mSize, mKey.get(), n, mStart.get(), mCursor.get(), mOrder.get());
    launchItems(mSortCells, cells, mStart.get(), mCount_.get(), mId.get(), mOrder.get(), cl_uint(keepCap), mKeep.get());
    r.kept = scan(mKeep, cells, &mKeptStart);
    launchItems(mGather, cells, mStart.get(), mKeep.get(), mKeptStart.get(), mOrder.get(), mF.get(), mId.get(), cap,
                mF2.get(), mId2.get(), cap);
    mF.swap(mF2);
    mId.swap(mId2);
    mKey.fill(mRt, 0u);
    mSize = r.kept;
    return r;
}

void ClLiquidParticles::upload(const LiquidParticles& host)
{
    mSize = 0;
    reserve(host.size());
    mSize = host.size();
    const std::vector<const std::vector<float>*> arrays = host.floatArrays();
    for (int a = 0; a < mFloats; ++a)
        if (mSize)
            mRt.queue().enqueueWriteBuffer(mF.get(), CL_TRUE, size_t(a) * mCapacity * sizeof(float),
                                           mSize * sizeof(float), arrays[size_t(a)]->data());
    if (mSize) mRt.queue().enqueueWriteBuffer(mId.get(), CL_TRUE, 0, mSize * sizeof(uint32_t), host.id.data());
    mKey.fill(mRt, 0u);
}

void ClLiquidParticles::append(const LiquidParticles& host)
{
    const size_t n0 = mSize, m = host.size();
    if (m == 0) return;
    reserve(n0 + m);
    const std::vector<const std::vector<float>*> arrays = host.floatArrays();
    for (int a = 0; a < mFloats; ++a)
        mRt.queue().enqueueWriteBuffer(mF.get(), CL_TRUE, (size_t(a) * mCapacity + n0) * sizeof(float),
                                       m * sizeof(float), arrays[size_t(a)]->data());
    mRt.queue().enqueueWriteBuffer(mId.get(), CL_TRUE, n0 * sizeof(uint32_t), m * sizeof(uint32_t), host.id.data());
    mRt.queue().enqueueFillBuffer(mKey.get(), 0u, n0 * sizeof(uint32_t), m * sizeof(uint32_t));
    mSize = n0 + m;
}

void ClLiquidParticles::download(LiquidParticles* host) const
{
    const std::vector<std::vector<float>*> arrays = host->floatArrays();
    for (size_t a = 0; a < arrays.size(); ++a) {
        arrays[a]->assign(mSize, 0.f);
        if (int(a) < mFloats && mSize)
            mRt.queue().enqueueReadBuffer(mF.get(), CL_TRUE, a * mCapacity * sizeof(float), mSize * sizeof(float),
                                          arrays[a]->data());
    }
    host->id.resize(mSize);
    if (mSize) mRt.queue().enqueueReadBuffer(mId.get(), CL_TRUE, 0, mSize * sizeof(uint32_t), host->id.data());
}

}  // namespace stoke
