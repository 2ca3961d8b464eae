// The OpenCL runtime: devices are listed, bad device indices and broken kernels fail with clear
// messages (the build log included), the embedded kernels are there, and the C99 headers host and
// kernels share give the same results on the device as on the host: the index math of
// kernels/layout.h, the parameter blocks of kernels/params.h (sizes and field offsets), the value
// noise of kernels/noise.h and the random numbers of kernels/random.h (bit for bit).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "kernels/layout.h"
#include "kernels/noise.h"
#include "kernels/params.h"
#include "kernels/shape_distance.h"
#include "solver/core/shape.h"
#include "kernels/random.h"
#include "solver/cl/cl_kernel_sources.h"
#include "solver/cl/cl_reduce.h"
#include "solver/cl/cl_runtime.h"
#include "tests/test_opencl_common.h"

namespace stoke {
namespace {

TEST(OpenClRuntime, EveryKernelFileIsEmbedded)
{
    for (const char* f : {"layout.h", "common.cl", "reduce.cl", "random.h", "noise.h", "params.h", "shape_distance.h",
                          "sources.cl", "particle_bins.cl", "flip.cl", "liquid_surface.cl", "advection.cl", "forces.cl",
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

// The program of the shared headers' device checks.
ClProgram sharedHeaderChecks(ClRuntime& rt)
{
    return ClProgram(rt, {"random.h", "noise.h", "params.h", "shape_distance.h", "layout_check.cl"}, {});
}

uint32_t floatBits(float f)
{
    uint32_t b;
    std::memcpy(&b, &f, sizeof b);
    return b;
}

TEST(OpenClRuntime, LayoutIndexMathAgreesWithTheHost)
{
    STOKE_REQUIRE_OPENCL();
    ClRuntime rt(0);
    ClProgram p = sharedHeaderChecks(rt);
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

// Every block a kernel takes has the host's size and field offsets on the device, and the fields
// the check lists cover each block (a field left out of STOKE_PARAM_FIELDS would go unchecked).
TEST(OpenClRuntime, ParameterBlocksHaveTheHostLayout)
{
    STOKE_REQUIRE_OPENCL();
    std::vector<std::string> what;
    std::vector<cl_ulong> want;
    std::map<std::string, size_t> sizes, fieldBytes;
#define STOKE_HOST_SIZE(T)                 \
    what.push_back("sizeof(" #T ")");      \
    want.push_back(sizeof(T));             \
    sizes[#T] = sizeof(T);
#define STOKE_HOST_OFFSET(T, f)                       \
    what.push_back("offsetof(" #T ", " #f ")");       \
    want.push_back(offsetof(T, f));                   \
    fieldBytes[#T] += sizeof(static_cast<T*>(nullptr)->f);
    STOKE_PARAM_BLOCKS(STOKE_HOST_SIZE)
    STOKE_PARAM_FIELDS(STOKE_HOST_OFFSET)
#undef STOKE_HOST_SIZE
#undef STOKE_HOST_OFFSET
    EXPECT_EQ(sizes, fieldBytes) << "a block has fields that STOKE_PARAM_FIELDS leaves out, or padding";

    ClRuntime rt(0);
    ClProgram p = sharedHeaderChecks(rt);
    cl::Kernel k = p.kernel("params_layout");
    ClBuffer<cl_ulong> dOut(rt, want.size());
    launch(rt, k, cl::NDRange(1), dOut.get());
    std::vector<cl_ulong> got(want.size());
    dOut.download(rt, got.data());
    for (size_t n = 0; n < want.size(); ++n) EXPECT_EQ(got[n], want[n]) << what[n] << " on " << rt.info().name;
}

// The sources' value noise gives the host's bits on the device: the same IEEE operations in the
// same order (floor is exact, no division, FP_CONTRACT off), so no tolerance. The points: lattice
// points, both signs, fractions near 0 and 1, large coordinates, and a scatter.
TEST(OpenClRuntime, ShapeDistancesGiveTheHostsBits)
{
    STOKE_REQUIRE_OPENCL();
    ClRuntime rt(0);
    if (!rt.info().fp64) GTEST_SKIP() << "the device has no fp64: its distances are float, the host's double";
    // Spheres, boxes and capsules at points inside, on and outside them, near and far from the origin.
    std::vector<StokeShape> shapes;
    std::vector<float> pts;
    for (uint32_t n = 0; n < 96; ++n) {
        Shape s;
        s.type = ShapeType(n % 3);
        auto u = [&](uint32_t d, float lo, float hi) { return lo + (hi - lo) * stoke_uniform(n, d, 5); };
        s.center = Vec3(u(0, -4.f, 4.f), u(1, -4.f, 4.f), u(2, -4.f, 4.f));
        s.radius = u(3, 0.01f, 1.f);
        s.min = s.center - Vec3(u(4, 0.f, 1.f), u(5, 0.f, 1.f), u(6, 0.f, 1.f));
        s.max = s.center + Vec3(u(7, 0.f, 1.f), u(8, 0.f, 1.f), u(9, 0.f, 1.f));
        s.a = s.min;
        s.b = n % 7 ? s.max : s.min;  // a degenerate capsule now and then: a sphere at a
        shapes.push_back(s.block());
        for (uint32_t d = 0; d < 3; ++d) pts.push_back(s.center[int(d)] + u(10 + d, -2.f, 2.f));
    }
    const int count = int(shapes.size());
    ClProgram p = sharedHeaderChecks(rt);
    cl::Kernel k = p.kernel("shape_distance_check");
    ClBytes dShapes(rt, shapes.size() * sizeof(StokeShape));
    dShapes.upload(rt, reinterpret_cast<const uint8_t*>(shapes.data()));
    ClFloats dPts(rt, pts.size()), dOut(rt, shapes.size());
    dPts.upload(rt, pts.data());
    launch(rt, k, cl::NDRange(size_t(count)), dShapes.get(), dPts.get(), dOut.get(), cl_int(count));
    std::vector<float> got(shapes.size());
    dOut.download(rt, got.data());
    for (int n = 0; n < count; ++n) {
        const float host = stoke_shape_distance(&shapes[size_t(n)], pts[size_t(3 * n)], pts[size_t(3 * n + 1)],
                                                pts[size_t(3 * n + 2)]);
        EXPECT_EQ(floatBits(host), floatBits(got[size_t(n)])) << "shape " << n << " (type " << shapes[size_t(n)].type
                                                              << "): host " << host << ", device " << got[size_t(n)];
    }
}

TEST(OpenClRuntime, ValueNoiseGivesTheHostsBits)
{
    STOKE_REQUIRE_OPENCL();
    // (x, y, z, t) a point.
    std::vector<float> pts = {
        0.f,     0.f,      0.f,      0.f,
        0.5f,    0.5f,     0.5f,     0.f,
        -1.25f,  3.75f,    2.5f,     0.3f,
        2.f,     3.f,      4.f,      5.f,
        -0.01f,  0.999f,   -7.5f,    1e-3f,
        1000.3f, -2000.7f, 12345.6f, 7.1f,
        -0.5f,   -0.5f,    -0.5f,    -0.5f,
    };
    std::vector<uint32_t> seeds = {0, 1, 11, 7, 0xFFFFFFFFu, 3, 12345};
    for (uint32_t n = 0; n < 57; ++n) {
        for (uint32_t d = 0; d < 4; ++d) pts.push_back(40.f * stoke_uniform(n, d, 99) - 20.f);
        seeds.push_back(n * 2654435761u);
    }
    const int count = int(seeds.size());
    ASSERT_EQ(pts.size(), 4 * seeds.size());
    ClRuntime rt(0);
    ClProgram p = sharedHeaderChecks(rt);
    cl::Kernel k = p.kernel("noise_check");
    ClFloats dPts(rt, pts.size());
    dPts.upload(rt, pts.data());
    ClBuffer<uint32_t> dSeeds(rt, seeds.size()), dOut(rt, 2 * seeds.size());
    dSeeds.upload(rt, seeds.data());
    launch(rt, k, cl::NDRange(size_t(count)), dPts.get(), dSeeds.get(), dOut.get(), cl_int(count));
    std::vector<uint32_t> got(2 * seeds.size());
    dOut.download(rt, got.data());
    for (int n = 0; n < count; ++n) {
        const float* q = &pts[size_t(4 * n)];
        const uint32_t s = seeds[size_t(n)];
        const float v = stoke_value_noise(q[0], q[1], q[2], q[3], s);
        EXPECT_EQ(got[size_t(2 * n)], floatBits(v)) << "point " << n << ": host " << v;
        const int f[4] = {int(std::floor(q[0])), int(std::floor(q[1])), int(std::floor(q[2])), int(std::floor(q[3]))};
        EXPECT_EQ(got[size_t(2 * n + 1)], stoke_hash4(f[0], f[1], f[2], f[3], s)) << "point " << n;
        EXPECT_GE(v, -1.f);
        EXPECT_LE(v, 1.f);
    }
}

// random.h gives the host's numbers on the device: the embers' SplitMix64 keys and draws and the
// liquid's uniform, integers exactly and the floats as bits (an integer's top 24 bits times 2^-24).
TEST(OpenClRuntime, RandomNumbersGiveTheHostsBits)
{
    STOKE_REQUIRE_OPENCL();
    // (seed, step, cell, draw) a case.
    std::vector<cl_ulong> in = {
        0,           0,                  0,          0,
        1,           0,                  0,          1,
        7,           3,                  262143,     17,
        0xFFFFFFFFu, ~0ull,              ~0ull,      8 * 1000 + 7,
        42,          123456789012345ull, 1ull << 40, 1ull << 63,
    };
    for (cl_ulong n = 0; n < 60; ++n) {
        const cl_ulong m = stoke_mix64(n);
        in.insert(in.end(), {m & 0xFFFFFFFFu, m >> 20, stoke_mix64(m), 1 + STOKE_EMBER_DRAWS_PER_PARTICLE * n + n % 8});
    }
    const int count = int(in.size() / 4);
    ClRuntime rt(0);
    ClProgram p = sharedHeaderChecks(rt);
    cl::Kernel k = p.kernel("random_check");
    ClBuffer<cl_ulong> dIn(rt, in.size()), dOut(rt, in.size());
    dIn.upload(rt, in.data());
    launch(rt, k, cl::NDRange(size_t(count)), dIn.get(), dOut.get(), cl_int(count));
    std::vector<cl_ulong> got(in.size());
    dOut.download(rt, got.data());
    for (int n = 0; n < count; ++n) {
        const cl_ulong* c = &in[size_t(4 * n)];
        const uint32_t seed = uint32_t(c[0]);
        const uint64_t key = stoke_ember_cell_key(seed, c[1], c[2]);
        EXPECT_EQ(got[size_t(4 * n)], stoke_mix64(c[2])) << "case " << n;
        EXPECT_EQ(got[size_t(4 * n + 1)], key) << "case " << n;
        EXPECT_EQ(got[size_t(4 * n + 2)], floatBits(stoke_ember_uniform(key, c[3]))) << "case " << n;
        EXPECT_EQ(got[size_t(4 * n + 3)], floatBits(stoke_uniform(uint32_t(c[2]), uint32_t(c[3]), seed)))
            << "case " << n;
    }
    // SplitMix64's finaliser of 0 (Steele, Lea and Flood's reference generator's first output).
    EXPECT_EQ(stoke_mix64(0), 0xe220a8397b1dcdafull);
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
