// Device fields of one simulation grid: the MAC velocity as three face buffers, the -D defines and
// launch ranges of kernels over cells and faces. Layouts are kernels/layout.h's, as on the host, so
// an upload or readback is one copy.
#pragma once

#include "solver/cl/cl_runtime.h"
#include "solver/core/array3.h"
#include "solver/core/grid_spec.h"
#include "solver/core/mac_grid.h"

namespace stoke {

inline ClDefines gridDefines(int nx, int ny, int nz)
{
    ClDefines d;
    d.set("STOKE_NX", nx).set("STOKE_NY", ny).set("STOKE_NZ", nz);
    return d;
}
inline ClDefines gridDefines(const GridSpec& g) { return gridDefines(g.nx, g.ny, g.nz); }

inline cl::NDRange cellRange(const GridSpec& g) { return cl::NDRange(size_t(g.nx), size_t(g.ny), size_t(g.nz)); }
inline cl::NDRange faceRange(const GridSpec& g, int axis)
{
    return cl::NDRange(size_t(g.nx + (axis == 0)), size_t(g.ny + (axis == 1)), size_t(g.nz + (axis == 2)));
}
inline size_t faceCount(const GridSpec& g, int axis)
{
    return size_t(g.nx + (axis == 0)) * size_t(g.ny + (axis == 1)) * size_t(g.nz + (axis == 2));
}

struct ClMac {
    ClFloats u, v, w;

    ClMac() = default;
    ClMac(ClRuntime& rt, const GridSpec& g) : u(rt, faceCount(g, 0)), v(rt, faceCount(g, 1)), w(rt, faceCount(g, 2))
    {
    }
    // Over `host` (sized for g, outliving the buffers) where the device shares host memory.
    ClMac(ClRuntime& rt, const GridSpec& g, MacVelocity* host)
        : u(rt, faceCount(g, 0), host->u.data()), v(rt, faceCount(g, 1), host->v.data()),
          w(rt, faceCount(g, 2), host->w.data())
    {
    }
    // One sample a component: the velocity of solids that are all at rest, which the boundary
    // kernels then never read (ClPressure::enforceBoundary).
    static ClMac atRest(ClRuntime& rt)
    {
        ClMac m;
        for (ClFloats* c : {&m.u, &m.v, &m.w}) {
            *c = ClFloats(rt, 1);
            c->fill(rt, 0.f);
        }
        return m;
    }
    ClFloats& component(int axis) { return axis == 0 ? u : (axis == 1 ? v : w); }
    const ClFloats& component(int axis) const { return axis == 0 ? u : (axis == 1 ? v : w); }
    void upload(ClRuntime& rt, const MacVelocity& m)
    {
        u.upload(rt, m.u.data());
        v.upload(rt, m.v.data());
        w.upload(rt, m.w.data());
    }
    void download(ClRuntime& rt, MacVelocity* m) const
    {
        u.download(rt, m->u.data());
        v.download(rt, m->v.data());
        w.download(rt, m->w.data());
    }
    void swap(ClMac& o)
    {
        u.swap(o.u);
        v.swap(o.v);
        w.swap(o.w);
    }
};

}  // namespace stoke
