// What the OpenCL tests share: POCL_CACHE_DIR set before the first OpenCL call (PoCL finds no
// device without a writable cache, docs/toolchain.md), and the skip when no device exists.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <string>
#include <utility>

#include "solver/core/array3.h"
#include "solver/core/mac_grid.h"

#include "solver/cl/cl_pressure.h"
#include "solver/cl/cl_runtime.h"
#include "solver/cl/cl_smoke_solver.h"
#include "solver/sim/scene.h"

namespace stoke::test {

inline bool openClReady()
{
    static const bool ready = [] {
        if (!std::getenv("POCL_CACHE_DIR")) setenv("POCL_CACHE_DIR", "/tmp/pocl-cache-stoke-tests", 0);
        return openClAvailable();
    }();
    return ready;
}

// The parity checks' measures: the largest |a|, the largest |a - b|, and whether a and b hold the
// same bytes.
inline float maxAbs(const Array3f& a)
{
    float m = 0.f;
    for (size_t n = 0; n < a.size(); ++n) m = std::max(m, std::fabs(a[n]));
    return m;
}

inline float maxDiff(const Array3f& a, const Array3f& b)
{
    float m = 0.f;
    for (size_t n = 0; n < a.size(); ++n) m = std::max(m, std::fabs(a[n] - b[n]));
    return m;
}

inline bool sameBytes(const Array3f& a, const Array3f& b)
{
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// One device projection of host fields: `vel` is the start and receives the projected velocity,
// `pressure` receives the solution from a zero warm start.
inline SolveStats projectOnDevice(ClRuntime& rt, ClPressure& solver, const GridSpec& g,
                                  const PressureSettings& settings, const FlagGrid& flags, const MacVelocity& solid,
                                  float dt, MacVelocity* vel, Array3f* pressure)
{
    const size_t n = g.cellCount();
    ClBytes flagsDev(rt, n);
    flagsDev.upload(rt, flags.data());
    ClMac solidDev(rt, g), velDev(rt, g);
    solidDev.upload(rt, solid);
    velDev.upload(rt, *vel);
    ClFloats pDev(rt, n);
    pDev.fill(rt, 0.f);
    const SolveStats st = solver.project(settings, flagsDev, solidDev, dt, &velDev, &pDev);
    velDev.download(rt, vel);
    pressure->resize(g.nx, g.ny, g.nz);
    pDev.download(rt, pressure->data());
    return st;
}

// Two runs' velocities and scalar fields (pairs, in order), byte for byte.
inline void expectSameBytes(const MacVelocity& a, const MacVelocity& b,
                            std::initializer_list<std::pair<const Array3f*, const Array3f*>> scalars)
{
    EXPECT_TRUE(sameBytes(a.u, b.u));
    EXPECT_TRUE(sameBytes(a.v, b.v));
    EXPECT_TRUE(sameBytes(a.w, b.w));
    int f = 0;
    for (const auto& [x, y] : scalars) EXPECT_TRUE(sameBytes(*x, *y)) << "scalar field " << f++;
}

// Two OpenCL runs of `scene`, six substeps of 1/48 s over frames 1 to 3, give the same bytes in
// every field; returns the first run's largest density (a test checks the scene did something).
inline float expectTwoOpenClRunsSameBytes(const Scene& scene)
{
    struct State {
        MacVelocity v;
        Array3f d, t, p;
    };
    auto run = [&]() {
        ClSmokeSolver s(scene);
        double time = 0.0;
        for (int i = 0; i < 6; ++i) {
            time += 1.0 / 48.0;
            s.step(1.f / 48.f, time, 1 + i / 2);
        }
        return State{s.velocity(), s.density(), s.temperature(), s.pressure()};
    };
    const State a = run(), b = run();
    expectSameBytes(a.v, b.v, {{&a.d, &b.d}, {&a.t, &b.t}, {&a.p, &b.p}});
    return maxAbs(a.d);
}

}  // namespace stoke::test

#define STOKE_REQUIRE_OPENCL()                                                                            \
    do {                                                                                                  \
        if (!::stoke::test::openClReady())                                                                \
            GTEST_SKIP() << "no OpenCL platform or device on this machine (install pocl-opencl-icd)"; \
    } while (0)
