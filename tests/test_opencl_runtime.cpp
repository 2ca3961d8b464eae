// The OpenCL runtime: devices are listed, bad device indices and broken kernels fail with clear
// messages (the build log included), the embedded kernels are there, and the index math of
// kernels/layout.h (and its 8-lane forms) gives the same numbers on the device as on the host.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <vector>

#include "kernels/layout.h"
#include "solver/cl/cl_kernel_sources.h"
#include "solver/cl/cl_reduce.h"
#include "solver/cl/cl_runtime.h"
#include "tests/test_opencl_common.h"

namespace stoke {
namespace {

TEST(OpenClRuntime, EveryKernelFileIsEmbedded)
{
    for (const char* f : {"layout.h", "common.cl", "reduce.cl", "random.h", "shape.cl", "sources.cl", "particle_bins.cl", "flip.cl", "liquid_surface.cl", "advection.cl", "forces.cl",
                          "vorticity.cl", "divergence.cl", "pressure.cl", "multigrid.cl", "projection.cl", "triad.cl",
                          "combustion.cl", "embers.cl", "viscosity.cl"})
        EXPECT_NE(findKernelSource(f), nullptr) << f;
    EXPECT_EQ(findKernelSource("missing.cl"), nullptr);
}

TEST(OpenClRuntime, ListsDevicesWithMemoryAndComputeUnits)
{
    STOKE_REQUIRE_OPENCL();
    const std::vector<ClDeviceInfo> devices = listOpenClDevices();
    ASSERT_FALSE(devices.empty());
    for (const ClDeviceInfo& d : devices) {
        EXPECT_FALSE(d.name.empty());
        EXPECT_GT(d.globalMemBytes, 0u);
        EXPECT_GE(d.computeUnits, 1u);
    }
}

TEST(OpenClRuntime, MissingDeviceIsAClearError)
{
    STOKE_REQUIRE_OPENCL();
    try {
        ClRuntime rt(999);
        FAIL() << "device 999 should not exist";
    } catch (const ClError& e) {
        EXPECT_NE(std::string(e.what()).find("there is no device 999"), std::string::npos) << e.what();
    }
}

TEST(OpenClRuntime, BuildFailureCarriesTheBuildLog)
{
    STOKE_REQUIRE_OPENCL();
    ClRuntime rt(0);
    try {
        ClProgram p(rt, "broken.cl", "__kernel void broken(__global float* a) { a[0] = undeclared_name; }", {});
        FAIL() << "the broken kernel built";
    } catch (const ClError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("building the kernels broken.cl"), std::string::npos) << what;
        EXPECT_NE(what.find("build log:"), std::string::npos) << what;
        EXPECT_NE(what.find("undeclared_name"), std::string::npos) << what;
        EXPECT_EQ(what.find("fast-relaxed"), std::string::npos) << what;
    }
}

TEST(OpenClRuntime, LayoutIndexMathAgreesWithTheHost)
{
    STOKE_REQUIRE_OPENCL();
    ClRuntime rt(0);
    ClProgram p(rt, {"layout_check.cl"}, {});
    cl::Kernel k = p.kernel("layout_check");
    // (i, j, k, nx, ny, axis), including the last samples of large face arrays.
    std::vector<int> in;
    const int cases[][6] = {{0, 0, 0, 1, 1, 0},         {3, 4, 5, 16, 24, 0},      {16, 23, 15, 16, 24, 0},
                            {15, 24, 15, 16, 24, 1},     {15, 23, 16, 16, 24, 2},   {1023, 1023, 1023, 1023, 1024, 0},
                            {2047, 2047, 2047, 2048, 2048, 2}, {7, 0, 9, 8, 1, 1}};
    for (const auto& c : cases) in.insert(in.end(), c, c + 6);
    const int count = int(in.size() / 6);
    ClBuffer<int> dIn(rt, in.size());
    dIn.upload(rt, in.data());
    ClBuffer<cl_ulong> dOut(rt, size_t(4 * count));
    launch(rt, k, cl::NDRange(size_t(count)), dIn.get(), dOut.get(), cl_int(count));
    std::vector<cl_ulong> out(size_t(4 * count));
    dOut.download(rt, out.data());
    for (int n = 0; n < count; ++n) {
        const int* c = cases[n];
        EXPECT_EQ(out[size_t(4 * n)], stoke_linear_index(c[0], c[1], c[2], c[3], c[4])) << "case " << n;
        EXPECT_EQ(out[size_t(4 * n + 1)], stoke_face_index(c[5], c[0], c[1], c[2], c[3], c[4])) << "case " << n;
        EXPECT_EQ(out[size_t(4 * n + 2)], cl_ulong(stoke_reduce_groups(size_t(c[3]) * size_t(c[4])))) << "case " << n;
        EXPECT_EQ(out[size_t(4 * n + 3)], cl_ulong(stoke_reduce_chunk(size_t(c[3]) * size_t(c[4])))) << "case " << n;
    }
    // The 8-lane forms of the row kernels, on the cases whose indices fit their 32-bit lanes.
    std::vector<int> fit;
    for (const auto& c : cases)
        if (stoke_face_index(c[5], c[0], c[1], c[2], c[3], c[4]) < (size_t(1) << 31)) fit.insert(fit.end(), c, c + 6);
    const int fitCount = int(fit.size() / 6);
    ASSERT_GE(fitCount, 6);
    ClBuffer<int> dFit(rt, fit.size());
    dFit.upload(rt, fit.data());
    ClBuffer<int> dLanes(rt, size_t(16 * fitCount));
    cl::Kernel lanes = p.kernel("layout_lanes_check");
    launch(rt, lanes, cl::NDRange(size_t(fitCount)), dFit.get(), dLanes.get(), cl_int(fitCount));
    std::vector<int> got(size_t(16 * fitCount));
    dLanes.download(rt, got.data());
    for (int n = 0; n < fitCount; ++n) {
        const int* c = &fit[size_t(6 * n)];
        for (int l = 0; l < 8; ++l) {
            const int i = std::max(c[0] - l, 0), j = std::max(c[1] - (l & 1), 0);
            const int k = std::max(c[2] - ((l >> 1) & 1), 0);
            EXPECT_EQ(size_t(got[size_t(16 * n + l)]), stoke_linear_index(i, j, k, c[3], c[4]))
                << "case " << n << " lane " << l;
            EXPECT_EQ(size_t(got[size_t(16 * n + 8 + l)]), stoke_face_index(c[5], i, j, k, c[3], c[4]))
                << "case " << n << " lane " << l;
        }
    }
}

TEST(OpenClRuntime, ReductionsAreExactOnIntegersAndRepeatable)
{
    STOKE_REQUIRE_OPENCL();
    ClRuntime rt(0);
    ClReducer red(rt);
    // Small integers sum exactly in float: the reduction must give the exact total.
    const size_t n = 100003;
    std::vector<float> a(n);
    for (size_t i = 0; i < n; ++i) a[i] = float(int(i % 7) - 3);
    double exact = 0;
    for (float v : a) exact += v;
    ClFloats d(rt, n);
    d.upload(rt, a.data());
    EXPECT_EQ(red.sum(d, n), exact);
    size_t positive = 0;
    for (float v : a) positive += v > 0.f ? 1 : 0;
    EXPECT_EQ(red.countPositive(d, n), positive);
    const std::pair<double, size_t> sc = red.sumAndCountPositive(d, n);
    EXPECT_EQ(sc.first, exact);
    EXPECT_EQ(sc.second, positive);
    EXPECT_EQ(red.maxAbs(d, n), 3.0);
    // A sum that rounds gives the same bits twice.
    for (size_t i = 0; i < n; ++i) a[i] = 1.f / float(i + 1);
    d.upload(rt, a.data());
    const double s1 = red.dot(d, d, n), s2 = red.dot(d, d, n);
    EXPECT_EQ(s1, s2);
    // Against the partial sum in double (its tail 1/n ~ 1e-5 below pi^2 / 6): float chunks of a
    // few samples, a float tree and a double total stay within 1e-6 of it.
    double partial = 0.0;
    for (size_t i = n; i > 0; --i) partial += 1.0 / (double(i) * double(i));
    EXPECT_NEAR(s1, partial, 1e-6);
    EXPECT_NEAR(s1, 1.6449340668, 2e-5);  // sum 1/i^2 -> pi^2 / 6
    EXPECT_EQ(red.firstInvalid(d, n, 0.f), std::numeric_limits<size_t>::max());
    a[77777] = std::numeric_limits<float>::quiet_NaN();
    a[88888] = std::numeric_limits<float>::infinity();
    d.upload(rt, a.data());
    EXPECT_EQ(red.firstInvalid(d, n, 0.f), 77777u);
    // The fused scan reports each buffer on its own: a clean one, one with its bad sample late in
    // a chunk, one below its lowest value, and a short one (fewer samples than work-items).
    std::vector<float> b(n, 1.f), c(n, 1.f), e(1000, 1.f);
    b[n - 1] = -std::numeric_limits<float>::infinity();
    c[12345] = -2.f;
    e[999] = std::numeric_limits<float>::quiet_NaN();
    ClFloats db(rt, n), dc(rt, n), de(rt, e.size()), dok(rt, n);
    db.upload(rt, b.data());
    dc.upload(rt, c.data());
    de.upload(rt, e.data());
    dok.fill(rt, 2.f);
    const std::vector<size_t> first = red.firstInvalid(
        {{&dok, n, 0.f}, {&db, n, -1e30f}, {&dc, n, -1.f}, {&dc, n, -3.f}, {&de, e.size(), 0.f}, {&d, n, 0.f}});
    const std::vector<size_t> want = {std::numeric_limits<size_t>::max(), n - 1, 12345u,
                                      std::numeric_limits<size_t>::max(), 999u, 77777u};
    EXPECT_EQ(first, want);
    const std::array<double, 3> m3 = red.maxAbs3(dok, dc, de);
    EXPECT_EQ(m3[0], 2.0);
    EXPECT_EQ(m3[1], 2.0);
    EXPECT_EQ(m3[2], std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace stoke
