// Device colliders; see cl_colliders.h.
#include "solver/cl/cl_colliders.h"

namespace stoke {

ClColliders::ClColliders(ClRuntime& rt, const GridSpec& grid) : mRt(rt), mGrid(grid)
{
    mProgram = std::make_unique<ClProgram>(rt, std::vector<std::string>{"colliders.cl"}, gridDefines(grid));
    mClear = mProgram->kernel("clear_solid");
    mEmit = mProgram->kernel("collider_emit");
}

void ClColliders::pose(const std::vector<std::unique_ptr<Collider>>& colliders, double t1, double dt,
                       FlagGrid* flags, MacVelocity* solidVelocity, ClBytes* flagsDev, ClMac* solidDev)
{
    for (const auto& c : colliders) c->update(t1, dt);
    voxelizeColliders(mGrid, colliders, flags, solidVelocity);
    flagsDev->upload(mRt, flags->data());
    solidDev->upload(mRt, *solidVelocity);
}

void ClColliders::clearSolids(const ClBytes& flags, float ambientK, ClFloats* density, ClFloats* temperatureK,
                              ClFloats* fuel, ClFloats* flame)
{
    const bool fire = fuel && flame;
    launch(mRt, mClear, mRt.samples(mGrid.nx, mGrid.ny, mGrid.nz), density->get(), temperatureK->get(),
           fire ? fuel->get() : density->get(), fire ? flame->get() : density->get(), flags.get(), ambientK,
           cl_int(fire ? 1 : 0));
}

void ClColliders::emit(const Scene& scene, const std::vector<std::unique_ptr<Collider>>& colliders, int frame,
                       float dt, ClFloats* density, ClFloats* temperatureK, ClFloats* fuel)
{
    const float ambient = scene.gas.ambientTemperature;
    for (size_t c = 0; c < colliders.size(); ++c) {
        const ColliderEmit* e = activeColliderEmit(scene, c, frame);
        if (!e) continue;
        int lo[3], hi[3];
        if (!colliderEmissionBox(mGrid, *colliders[c], lo, hi)) continue;
        const size_t bx = size_t(hi[0] - lo[0] + 1), by = size_t(hi[1] - lo[1] + 1), bz = size_t(hi[2] - lo[2] + 1);
        const size_t count = bx * by * bz;
        if (mWeights.size() < count) {
            mWeights.resize(count);
            mWeightsDev = ClFloats(mRt, count);
        }
        colliderEmissionWeights(mGrid, *colliders[c], lo, hi, mWeights.data());
        // Blocking: mWeights is rewritten by the next emitting collider.
        mRt.queue().enqueueWriteBuffer(mWeightsDev.get(), CL_TRUE, 0, count * sizeof(float), mWeights.data());
        const bool hasFuel = fuel && e->fuel > 0.f;
        // A fixed work-group size: one compiled specialisation whatever the box (colliders.cl).
        const size_t group = 64, global = (count + group - 1) / group * group;
        launchLocal(mRt, mEmit, cl::NDRange(global), cl::NDRange(group), mWeightsDev.get(), cl_int(lo[0]),
                    cl_int(lo[1]), cl_int(lo[2]), cl_int(bx), cl_int(by), cl_int(bz), density->get(),
                    temperatureK->get(), hasFuel ? fuel->get() : density->get(), e->density, e->fuel,
                    cl_int(hasFuel ? 1 : 0), cl_int(e->temperature ? 1 : 0), e->temperature.value_or(0.f), ambient, dt);
    }
}

}  // namespace stoke
