// The backend registry of the command line. The OpenCL backend is compiled in only when CMake found
// an OpenCL library (STOKE_HAVE_OPENCL), so this is the one place that knows.
#include "app/backend.h"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <vector>

#include "app/commands.h"
#include "solver/core/errors.h"
#include "solver/core/parallel.h"
#include "solver/sim/simulation.h"
#include "solver/sim/smoke_solver.h"
#ifdef STOKE_HAVE_OPENCL
#include "solver/cl/cl_backend.h"
#include "solver/cl/cl_bench.h"
#include "solver/cl/cl_runtime.h"
#endif

namespace stoke {

std::vector<std::string> availableBackends()
{
#ifdef STOKE_HAVE_OPENCL
    return {"cpu", "opencl"};
#else
    return {"cpu"};
#endif
}

std::function<std::unique_ptr<GasSolver>(const Scene&)> gasSolverFactory(const std::string& backend, int device)
{
    if (backend == "cpu") return [](const Scene& s) { return makeCpuSolver(s); };
#ifdef STOKE_HAVE_OPENCL
    if (backend == "opencl") return [device](const Scene& s) { return makeClGasSolver(s, device); };
#endif
    (void)device;
    throw UsageError("--backend: \"" + backend + "\" is not available in this build (available: " +
                     commaList(availableBackends()) + ")");
}

namespace {

// a = b + s c over 3 x 32M floats (384 MB, far past any cache), best of 5.
double hostTriadGBs()
{
    using Clock = std::chrono::steady_clock;
    const size_t n = size_t(32) << 20;
    std::vector<float> a(n, 0.f), b(n, 1.f), c(n, 2.f);
    const int chunks = 256;
    const size_t per = n / chunks;
    double best = 1e30;
    for (int rep = 0; rep < 5; ++rep) {
        const auto t0 = Clock::now();
        parallelFor(chunks, [&](int q) {
            float* pa = a.data() + per * size_t(q);
            const float* pb = b.data() + per * size_t(q);
            const float* pc = c.data() + per * size_t(q);
            for (size_t i = 0; i < per; ++i) pa[i] = pb[i] + 3.f * pc[i];
        });
        best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
    }
    return 12.0 * double(n) / best / 1e9;
}

std::string hostCpuName()
{
    std::ifstream is("/proc/cpuinfo");
    std::string line;
    while (std::getline(is, line))
        if (line.rfind("model name", 0) == 0) {
            const size_t colon = line.find(':');
            if (colon != std::string::npos) return line.substr(colon + 2);
        }
    return "host CPU";
}

}  // namespace

double backendTriadGBs(const std::string& backend, int device)
{
#ifdef STOKE_HAVE_OPENCL
    if (backend == "opencl") {
        ClRuntime rt(device);
        return measureOpenClTriad(rt, size_t(32) << 20, 5).gbPerSecond;
    }
#endif
    (void)backend;
    (void)device;
    return hostTriadGBs();
}

std::string backendDeviceName(const std::string& backend, int device)
{
#ifdef STOKE_HAVE_OPENCL
    if (backend == "opencl") {
        const std::vector<ClDeviceInfo> all = listOpenClDevices();
        if (device >= 0 && size_t(device) < all.size()) return all[size_t(device)].name;
    }
#endif
    (void)backend;
    (void)device;
    return hostCpuName();
}

}  // namespace stoke
