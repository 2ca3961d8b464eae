// Device benchmarks; see cl_bench.h.
#include "solver/cl/cl_bench.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "solver/cl/cl_runtime.h"

namespace stoke {
namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v)
{
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const size_t h = v.size() / 2;
    return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

}  // namespace

ClTriadResult measureOpenClTriad(ClRuntime& rt, size_t elements, int repeats)
{
    ClProgram program(rt, {"triad.cl"}, ClDefines{});
    cl::Kernel k = program.kernel("stream_triad");
    // On a CPU device the arrays are host memory the kernel works in (CL_MEM_USE_HOST_PTR, page
    // aligned): the fastest path on PoCL (docs/toolchain.md). A GPU gets its own memory.
    const bool host = rt.rows();
    const size_t bytes = std::max<size_t>(elements, 1) * sizeof(float);
    auto alignedFloats = [&]() {
        void* p = std::aligned_alloc(4096, (bytes + 4095) / 4096 * 4096);
        if (!p) throw ClError("OpenCL triad: cannot allocate " + std::to_string(bytes) + " bytes");
        return std::unique_ptr<float, void (*)(void*)>(static_cast<float*>(p), std::free);
    };
    std::unique_ptr<float, void (*)(void*)> ha = alignedFloats(), hb = alignedFloats(), hc = alignedFloats();
    for (size_t n = 0; n < elements; ++n) {
        ha.get()[n] = 0.f;
        hb.get()[n] = 1.f;
        hc.get()[n] = 2.f;
    }
    const cl_mem_flags flags = CL_MEM_READ_WRITE | (host ? CL_MEM_USE_HOST_PTR : CL_MEM_COPY_HOST_PTR);
    cl::Buffer a(rt.context(), flags, bytes, ha.get()), b(rt.context(), flags, bytes, hb.get()),
        c(rt.context(), flags, bytes, hc.get());
    std::vector<double> ms;
    for (int r = 0; r <= repeats; ++r) {
        rt.finish();
        const auto t0 = Clock::now();
        launch(rt, k, cl::NDRange(elements), a, b, c, 3.f);
        rt.finish();
        if (r > 0) ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
    ClTriadResult out;
    out.elements = elements;
    out.msMedian = median(ms);
    out.gbPerSecond = 12.0 * double(elements) / (out.msMedian * 1e6);
    return out;
}

}  // namespace stoke
