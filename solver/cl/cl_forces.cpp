// Device body forces; see cl_forces.h.
#include "solver/cl/cl_forces.h"

#include <stdexcept>
#include <string>

namespace stoke {

ClForces::ClForces(ClRuntime& rt, const GridSpec& grid, ClScratch* scratch) : mRt(rt), mGrid(grid)
{
    mProgram = std::make_unique<ClProgram>(rt, std::vector<std::string>{"forces.cl", "vorticity.cl"},
                                           gridDefines(grid));
    const char* b[3] = {"buoyancy_u", "buoyancy_v", "buoyancy_w"};
    const char* f[3] = {"face_force_u", "face_force_v", "face_force_w"};
    for (int a = 0; a < 3; ++a) {
        mBuoyancy[a] = mProgram->kernel(b[a]);
        mFaceForce[a] = mProgram->kernel(f[a]);
    }
    mCurl = mProgram->kernel("vorticity_curl");
    mForce = mProgram->kernel("vorticity_force");
    const size_t n = grid.cellCount();
    ClFloats* fields[4] = {&mWx, &mWy, &mWz, &mMag};
    for (size_t f = 0; f < 4; ++f) *fields[f] = scratch ? scratch->slot(f, n) : ClFloats(rt, n);
}

cl::NDRange ClForces::faceRows(int axis) const
{
    return mRt.samples(mGrid.nx + (axis == 0), mGrid.ny + (axis == 1), mGrid.nz + (axis == 2));
}

void ClForces::addBuoyancy(const ClBytes& flags, const ClFloats& density, const ClFloats& temperatureK,
                           float ambientK, float alpha, float beta, const Vec3& up, float dt, ClMac* vel)
{
    for (int a = 0; a < 3; ++a) {
        if (up[a] == 0.f) continue;
        const float scale = dt * up[a];
        launch(mRt, mBuoyancy[a], faceRows(a), vel->component(a).get(), density.get(), temperatureK.get(),
               flags.get(), ambientK, alpha, beta, scale);
    }
}

void ClForces::confineVorticity(const ClBytes& flags, float epsilon, float dt, ClMac* vel, const ClFloats* boostField,
                                float boost)
{
    if (!(epsilon >= 0.f))
        throw std::invalid_argument("vorticity confinement: epsilon must be >= 0, got " + std::to_string(epsilon));
    if (!(boost >= 0.f))
        throw std::invalid_argument("vorticity confinement: the boost must be >= 0, got " + std::to_string(boost));
    if (!boostField) boost = 0.f;
    if (epsilon == 0.f && boost == 0.f) return;
    const float invDx = 1.f / mGrid.dx;
    launch(mRt, mCurl, mRt.samples(mGrid.nx, mGrid.ny, mGrid.nz), vel->u.get(), vel->v.get(), vel->w.get(), mWx.get(),
           mWy.get(), mWz.get(), mMag.get(), invDx);
    const float strength = epsilon * mGrid.dx;
    const bool boosted = boost > 0.f;
    launch(mRt, mForce, mRt.samples(mGrid.nx, mGrid.ny, mGrid.nz), mWx.get(), mWy.get(), mWz.get(), mMag.get(),
           flags.get(), strength, boosted ? boostField->get() : mMag.get(), boost * mGrid.dx, cl_int(boosted ? 1 : 0));
    const ClFloats* force[3] = {&mWx, &mWy, &mWz};
    for (int a = 0; a < 3; ++a)
        launch(mRt, mFaceForce[a], faceRows(a), vel->component(a).get(), force[a]->get(), flags.get(), dt);
}

}  // namespace stoke
