// Device advection; see cl_advection.h.
#include "solver/cl/cl_advection.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace stoke {

ClAdvection::ClAdvection(ClRuntime& rt, const GridSpec& grid, ClScratch* scratch) : mRt(rt), mGrid(grid)
{
    mProgram = std::make_unique<ClProgram>(rt, std::vector<std::string>{"advection.cl"}, gridDefines(grid));
    const char* sl[3] = {"advect_sl_u", "advect_sl_v", "advect_sl_w"};
    const char* fwd[3] = {"advect_fwd_u", "advect_fwd_v", "advect_fwd_w"};
    const char* mc[3] = {"advect_mc_u", "advect_mc_v", "advect_mc_w"};
    for (int a = 0; a < 3; ++a) {
        mSl[a] = mProgram->kernel(sl[a]);
        mFwd[a] = mProgram->kernel(fwd[a]);
        mMc[a] = mProgram->kernel(mc[a]);
    }
    mSlCells = mProgram->kernel("advect_sl_cells");
    mFwdCells = mProgram->kernel("advect_fwd_cells");
    mMcCells = mProgram->kernel("advect_mc_cells");
    mDissipate = mProgram->kernel("dissipate");
    const size_t largest = std::max({faceCount(grid, 0), faceCount(grid, 1), faceCount(grid, 2)});
    if (largest >= (size_t(1) << 31))
        throw std::invalid_argument("device advection: a field of " + std::to_string(largest) +
                                    " samples is too large for the kernels' 32-bit indices");
    mLargest = largest;
    mScratch = scratch;
    if (scratch) {
        // The velocity's four forward fields now; the scalars' low and high bounds past the first
        // when a group that large is advected (a smoke's two scalars never make the last two).
        for (int c = 0; c < kGroup; ++c) mForward[c] = scratch->slot(size_t(c), largest);
        groupFields(1);
        return;
    }
    for (int c = 0; c < kGroup; ++c) {
        mForward[c] = ClFloats(rt, largest);
        mLow[c] = ClFloats(rt, largest);
        mHigh[c] = ClFloats(rt, largest);
    }
}

void ClAdvection::groupFields(int count)
{
    if (!mScratch) return;
    for (int c = 0; c < count; ++c) {
        if (mLow[c].count() == 0) mLow[c] = mScratch->slot(size_t(kGroup + c), mLargest);
        if (mHigh[c].count() == 0) mHigh[c] = mScratch->slot(size_t(2 * kGroup + c), mLargest);
    }
}

void ClAdvection::advectScalars(AdvectionScheme scheme, const ClMac& vel, float dt,
                                const std::vector<ClFloats*>& fields)
{
    for (size_t a = 0; a < fields.size(); ++a)
        for (size_t b = a + 1; b < fields.size(); ++b)
            if (fields[a] == fields[b]) throw std::invalid_argument("device advection: a field is listed twice");
    const float s = dt / mGrid.dx;
    const cl::NDRange range = mRt.samples(mGrid.nx, mGrid.ny, mGrid.nz);
    const size_t n = mGrid.cellCount();
    for (size_t first = 0; first < fields.size(); first += kGroup) {
        const int count = int(std::min(fields.size() - first, size_t(kGroup)));
        groupFields(count);
        auto field = [&](int c) -> cl::Buffer& { return fields[first + size_t(std::min(c, count - 1))]->get(); };
        auto fwd = [&](int c) -> cl::Buffer& { return mForward[std::min(c, count - 1)].get(); };
        auto lo = [&](int c) -> cl::Buffer& { return mLow[std::min(c, count - 1)].get(); };
        auto hi = [&](int c) -> cl::Buffer& { return mHigh[std::min(c, count - 1)].get(); };
        if (scheme == AdvectionScheme::SemiLagrangian) {
            launch(mRt, mSlCells, range, field(0), field(1), field(2), field(3), fwd(0), fwd(1), fwd(2), fwd(3),
                   vel.u.get(), vel.v.get(), vel.w.get(), s, cl_int(count));
            for (int c = 0; c < count; ++c)
                mRt.queue().enqueueCopyBuffer(mForward[c].get(), field(c), 0, 0, n * sizeof(float));
            continue;
        }
        launch(mRt, mFwdCells, range, field(0), field(1), field(2), field(3), fwd(0), fwd(1), fwd(2), fwd(3), lo(0),
               lo(1), lo(2), lo(3), hi(0), hi(1), hi(2), hi(3), vel.u.get(), vel.v.get(), vel.w.get(), s,
               cl_int(count));
        launch(mRt, mMcCells, range, field(0), field(1), field(2), field(3), fwd(0), fwd(1), fwd(2), fwd(3), lo(0),
               lo(1), lo(2), lo(3), hi(0), hi(1), hi(2), hi(3), vel.u.get(), vel.v.get(), vel.w.get(), s,
               cl_int(count));
    }
}

void ClAdvection::advectScalar(AdvectionScheme scheme, const ClMac& vel, float dt, const ClFloats& src, ClFloats* dst)
{
    dst->copyFrom(mRt, src);
    advectScalars(scheme, vel, dt, {dst});
}

void ClAdvection::advectComponents(AdvectionScheme scheme, const ClMac& vel, float dt, const cl::Buffer* dst[3])
{
    const float s = dt / mGrid.dx;
    for (int a = 0; a < 3; ++a) {
        const cl::NDRange range =
            mRt.samples(mGrid.nx + (a == 0), mGrid.ny + (a == 1), mGrid.nz + (a == 2));
        const ClFloats& src = vel.component(a);
        if (scheme == AdvectionScheme::SemiLagrangian) {
            launch(mRt, mSl[a], range, src.get(), *dst[a], vel.u.get(), vel.v.get(), vel.w.get(), s);
            continue;
        }
        launch(mRt, mFwd[a], range, src.get(), mForward[0].get(), mLow[0].get(), mHigh[0].get(), vel.u.get(),
               vel.v.get(), vel.w.get(), s);
        launch(mRt, mMc[a], range, src.get(), mForward[0].get(), mLow[0].get(), mHigh[0].get(), *dst[a],
               vel.u.get(), vel.v.get(), vel.w.get(), s);
    }
}

void ClAdvection::advectVelocity(AdvectionScheme scheme, const ClMac& vel, float dt, ClMac* dst)
{
    const cl::Buffer* out[3] = {&dst->u.get(), &dst->v.get(), &dst->w.get()};
    advectComponents(scheme, vel, dt, out);
}

void ClAdvection::advectVelocity(AdvectionScheme scheme, float dt, ClMac* vel)
{
    // MacCormack's passes use the first scratch set; the results take the other three, each sized
    // for the largest component.
    static_assert(kGroup >= 4, "three spare scratch fields for the velocity's components");
    const cl::Buffer* out[3] = {&mForward[1].get(), &mForward[2].get(), &mForward[3].get()};
    advectComponents(scheme, *vel, dt, out);
    for (int a = 0; a < 3; ++a)
        mRt.queue().enqueueCopyBuffer(mForward[1 + a].get(), vel->component(a).get(), 0, 0,
                                      vel->component(a).bytes());
}

void ClAdvection::dissipate(const ClBytes& flags, float keepDensity, float keepHeat, float ambientK,
                            ClFloats* density, ClFloats* temperature, ClFloats* fuel, ClFloats* flame)
{
    const bool fire = fuel && flame;
    launch(mRt, mDissipate, mRt.samples(mGrid.nx, mGrid.ny, mGrid.nz), density->get(), temperature->get(),
           fire ? fuel->get() : density->get(), fire ? flame->get() : density->get(), flags.get(), keepDensity,
           keepHeat, ambientK, cl_int(fire ? 1 : 0));
}

}  // namespace stoke
