// `stoke devices`: the OpenCL platforms and devices this machine has, numbered as `--device N`
// takes them, with their memory and compute units. No platform is reported, not an error.
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "app/commands.h"
#include "solver/cl/cl_runtime.h"

namespace stoke {

Command addDevicesCommand(CLI::App& parent)
{
    CLI::App* cli = parent.add_subcommand("devices", "List the OpenCL platforms and devices (--device N picks one)");
    return {cli, [] {
                const std::vector<ClDeviceInfo> devices = listOpenClDevices();
                if (devices.empty()) {
                    std::fprintf(stderr, "stoke: no OpenCL device: no platform is installed, or its platforms list "
                                         "no device (with PoCL, set POCL_CACHE_DIR to a writable folder)\n");
                    return 1;
                }
                int lastPlatform = -1;
                for (size_t n = 0; n < devices.size(); ++n) {
                    const ClDeviceInfo& d = devices[n];
                    if (d.platform != lastPlatform) {
                        std::printf("platform %d: %s (%s)\n", d.platform, d.platformName.c_str(),
                                    d.platformVersion.c_str());
                        lastPlatform = d.platform;
                    }
                    std::printf("  device %zu: %s\n", n, d.name.c_str());
                    std::printf("    vendor %s, %s, driver %s\n", d.vendor.c_str(), d.version.c_str(),
                                d.driver.c_str());
                    std::printf("    %u compute units at %u MHz, %.2f GiB global memory (max allocation %.2f GiB), "
                                "%.0f KiB local memory, fp64 %s\n",
                                d.computeUnits, d.clockMHz, double(d.globalMemBytes) / double(1ull << 30),
                                double(d.maxAllocBytes) / double(1ull << 30), double(d.localMemBytes) / 1024.0,
                                d.fp64 ? "yes" : "no");
                }
                return 0;
            }};
}

}  // namespace stoke
