// Device sources; see cl_sources.h. The parameter block is StokeSource (kernels/params.h).
#include "solver/cl/cl_sources.h"

#include <algorithm>
#include <cmath>

namespace stoke {
namespace {

// The index box of cells within one voxel of the shape's bounds (as the CPU emitter's).
void cellBounds(const Shape& s, const GridSpec& g, int lo[3], int hi[3])
{
    Vec3 bmin, bmax;
    s.bounds(&bmin, &bmax);
    const Vec3 a = g.worldToCellIndex(bmin), b = g.worldToCellIndex(bmax);
    for (int d = 0; d < 3; ++d) {
        lo[d] = std::max(0, int(std::floor(a[d])) - 1);
        hi[d] = std::min(g.count(d) - 1, int(std::ceil(b[d])) + 1);
    }
}

}  // namespace

ClSources::ClSources(ClRuntime& rt, const GridSpec& grid) : mRt(rt), mGrid(grid)
{
    mProgram = std::make_unique<ClProgram>(
        rt, std::vector<std::string>{"params.h", "noise.h", "shape_distance.h", "sources.cl"}, gridDefines(grid));
    mCells = mProgram->kernel("source_cells");
    mFaces = mProgram->kernel("source_faces");
    mParams = ClBuffer<uint8_t>(rt, sizeof(StokeSource));
}

void ClSources::apply(const Scene& scene, int frame, double timeSeconds, float dt, ClFloats* density,
                      ClFloats* temperatureK, ClFloats* fuel, ClMac* vel)
{
    const GridSpec& g = mGrid;
    for (const Source& src : scene.sources) {
        if (frame < src.startFrame || frame > src.endFrame) continue;
        int lo[3], hi[3];
        cellBounds(src.shape, g, lo, hi);
        if (lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2]) continue;
        StokeSource p{};
        p.shape = src.shape.block();
        p.ox = g.origin.x;
        p.oy = g.origin.y;
        p.oz = g.origin.z;
        p.dx = g.dx;
        p.density = src.density;
        p.fuel = src.fuel;
        p.hasFuel = fuel && src.fuel > 0.f;
        p.hasTemperature = src.temperature.has_value();
        p.temperature = src.temperature.value_or(0.f);
        p.ambient = scene.gas.ambientTemperature;
        p.amplitude = src.noise.amplitude;
        p.scale = src.noise.scale;
        p.noiseTime = float(timeSeconds) * src.noise.speed;
        p.dt = dt;
        p.surface = src.emit == EmitRegion::Surface;
        p.seed = src.noise.seed;
        // Written before the launches that read it; the in-order queue keeps them in sequence.
        mRt.queue().enqueueWriteBuffer(mParams.get(), CL_TRUE, 0, sizeof p, &p);
        launch(mRt, mCells,
               cl::NDRange(size_t(hi[0] - lo[0] + 1), size_t(hi[1] - lo[1] + 1), size_t(hi[2] - lo[2] + 1)),
               mParams.get(), lo[0], lo[1], lo[2], g.nx, g.ny, density->get(), temperatureK->get(),
               fuel ? fuel->get() : density->get());
        if (!src.velocity) continue;
        for (int axis = 0; axis < 3; ++axis) {
            int flo[3] = {lo[0], lo[1], lo[2]}, fhi[3] = {hi[0], hi[1], hi[2]};
            fhi[axis] = std::min(hi[axis] + 1, g.count(axis));
            launch(mRt, mFaces, cl::NDRange(size_t(fhi[0] - flo[0] + 1), size_t(fhi[1] - flo[1] + 1),
                                            size_t(fhi[2] - flo[2] + 1)),
                   mParams.get(), cl_int(axis), (*src.velocity)[axis], flo[0], flo[1], flo[2], g.nx, g.ny,
                   vel->component(axis).get());
        }
    }
}

}  // namespace stoke
