// The OpenCL side of `stoke bench`: a STREAM triad on the device, for app/bench.cpp to quote each
// OpenCL stage's GB/s against (the steps themselves run through GasSolver). The triad runs in host
// memory on CPU devices (CL_MEM_USE_HOST_PTR), in device memory on GPUs.
#pragma once

#include <cstddef>

namespace stoke {

class ClRuntime;

struct ClTriadResult {
    double gbPerSecond = 0.0;  // 12 bytes per element over the median time
    double msMedian = 0.0;
    size_t elements = 0;
};

// a = b + s c over `elements` floats, `repeats` times after one warm-up; median time.
ClTriadResult measureOpenClTriad(ClRuntime& rt, size_t elements, int repeats);

}  // namespace stoke
